"""Issue 35, done when: every command, run in a folder where links were planted at each of
its lock and temporary-file paths, changes no file of that folder but its own outputs.

The folder is hashed whole before and after (each entry's name, kind, link target, number of
links and bytes). A link (or hard link) at a lock path: the command refuses before it writes
anything, and the folder is as it was. Links at the names its temporary files take (mkstemp's
random names, here made to come up first) and a dangling one: the command runs, goes on to
names of its own, leaves no temporary file behind, and every file but its outputs is as it was;
the cleanup of a killed run's temporary files leaves the links alone."""
import functools
import hashlib
import json
import os
import shutil
import stat
import tempfile
import time
from pathlib import Path

import pytest

from driftsheet.model.inputs import paper_example
from driftsheet.workbook.safe_io import lock_path, temp_prefix

from helpers import ROOT, cli, new_book, xlsm_template

SHARED = ROOT.parent / "shared"
PRECIOUS = b"the user's precious file\n"

#: Every command: its line (in the folder) and the files it writes.
COMMANDS = {
    "run": ("book.xlsx --points 100 -q", ["book.xlsx"]),
    "run -o": ("book.xlsx --points 100 -q -o copy.xlsx", ["copy.xlsx"]),
    "run with maps": ("lw.xlsx --points 100 -q --kml k.kml --geojson g.geojson", ["lw.xlsx", "k.kml", "g.geojson"]),
    "a JSON run -o": ("i.json --points 100 -q -o j.xlsx", ["j.xlsx"]),
    "new": ("new n.xlsx -q", ["n.xlsx"]),
    "new --from": ("new n.xlsx --from d.ork -q", ["n.xlsx"]),
    "new --flights": ("new n.xlsx --flights -q", ["n.xlsx"]),
    "new --example": ("new n.xlsx --example paper -q", ["n.xlsx"]),
    "import": ("import d.ork book.xlsx -q", ["book.xlsx"]),
    "wind": ("wind book.xlsx --csv w.csv -q", ["book.xlsx"]),
    "window": ("window lw.xlsx --points 100 -q", ["lw.xlsx"]),
    "limits": ("limits lw.xlsx --points 100 -q", ["lw.xlsx"]),
    "flight": ("flight t.csv --time-zone America/Denver -o tracks.xlsx -q", ["tracks.xlsx"]),
    "verify": ("verify fl.xlsx -q", ["fl.xlsx"]),
    "calibrate": ("calibrate fl.xlsx --model paper -q", ["fl.xlsx"]),
    "macros": ("macros m.xlsm -q", ["m.xlsm"]),
    "tilt": ("tilt tb.xlsx --points 100 -q", ["tb.xlsx"]),
}


@functools.lru_cache(maxsize=None)
def tilt_book() -> bytes:
    """A book tilt can fly (an Ascent sheet from a motor file, a range): made once."""
    import openpyxl
    from driftsheet.workbook import layout as L
    where = Path(tempfile.mkdtemp(prefix="tilt-book-"))
    book = new_book(where)
    assert cli("import", ROOT / "tests" / "data" / "motors" / "AeroTech_K400C.eng", book, "-q")[0] == 0
    wb = openpyxl.load_workbook(book)
    for k, v in dict(range_radius_m=12000, mass_kg=2.0, body_diameter_in=2.6, ascent_cd=0.5).items():
        wb[L.input_sheet(k)][L.input_cell(k)] = v
    wb.save(book)
    data = book.read_bytes()
    shutil.rmtree(where)
    return data


def folder(tmp_path: Path) -> Path:
    """A folder with every command's inputs, and the user's precious file."""
    new_book(tmp_path)
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", tmp_path / "lw.xlsx")
    shutil.copy(ROOT / "samples" / "flights-synthetic.xlsx", tmp_path / "fl.xlsx")
    shutil.copy(ROOT / "samples" / "dual-deploy.ork", tmp_path / "d.ork")
    shutil.copy(SHARED / "real-descents" / "eoss-calibration" / "eoss-291.csv", tmp_path / "t.csv")
    (tmp_path / "i.json").write_text(json.dumps(paper_example(), default=str))
    (tmp_path / "w.csv").write_text("height_ft,direction_deg,speed_kt\n1000,200,10\n3000,210,12\n6000,220,14\n"
                                    "24000,240,30\n")
    (tmp_path / "m.xlsm").write_bytes(xlsm_template())
    (tmp_path / "tb.xlsx").write_bytes(tilt_book())
    (tmp_path / "precious.txt").write_bytes(PRECIOUS)
    return tmp_path


