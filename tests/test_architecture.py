"""The shape of the code: layers and no cycles (import-linter), no borrowed private names,
the model's conventions cited at real sections of docs/MODEL.md, and docs/architecture.md's
module map in step with the tree."""
import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import ROOT

PACKAGE = ROOT / "driftsheet"
MODULES = sorted(PACKAGE.rglob("*.py"))


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def test_layers_and_no_cycles_hold():
    exe = shutil.which("lint-imports") or str(Path(sys.executable).with_name("lint-imports"))
    p = subprocess.run([exe, "--config", str(ROOT / "pyproject.toml")], capture_output=True, text=True, cwd=ROOT,
                       timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "3 kept, 0 broken" in p.stdout


def test_the_layers_contract_names_every_layer_in_order():
    import tomllib
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    layers = next(c for c in cfg["contracts"] if c["type"] == "layers")["layers"]
    assert layers == ["driftsheet.cli", "driftsheet.commands", "driftsheet.excel", "driftsheet.workbook",
                      "driftsheet.outputs | driftsheet.winds", "driftsheet.model | driftsheet.xlsx"]


def _resolve(path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module_name(path).split(".")
    if path.name != "__init__.py":
        base = base[:-1]
    base = base[:len(base) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def test_the_xlsx_layer_imports_nothing_else_of_driftsheet():
    """driftsheet/xlsx/ knows the file format alone: no import of driftsheet outside itself, the
    top level's modules too (import-linter's forbidden contract names the packages only, since
    the top level's modules are moving). Each import counted, at a function's top as well."""
    xlsx = sorted((PACKAGE / "xlsx").glob("*.py"))
    assert len(xlsx) >= 4
    inside = []
    for path in xlsx:
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([_resolve(path, node)] if isinstance(node, ast.ImportFrom)
                     else [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            inside += [(path.name, n) for n in names if n == "driftsheet" or n.startswith("driftsheet.")]
    assert inside and not [(f, n) for f, n in inside if not n.startswith("driftsheet.xlsx")], inside


def _imports_of(path: Path) -> list[str]:
    """Every driftsheet module ``path`` imports, at its top or inside a function; a
    ``from package import name`` counted as package.name too (the name may be a module)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            src = _resolve(path, node)
            out += [src] + [f"{src}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            out += [a.name for a in node.names]
    return [n for n in out if n == "driftsheet" or n.startswith("driftsheet.")]


def test_nothing_below_the_commands_imports_them():
    """The commands sit above the shells and the model: no module outside driftsheet/commands/
    and cli.py imports either (``python -m driftsheet`` starts the CLI), the small modules at the
    top level too, whatever they are called (import-linter's layers name the packages)."""
    above = ("driftsheet.commands", "driftsheet.cli")
    offences = [(str(path.relative_to(ROOT)), n) for path in MODULES
                if module_name(path).split(".")[:2] not in (["driftsheet", "commands"], ["driftsheet", "cli"])
                and path != PACKAGE / "__main__.py"
                for n in _imports_of(path) if n in above or n.startswith(tuple(a + "." for a in above))]
    assert not offences
    assert "driftsheet.cli.main" in _imports_of(PACKAGE / "__main__.py")   # the one way in from below


def test_no_module_imports_another_modules_private_name():
    offences = []
    for path in MODULES:
        tree = ast.parse(path.read_text())
        aliases = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                src = _resolve(path, node)
                if not src.startswith("driftsheet"):
                    continue
                for a in node.names:
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        offences.append(f"{path.relative_to(ROOT)}: from {src} import {a.name}")
                    aliases[a.asname or a.name] = f"{src}.{a.name}"
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.startswith("driftsheet"):
                        aliases[(a.asname or a.name).split(".")[0]] = a.name
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                offences.append(f"{path.relative_to(ROOT)}: {node.value.id}.{node.attr}")
    assert not offences


MODEL_MD = (ROOT / "docs" / "MODEL.md").read_text()
HEADINGS = set(re.findall(r"^#+ (.+?)\s*$", MODEL_MD, re.M))
CITATION = re.compile(r'docs/MODEL\.md((?:\s*(?:,|and)?\s*"[^"]+")+)')


def citations():
    out = []
    for path in MODULES:
        text = path.read_text()
        for m in re.finditer(r"MODEL\.md", text):
            c = CITATION.match(text, m.start() - len("docs/"))
            out.append((path.relative_to(ROOT), re.findall(r'"([^"]+)"', c.group(1)) if c else None))
    return out


def test_every_cited_section_of_docs_model_md_exists():
    cites = citations()
    assert len(cites) >= 10  # the code cites its conventions
    for path, sections in cites:
        assert sections, f"{path}: cites MODEL.md without naming a section, or not as docs/MODEL.md"
        for s in sections:
            assert s in HEADINGS, f"{path}: cites docs/MODEL.md \"{s}\", which has no such heading"


@pytest.mark.parametrize("topic", ["Units", "Slice grid", "Mid-height sampling", "Drag areas", "Density law",
                                   "Wind interpolation", "The VRB rule", "Randomness and variability",
                                   "The forecast error model", "The paper's model and its variants",
                                   "Statistics and ellipse scaling", "The pad frame",
                                   "P(outside) and its interval", "Calibration"])
def test_docs_model_md_covers_every_convention(topic):
    assert topic in HEADINGS
    body = MODEL_MD.split(f"## {topic}\n", 1)[1].split("\n## ", 1)[0]
    assert len(body.split()) > 40  # a section, not a heading


def docs_module_map() -> set[str]:
    page = (ROOT / "docs" / "architecture.md").read_text()
    block = page.split("<!-- module map", 1)[1].split("\n\n", 1)[0]
    out, folder = set(), ""
    for line in block.splitlines()[1:]:
        m = re.match(r"^(\s*)- `([^`]+)`", line)
        if not m:
            continue
        name = m.group(2)
        if not m.group(1):
            folder = name if name.endswith("/") else ""
            if not name.endswith("/"):
                out.add(name)
        else:
            out.add(folder + name)
    return out


def test_the_docs_module_map_matches_the_packages():
    """docs/architecture.md lists every module of every package (the top level's modules, which
    issue 40 is moving into packages, are described there in words, not listed), and nothing
    that is not in the tree."""
    tree = {str(p.relative_to(ROOT)) for p in PACKAGE.rglob("*") if p.suffix in (".py", ".bas")
            and p.parent != PACKAGE and (p.name != "__init__.py" or p == PACKAGE / "excel" / "__init__.py")}
    assert docs_module_map() == tree


def _ruff(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format", "concise",
                           "--config", str(ROOT / "pyproject.toml"), *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=120)


def test_ruff_finds_nothing_in_the_repository():
    """The lint gate: the rules pyproject.toml's [tool.ruff.lint] chooses (and says why), on the
    package, the tests, the benchmarks, the samples' and the docs' scripts: 0 findings."""
    p = _ruff(".")
    assert p.returncode == 0, p.stdout + p.stderr


PLANTED_LINT = '''import os


def f(x, seen=[]):
    try:
        return [lambda: x + i for i in range(3)]
    except:
        return None
'''


def test_the_lint_rules_catch_the_defects_they_are_chosen_for(tmp_path):
    """The gate is not empty: an unused import, a mutable default, a closure over a loop
    variable and a bare except, each in a planted file, are each found."""
    bad = tmp_path / "planted.py"
    bad.write_text(PLANTED_LINT)
    p = _ruff(str(bad))
    assert p.returncode == 1, p.stdout + p.stderr
    found = set(re.findall(r": ([A-Z]+[0-9]+) ", p.stdout))
    assert {"F401", "B006", "B023", "E722"} <= found, p.stdout


def _mypy(*args: str) -> subprocess.CompletedProcess:
    """mypy with pyproject.toml's settings, its cache in the repository's .mypy_cache (git ignores
    it): the model and the xlsx layer cost about 7 s of CPU from cold, as in CI, under a second warm."""
    return subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
                           "--cache-dir", str(ROOT / ".mypy_cache"), *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)


PLANTED_TYPES = '''def untyped(x):
    count: int = "many"
    return count


def implicit(limit: float = None) -> float:
    return 0.0


def unnarrowed(name: str | None) -> int:
    return len(name)


def never_equal(kind: str) -> bool:
    return kind == 3


quiet = 1  # type: ignore
'''


def test_mypy_finds_nothing_in_the_model_and_the_xlsx_layer_and_each_planted_defect(tmp_path):
    """The type gate: driftsheet/model/ and driftsheet/xlsx/ (pyproject.toml's [tool.mypy] files)
    under its settings, numpy's own stubs typing the arrays: 0 errors. In the same run (one process, one cache) a
    planted file shows the gate is not empty: each setting catches its defect (check_untyped_defs
    a bad assignment in an unannotated function, no_implicit_optional a None default, an
    unnarrowed Optional, strict_equality a comparison that is never true, warn_unused_ignores an
    ignore that ignores nothing)."""
    bad = tmp_path / "planted.py"
    bad.write_text(PLANTED_TYPES)
    p = _mypy("driftsheet/model", "driftsheet/xlsx", str(bad))
    errors = [line for line in p.stdout.splitlines() if ": error:" in line]
    assert not [e for e in errors if "planted.py:" not in e], p.stdout + p.stderr

    planted = {int(m.group(1)): m.group(2) for e in errors if (m := re.search(r"py:(\d+): error: .*\[([a-z-]+)\]$", e))}
    assert planted == {2: "assignment", 6: "assignment", 11: "arg-type", 15: "comparison-overlap", 18: "unused-ignore"}, \
        p.stdout
