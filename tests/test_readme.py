"""The README and the docs/ pages it leads to stay true: the README is short, every docs/ page
it links exists, its set-up commands exist, every input name is documented (docs/inputs.md),
and the example outputs shown (the README's and the docs' pages') are what the samples print."""
import re
from pathlib import Path

from driftsheet.workbook import layout as L
from driftsheet.model.inputs import SPECS

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def doc(name: str) -> str:
    return (ROOT / "docs" / name).read_text()


def test_the_readme_is_for_users_short_and_every_docs_link_resolves():
    assert len(README.splitlines()) < 250
    links = re.findall(r"\]\((docs/[^)#\s]+)", README)
    assert len(links) >= 10 and all((ROOT / link).is_file() for link in links), links
    # every page of docs/ is reachable from the README (the scripts that write them aside)
    pages = {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")}
    assert pages <= set(links), pages - set(links)
    # and every relative link of a docs page resolves too (pictures included)
    for page in (ROOT / "docs").glob("*.md"):
        for target in re.findall(r"\]\(([^)#\s:]+)[)#]", page.read_text()):
            assert (page.parent / target).exists(), f"{page.name}: {target}"


def test_every_input_name_is_in_the_inputs_page():
    inputs = doc("inputs.md")
    missing = [s.key for s in SPECS if f"`{s.key}`" not in inputs]
    assert not missing


def test_every_result_stem_is_in_the_inputs_page():
    inputs = doc("inputs.md")
    for stem in ("result_range_mean", "result_bearing_", "result_landing_energy_j", "result_ellipse1_",
                 "result_seed", "result_model", "result_warnings"):
        assert stem in inputs
    assert all(n.startswith("result") for n in L.RESULTS.names())


def test_setup_commands_point_at_real_files():
    assert "samples/paper-example.xlsx" in README and (ROOT / "samples/paper-example.xlsx").exists()
    command = "python3 -m pytest -q -n auto --dist worksteal"   # the README's test command is the one CI runs
    assert "bash .ci/run" in README and f"`{command}`" in README
    assert command in (ROOT / ".ci/run").read_text().splitlines()
    assert (ROOT / "samples/paper-example.png").exists()


def _block_after(command: str, text: str) -> list[str]:
    """The lines of the output block shown under ``command`` in ``text`` (the README or a page)."""
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.strip() == command)
    out = []
    for line in lines[i + 2:]:
        if not line.startswith("    "):
            break
        out.append(line.strip())
    return out


def _printed_is_the_block(printed: list[str], block: list[str]) -> None:
    """Every line a command printed is in the block (which wraps the long ones), in order,
    and the block holds nothing else."""
    shown = " ".join(" ".join(b.split()) for b in block)
    said = [" ".join(x.split()) for x in printed if x.strip()]
    assert [x for x in said if x not in shown] == []
    assert shown == " ".join(said)


def test_the_launch_day_pages_failure_mode_run_is_what_the_sample_prints(tmp_path, capsys):
    """The sample's seed is fixed, so the run is exact: the page shows all of it."""
    from helpers import cli
    shown = _block_after("driftsheet samples/launch-window.xlsx -o day.xlsx", doc("launch-day.md"))
    rc, out, err = cli(ROOT / "samples/launch-window.xlsx", "-o", tmp_path / "day.xlsx", capsys=capsys)
    assert rc == 0, err
    printed = [x for x in (out + err).splitlines() if not x.startswith("Results written")]
    assert any(x.startswith("If both fail") for x in printed) and any(x.startswith("Combined") for x in printed)
    _printed_is_the_block(printed, shown)


def test_the_launch_day_pages_window_and_the_readmes_excerpt_are_what_the_sample_prints(tmp_path, capsys):
    """The window on the sample, seed 1, is exact: the page's block is all it prints (its
    warnings wrapped), and every line of the README's excerpt is a line of it."""
    from helpers import cli
    shown = _block_after("driftsheet window samples/launch-window.xlsx -o window.xlsx --report window.pdf",
                         doc("launch-day.md"))
    rc, out, err = cli("window", ROOT / "samples/launch-window.xlsx", "-o", tmp_path / "w.xlsx", capsys=capsys)
    assert rc == 0, err
    printed = [x for x in (out + err).splitlines() if not x.startswith("Written to")]
    _printed_is_the_block(printed, shown)
    assert sum(x.startswith("2027-06-12T") for x in printed) == 12
    assert sum(x.startswith("driftsheet: warning:") for x in printed) == 3
    excerpt = _block_after("driftsheet window samples/launch-window.xlsx -o window.xlsx", README)
    assert len(excerpt) >= 4 and all(line in [x.strip() for x in printed] for line in excerpt), excerpt