def state(where: Path) -> dict:
    """Every entry of the folder: its kind, and its link's target or its bytes' hash and
    number of links."""
    out = {}
    for e in os.scandir(where):
        st = os.lstat(e.path)
        if stat.S_ISLNK(st.st_mode):
            out[e.name] = ("link", os.readlink(e.path))
        elif stat.S_ISREG(st.st_mode):
            out[e.name] = ("file", hashlib.sha256(Path(e.path).read_bytes()).hexdigest(), st.st_nlink)
        else:
            out[e.name] = (stat.filemode(st.st_mode),)
    return out


def run(where: Path, line: str, capsys) -> tuple[int, str]:
    here = os.getcwd()
    os.chdir(where)
    try:
        rc, out, err = cli(*line.split(), capsys=capsys)
    finally:
        os.chdir(here)
    return rc, err


def is_book(name: str) -> bool:
    return name.endswith((".xlsx", ".xlsm"))


@pytest.mark.parametrize("command", list(COMMANDS))
def test_a_link_at_a_commands_lock_path_stops_it_and_changes_nothing(tmp_path, capsys, command):
    where = folder(tmp_path)
    line, outputs = COMMANDS[command]
    for name in outputs:
        if is_book(name):
            (where / lock_path(where / name).name).symlink_to("precious.txt")
    before = state(where)
    rc, err = run(where, line, capsys)
    assert rc == 1 and "is a symbolic link to precious.txt, not driftsheet's lock" in err, err
    assert state(where) == before


@pytest.mark.parametrize("command", list(COMMANDS))
def test_links_at_a_commands_temporary_names_are_passed_by_and_left_as_they_were(tmp_path, capsys, monkeypatch,
                                                                                  command):
    if command == "tilt":    # a coarse search in coarse steps: the save is what is tried here
        import driftsheet.model.ascent as A
        import driftsheet.model.tilt as T
        for name, value in dict(TILT_STEPS=1, BEARING_STEP_DEG=180.0, FULL_RUNS=0).items():
            monkeypatch.setattr(T, name, value)
        monkeypatch.setattr(A, "DT_BURN_S", 0.25)
        monkeypatch.setattr(A, "DT_COAST_S", 1.0)
    where = folder(tmp_path)
    line, outputs = COMMANDS[command]
    planted = ["aaaaaaaa", "bbbbbbbb", "cccccccc"]
    for name in outputs:
        prefix = temp_prefix(where / name)
        (where / f"{prefix}aaaaaaaa.driftsheet-tmp").symlink_to("precious.txt")
        os.link(where / "precious.txt", where / f"{prefix}bbbbbbbb.driftsheet-tmp")
        (where / f"{prefix}cccccccc.driftsheet-tmp").symlink_to("made-through-the-link")
    old = time.time() - 3600     # as a killed run's: the cleanup looks at them
    for p in where.iterdir():
        os.utime(p, (old, old), follow_symlinks=False)
    counter = iter(range(10 ** 6))
    monkeypatch.setattr(tempfile, "_get_candidate_names",
                        lambda: iter(planted + [f"z{next(counter):07d}" for _ in range(100)]))
    before = state(where)
    rc, err = run(where, line, capsys)
    assert rc == 0, err
    after = state(where)
    assert {n: v for n, v in after.items() if n not in outputs} == {n: v for n, v in before.items()
                                                                     if n not in outputs}
    assert set(after) == set(before) | set(outputs)     # no temporary file left, nothing made through a link
    assert (where / "precious.txt").read_bytes() == PRECIOUS