def test_the_verification_pages_recorded_descents_and_verify_are_what_the_samples_give(tmp_path, capsys,
                                                                                         monkeypatch):
    """Both are exact (the recorded tracks, and each model's Gaussian with its exact moments):
    every line the page shows under the two commands is printed, and nothing else."""
    import shutil

    from helpers import cli
    lines = doc("verification.md").splitlines()
    i = next(k for k, line in enumerate(lines) if line.strip() == "driftsheet verify real.xlsx")
    shown, blanks = [], 0
    for line in lines[i + 2:]:
        if not line.strip():
            blanks += 1
            if blanks == 2:
                break
            continue
        shown.append(line.strip())
    shutil.copytree(ROOT / "samples" / "real-descents", tmp_path / "samples" / "real-descents")
    monkeypatch.chdir(tmp_path)
    csvs = sorted(str(p.relative_to(tmp_path)) for p in (tmp_path / "samples" / "real-descents").glob("*.csv"))
    rc, out1, err1 = cli("flight", *csvs, "-o", "real.xlsx", capsys=capsys)
    assert rc == 0, err1
    rc, out2, err2 = cli("verify", "real.xlsx", capsys=capsys)
    assert rc == 0, err2
    printed = [x.strip() for x in (out1 + err1 + out2 + err2).splitlines()
               if x.strip() and not x.startswith("Written to")]
    assert sorted(shown) == sorted(printed)


def test_the_inputs_page_counts_the_error_model_rows_there_are():
    assert f"`result_error_model1` to `{L.ERROR_MODEL_ROWS}`" in doc("inputs.md")
    assert f"result_error_model{L.ERROR_MODEL_ROWS}" in L.RESULTS.names()
    assert f"result_error_model{L.ERROR_MODEL_ROWS + 1}" not in L.RESULTS.names()


def test_the_verification_pages_calibration_figures_are_what_the_samples_give(tmp_path, capsys):
    """The fits are deterministic (closed-form likelihoods): the figures the page quotes
    are the fits' own, to the digits it quotes them."""
    import re

    from helpers import cli
    text = " ".join(doc("verification.md").split())
    k_r, k_r_se, k_v, k_v_se = map(float, re.search(
        r"It returns k_r = ([\d.]+) ± ([\d.]+) and k_v = ([\d.]+) ± ([\d.]+)\.", text).groups())
    rc, out, err = cli("calibrate", ROOT / "samples/flights-synthetic.xlsx", "--model", "paper", "-o",
                       tmp_path / "c.xlsx", capsys=capsys)
    assert rc == 0, err
    got = {m.group(1): (float(m.group(2)), float(m.group(3)))
           for m in re.finditer(r"^  (k_\w+) +([\d.]+) +± ([\d.]+)", out, re.M)}
    assert (round(got["k_random"][0], 2), round(got["k_random"][1], 2)) == (k_r, k_r_se)
    assert (round(got["k_variability"][0], 2), round(got["k_variability"][1], 2)) == (k_v, k_v_se)


def test_the_examples_pages_worked_example_is_what_the_sample_prints(tmp_path, capsys):
    """The paper's flight at 10,000 passes, seed 1 is exact: every line the run prints is in
    the page's block (which wraps the long ones), and the block holds nothing else."""
    from helpers import cli
    lines = doc("examples.md").splitlines()
    i = next(k for k, line in enumerate(lines) if "Run `driftsheet samples/paper-example.xlsx --points 10000 --seed 1"
             in line)
    block = []
    for line in lines[i + 2:]:
        if not line.startswith("    "):
            break
        block.append(line.strip())
    rc, out, err = cli(ROOT / "samples/paper-example.xlsx", "--points", 10000, "--seed", 1, "-o", tmp_path / "out.xlsx",
                       capsys=capsys)
    assert rc == 0, err
    _printed_is_the_block([x for x in (out + err).splitlines() if not x.startswith("Results written")], block)


def test_every_command_line_the_readme_shows_takes_the_options_it_is_shown_with(capsys):
    """A new user copies the README's command lines: each option shown is one its command's
    --help offers (cheap: argparse only, nothing is run)."""
    import shlex

    from helpers import cli
    subcommands = set(re.search(r"driftsheet \{([a-z,]+)\}", cli("--help", capsys=capsys)[1]).group(1).split(","))
    lines = [line.split("#")[0].strip() for line in README.splitlines()
             if line.startswith("    driftsheet ") or line.startswith("    pip install -e . && driftsheet ")]
    shown: dict[str, set[str]] = {}
    for line in lines:
        words = shlex.split(line.split("&& ")[-1])[1:]
        command = words[0] if words[0] in subcommands else ""
        shown.setdefault(command, set()).update(w for w in words if re.match(r"--?[a-z]", w))
    assert {"", "new", "wind", "window", "limits", "import"} <= set(shown)
    for command, options in shown.items():
        try:
            rc, out, _ = cli(*([command] if command else []), "--help", capsys=capsys)
        except SystemExit:
            out = capsys.readouterr()[0]
        assert [o for o in options if o not in out] == [], command


def test_the_bundled_books_are_what_their_declarations_write():
    """The README's pictures are drawn from the bundled books (samples/make_samples.py reads
    them), and each book is what driftsheet/commands/examples.py declares, byte for byte: a book holds
    its own value of every default, so a book left behind by a change of defaults ran 10.71 %
    where the declaration, and the README's text, gave 11.96 % (issue 39). Regenerate them with
    `python3 samples/make_samples.py` where this fails."""
    from driftsheet.commands.examples import EXAMPLES, SAMPLE_FILES, example_inputs
    from driftsheet.workbook.template import template_bytes
    for key in EXAMPLES:
        if key == "launch-window":   # its winds come from its table: checked by the window's own tests
            continue
        assert template_bytes(example_inputs(key)) == (ROOT / "samples" / SAMPLE_FILES[key]).read_bytes(), key


def test_the_inputs_pages_defaults_are_the_templates():
    """Every default the inputs table gives is the value a new template holds (the paper's
    example), read from the same declaration the template is built from."""
    from driftsheet.model.inputs import paper_example

    values = paper_example()
    checked = 0
    for line in doc("inputs.md").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("| ") or len(cells) != 5:
            continue
        names = re.findall(r"`([a-z0-9_]+)`", cells[1])
        defaults = [re.sub(r"\s*\(.*\)$", "", d.strip()) for d in re.split(r",\s(?=\S)", cells[4])]
        if not names or len(names) != len(defaults) or any(n not in values for n in names) or names == ["f214_input"]:
            continue
        for name, said in zip(names, defaults):
            have = values[name]
            if said == "blank":
                assert have in (None, ()), name
            elif said in ("yes", "no"):
                assert have is (said == "yes"), name
            elif re.fullmatch(r"[\d,.]+", said):
                assert float(said.replace(",", "")) == float(have), (name, said, have)
            else:
                assert said == have, name
            checked += 1
    assert checked >= 60


def test_the_calibration_flights_command_as_the_docs_give_it_takes_the_tracks_alone():
    """docs/verification.md and docs/CALIBRATION.md give `driftsheet flight <pattern> ...` for
    the EOSS calibration folder: typed there, the pattern must take its 50 tracks and none of
    their metadata files (CALIBRATION.md's eoss-*.csv took eoss-291_metadata.csv too, and
    `flight` stopped at its header: 'the header has no altitude column')."""
    import fnmatch
    folder = ROOT.parent / "shared" / "real-descents" / "eoss-calibration"
    names = sorted(p.name for p in folder.iterdir())
    tracks = [n for n in names if re.fullmatch(r"eoss-\d{3}\.csv", n)]
    assert len(tracks) == 50
    for page in ("verification.md", "CALIBRATION.md"):
        patterns = re.findall(r"driftsheet flight (eoss-\S+\.csv) ", doc(page))
        assert patterns, page
        for pattern in patterns:
            assert fnmatch.filter(names, pattern) == tracks, (page, pattern)
