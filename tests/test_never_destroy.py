"""Issue 35, "Never destroy a file", at the command line: each attack of the review that
destroyed data, hung, or ended in "unexpected", and what every command does now."""
import os
from pathlib import Path

import pytest

from helpers import ROOT, cli, digest, new_book


def test_a_copy_may_be_made_of_a_book_open_in_another_program(tmp_path, capsys):
    """The book is only read with -o: open elsewhere, it is copied as last saved (and said);
    in place it is still refused."""
    book = new_book(tmp_path)
    (tmp_path / f".~lock.{book.name}#").write_text("someone,host,1;")
    before = digest(book)
    rc, out, err = cli(book, "--points", 100, "-q", capsys=capsys)
    assert rc == 1 and "is open in another program (lock file .~lock.book.xlsx#). Close it there first" in err
    rc, out, err = cli(book, "--points", 100, "-q", "-o", tmp_path / "copy.xlsx", capsys=capsys)
    assert rc == 0, err
    assert ("book.xlsx is open in another program (lock file .~lock.book.xlsx#): the copy is made from the book as "
            "it was last saved") in err
    assert digest(book) == before and (tmp_path / "copy.xlsx").exists()


def test_a_read_only_folder_is_said_once_to_be_writable(tmp_path):
    """"in a writable folder in a writable folder": the words of where else to write may
    already name one."""
    import pytest
    from driftsheet.errors import FileProblem
    from driftsheet.workbook import safe_io
    folder = tmp_path / "ro"
    folder.mkdir()
    os.chmod(folder, 0o555)     # read-only even for root: no write bits
    try:
        for elsewhere in ("give a file name in a writable folder", None):
            with pytest.raises(FileProblem, match="is read-only") as e:
                safe_io.check_writable(folder / "out.xlsx", elsewhere)
            assert str(e.value).count("writable folder") == 1, str(e.value)
    finally:
        os.chmod(folder, 0o755)


def test_a_signal_while_the_command_starts_is_said(tmp_path):
    """SIGTERM while the command's modules load (here: the moment driftsheet.cli is imported)
    ends it with a line saying so, not silently."""
    import subprocess
    import sys
    from helpers import ROOT
    code = ("import os, signal, sys\n"
            "class Kill:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'driftsheet.cli':\n"
            "            os.kill(os.getpid(), signal.SIGTERM)\n"
            "        return None\n"
            "sys.meta_path.insert(0, Kill())\n"
            "import runpy\n"
            "sys.argv = ['driftsheet', '--version']\n"
            "runpy.run_module('driftsheet', run_name='__main__')\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=60,
                       env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert p.returncode == 130 and p.stderr == "driftsheet: interrupted while starting; nothing was written\n", p


# ---------------------------------------------------------------------- inputs: regular files only, with a cap
def not_a_file(kind: str, at: "os.PathLike") -> None:
    at = Path(at)
    if kind == "fifo":
        os.mkfifo(at)
    elif kind == "device":
        at.symlink_to("/dev/zero")    # read, it never ends
    else:
        at.mkdir()


INPUT_COMMANDS = {   # command line, with {x} the input that is not a file; what the refusal says it expected
    "wind --csv": ("wind {book} --csv {x}", "a CSV wind table"),
    "wind --sounding": ("wind {book} --sounding {x}", "a University of Wyoming sounding"),
    "flight": ("flight {x} -o {dir}/flights.xlsx", "a GPS track"),
    "import": ("import {x} {book}", "an OpenRocket (.ork) or RockSim (.rkt) design"),
    "new --from": ("new {dir}/new.xlsx --from {x}", "an OpenRocket (.ork) or RockSim (.rkt) design"),
    "a JSON run": ("{x}", "a JSON file of inputs"),
    "verify JSON": ("verify {x}", "a JSON file of flights"),
    "ascent": ("ascent {x}", "a driftsheet workbook or an OpenRocket design"),
}
NAMES = {"wind --csv": "w.csv", "wind --sounding": "s.txt", "flight": "t.csv", "import": "d.ork", "new --from": "d.ork",
         "a JSON run": "i.json", "verify JSON": "f.json",
         "ascent": "d.ork"}
WORDS = {"fifo": "is a named pipe (FIFO), not a regular file", "device": "is a character device, not a regular file",
         "folder": "is a folder, not a regular file"}


@pytest.fixture(params=["posix", "windows"])
def no_nonblock(request, monkeypatch):
    """On Windows there is no O_NONBLOCK: the first look at the name is what keeps a pipe
    shut (an open would block); simulated by taking the flag away."""
    from driftsheet import input_files
    if request.param == "windows":
        monkeypatch.setattr(input_files, "O_NONBLOCK", 0)
    import signal
    signal.alarm(20)     # a hang fails the test instead of the suite
    yield request.param
    signal.alarm(0)


@pytest.mark.parametrize("kind", list(WORDS))
@pytest.mark.parametrize("command", list(INPUT_COMMANDS))
def test_every_input_that_is_not_a_regular_file_is_refused_by_name_never_waited_on(tmp_path, capsys, no_nonblock,
                                                                                   command, kind):
    book = new_book(tmp_path)
    before = digest(book)
    x = tmp_path / NAMES[command]
    not_a_file(kind, x)
    line, expected = INPUT_COMMANDS[command]
    rc, out, err = cli(*line.format(book=book, x=x, dir=tmp_path).split(), capsys=capsys)
    assert rc == 1 and f"{x}: {WORDS[kind]}; expected {expected}" in err, err
    assert err.count("\n") == 1 and "unexpected" not in err and digest(book) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([book.name, x.name])


def test_an_input_larger_than_any_of_its_kind_is_refused_unread(tmp_path, capsys):
    from driftsheet.winds.files import MAX_TEXT_BYTES
    book = new_book(tmp_path)
    big = tmp_path / "w.csv"
    with open(big, "wb") as f:   # sparse: 64 MB that take no room
        f.truncate(MAX_TEXT_BYTES + 1)
    rc, out, err = cli("wind", book, "--csv", big, capsys=capsys)
    assert rc == 1 and f"{big}: is 64.0 MB, larger than a CSV wind table (height, direction, speed) ever is " \
                       f"(64.0 MB at most); refused unread" in err


def test_json_nested_100000_deep_is_one_clear_line(tmp_path, capsys):
    deep = tmp_path / "i.json"
    deep.write_text("[" * 100_000)
    rc, out, err = cli(deep, capsys=capsys)
    assert rc == 1 and "i.json: nests its brackets too deep to read" in err and "unexpected" not in err
    flights = tmp_path / "f.json"
    flights.write_text('{"flights": ' + "[" * 100_000)
    rc, out, err = cli("verify", flights, capsys=capsys)
    assert rc == 1 and "f.json: nests its brackets too deep to read" in err and "unexpected" not in err
    flights.write_text('{"flights": [3]}')
    rc, out, err = cli("verify", flights, capsys=capsys)
    assert rc == 1 and "f.json: flight 1 is int 3; expected an object of input keys" in err, err


def test_a_binary_wind_table_is_refused_without_echoing_its_bytes(tmp_path, capsys):
    book = new_book(tmp_path)
    table = tmp_path / "w.csv"
    table.write_bytes(b"height_ft,direction_deg,speed_kt\n\x01\x02\x1b[2J,3,4\n")
    rc, out, err = cli("wind", book, "--csv", table, capsys=capsys)
    assert rc == 1 and "w.csv line 2: holds the binary byte 0x01, so it is not a text file" in err
    assert not any(c in err for c in "\x01\x02\x1b")


def test_a_wind_direction_outside_0_to_360_is_refused_never_wrapped(tmp_path, capsys):
    book = new_book(tmp_path)
    for d in (-400, 999, -0.5):
        table = tmp_path / "w.csv"
        table.write_text(f"height_ft,direction_deg,speed_kt\n1000,{d},10\n2000,200,12\n3000,210,14\n")
        rc, out, err = cli("wind", book, "--csv", table, capsys=capsys)
        assert rc == 1 and f"w.csv line 2: direction is {d:g}°; expected 0 to 360°" in err, err


def test_a_track_with_two_altitude_columns_is_refused(tmp_path, capsys):
    track = tmp_path / "t.csv"
    track.write_text("time,latitude,longitude,altitude_m,altitude_ft\n"
                     + "".join(f"2021-04-28T07:1{i}:00Z,52.0,0.1,{900 - 100 * i},{(900 - 100 * i) * 3.28}\n"
                               for i in range(5)))
    rc, out, err = cli("flight", track, "-o", tmp_path / "f.xlsx", capsys=capsys)
    assert rc == 1 and "t.csv: line 1: the header has 2 altitude columns (altitude_m, altitude_ft); expected one" in err


@pytest.mark.parametrize("option", ["--points", "--seed"])
def test_a_huge_number_is_shown_in_powers_of_ten_not_its_hundreds_of_digits(tmp_path, capsys, option):
    book = new_book(tmp_path)
    rc, out, err = cli(book, option, "1e308", capsys=capsys)
    assert rc == 1 and f"option {option} is 1e+308; expected" in err and len(err) < 300, err
    rc, out, err = cli(book, "--points", "1e308", "--allow-many-points", capsys=capsys)
    assert rc == 1 and "is 1e+308; expected at most 10,000,000,000 even with allow_many_points" in err, err


# ---------------------------------------------------------------------- new --from: built in memory, saved once
DESIGN = ROOT / "samples" / "dual-deploy.ork"
NO_STAGE = '<openrocket version="1.9"><rocket><subcomponents/></rocket></openrocket>'


def user_book(tmp_path, name="book.xlsx"):
    """A book with the user's own sheet in it."""
    import openpyxl
    book = new_book(tmp_path, name)
    wb = openpyxl.load_workbook(book)
    wb.create_sheet("My notes")["A1"] = "months of work"
    wb.save(book)
    return book


def test_new_force_from_a_design_that_fails_leaves_the_book_exactly_as_it_was(tmp_path, capsys):
    book = user_book(tmp_path)
    before = digest(book)
    bad = tmp_path / "bad.ork"
    bad.write_text(NO_STAGE)
    rc, out, err = cli("new", book, "--force", "--from", bad, capsys=capsys)
    assert rc == 1 and "bad.ork: has no stage" in err and "already saved" not in err, err
    assert digest(book) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.ork", "book.xlsx"]


def test_new_force_from_a_design_that_fails_through_a_link_keeps_the_link_and_its_book(tmp_path, capsys):
    real = user_book(tmp_path, "real.xlsx")
    before = digest(real)
    link = tmp_path / "link.xlsx"
    link.symlink_to(real.name)
    bad = tmp_path / "bad.ork"
    bad.write_text(NO_STAGE)
    rc, out, err = cli("new", link, "--force", "--from", bad, capsys=capsys)
    assert rc == 1 and link.is_symlink() and digest(real) == before


def test_new_from_a_good_design_is_written_once_over_the_old_book(tmp_path, capsys):
    book = user_book(tmp_path)
    inode = book.stat().st_ino
    rc, out, err = cli("new", book, "--force", "--from", DESIGN, capsys=capsys)
    assert rc == 0 and "with the rocket from dual-deploy.ork" in out
    import openpyxl
    assert "Design" in openpyxl.load_workbook(book).sheetnames and book.stat().st_ino != inode


@pytest.mark.parametrize("how", ["the same name", "a symlink", "a hard link"])
def test_new_never_writes_over_the_design_it_reads(tmp_path, capsys, how):
    """`new X --from X --force` destroyed the design: the new book is checked against the
    file --from reads by identity, as import -o, flight -o and the rest are."""
    design = tmp_path / "rocket.xlsx"     # a design under a workbook's name: still a design
    design.write_bytes(DESIGN.read_bytes())
    before = digest(design)
    out = design
    if how == "a symlink":
        out = tmp_path / "b.xlsx"
        out.symlink_to(design.name)
    elif how == "a hard link":
        out = tmp_path / "b.xlsx"
        os.link(design, out)
    rc, _, err = cli("new", out, "--force", "--from", design, capsys=capsys)
    assert rc == 1 and "names the file --from reads. Nothing was written" in err, err
    assert digest(design) == before


# ---------------------------------------------------------------------- -o onto a file driftsheet did not write from this book
def wind_table(tmp_path):
    table = tmp_path / "w.csv"
    table.write_text("height_ft,direction_deg,speed_kt\n1000,200,10\n3000,210,12\n6000,220,14\n12000,230,20\n"
                     "24000,240,30\n")
    return table


#: Every command that writes a copy with -o: its line, with {book}, {dir} and {out}, and the
#: source the copy is written from.
COPY_COMMANDS = {
    "run": ("{book} --points 100 -q -o {out}", "book"),
    "window": ("window {book} -q -o {out}", "book"),
    "limits": ("limits {book} -q -o {out}", "book"),
    "wind": ("wind {book} --csv {dir}/w.csv -q -o {out}", "book"),
    "import": ("import " + str(DESIGN) + " {book} -q -o {out}", "book"),
    "verify": ("verify {flights} -q -o {out}", "flights"),
    "calibrate": ("calibrate {flights} -q -o {out}", "flights"),
    "tilt": ("tilt {book} -q -o {out}", "book"),
    "a JSON run": ("{json} --points 100 -q -o {out}", "json"),
}


def copy_sources(tmp_path):
    import json
    import shutil
    from driftsheet.model.inputs import paper_example
    book = new_book(tmp_path)
    flights = tmp_path / "flights.xlsx"
    shutil.copy(ROOT / "samples" / "flights-synthetic.xlsx", flights)
    inputs = tmp_path / "i.json"
    inputs.write_text(json.dumps(paper_example(), default=str))
    wind_table(tmp_path)
    return dict(book=book, flights=flights, json=inputs, dir=tmp_path)


@pytest.mark.parametrize("command", list(COPY_COMMANDS))
def test_o_never_replaces_a_workbook_driftsheet_did_not_write_from_this_book(tmp_path, capsys, command):
    """`driftsheet book.xlsx -o precious.xlsx` (and window, limits...) replaced a user's
    workbook: as `new` and `flight`, -o needs --force for a file that is not a copy
    driftsheet wrote from this book. Refused before any work."""
    sources = copy_sources(tmp_path)
    precious = user_book(tmp_path, "precious.xlsx")
    before = digest(precious)
    line, source = COPY_COMMANDS[command]
    rc, out, err = cli(*line.format(out=precious, **sources).split(), capsys=capsys)
    assert rc == 1 and (f"precious.xlsx: -o names a file that exists and is not a copy driftsheet wrote from "
                        f"{sources[source].name}; it was left as it is (use --force to replace it") in err, err
    assert digest(precious) == before


def test_o_replaces_its_own_copy_of_this_book_and_anything_with_force(tmp_path, capsys):
    sources = copy_sources(tmp_path)
    line = COPY_COMMANDS["run"][0]
    copy = tmp_path / "copy.xlsx"
    for _ in range(2):    # made, then made again over its own copy
        rc, out, err = cli(*line.format(out=copy, **sources).split(), capsys=capsys)
        assert rc == 0, err
    other = new_book(tmp_path, "other.xlsx")    # a copy of another book is not this book's
    before = digest(copy)
    rc, out, err = cli(*line.format(out=copy, **dict(sources, book=other)).split(), capsys=capsys)
    assert rc == 1 and "not a copy driftsheet wrote from other.xlsx" in err and digest(copy) == before
    precious = user_book(tmp_path, "precious.xlsx")
    rc, out, err = cli(*line.format(out=precious, **sources).split(), "--force", capsys=capsys)
    assert rc == 0, err


def test_every_copy_records_the_file_it_was_written_from(tmp_path):
    """What the rule reads: the record of a copy names its source by the hash of its real
    path; a book's own record, or a template's, names none."""
    from driftsheet.workbook import layout as L
    from driftsheet.workbook.cells import Cell, Sheet
    from driftsheet.workbook.flights import read_flights, save_flights_sheet
    from driftsheet.workbook.record import source_key, written_from
    sources = copy_sources(tmp_path)
    assert written_from(sources["book"]) is None and written_from(tmp_path / "w.csv") is None
    link = tmp_path / "link.xlsx"
    link.symlink_to("flights.xlsx")
    assert source_key(link) == source_key(sources["flights"]) != source_key(sources["book"])
    flights = read_flights(sources["flights"])
    copy = tmp_path / "copy.xlsx"
    sheet = Sheet(L.CALIBRATION_SHEET, [Cell(1, 1, "a calibration")])
    save_flights_sheet(sheet, sources["flights"], copy, flights, sources["flights"])
    assert written_from(copy) == source_key(sources["flights"])


def test_a_sheets_first_row_is_read_without_parsing_the_rest_of_it():
    """Re-running a book of a million points took 57 s and 4.4 GB: telling driftsheet's sheets
    by their first row parsed every row of Landing Points. Only the first row is read now:
    a sheet whose XML goes bad after its first row still gives it (parsed whole, it would
    not), and the owned sheets are told without looking past it."""
    from driftsheet.workbook import layout as L
    from driftsheet.workbook.ownership import marker, owned_sheet_names
    from driftsheet.xlsx.package import Package
    from driftsheet.workbook.record import first_row
    from driftsheet.workbook.template import template_bytes
    pkg = Package.from_bytes(template_bytes())
    part = pkg.sheet_part(L.MAIN_SHEET)
    xml = pkg.get(part)
    head, rest = xml.split(b"<sheetData>", 1)
    row1 = (b'<row r="1"><c r="A1" t="inlineStr"><is><t>Pass</t></is></c><c r="C1" t="inlineStr"><is><t>'
            + marker(L.POINTS_SHEET).encode().replace(b"'", b"&apos;") + b"</t></is></c></row>")
    pkg.set(part, head + b"<sheetData>" + row1 + b'<row r="2"><c r="A2"><v>1</v></c><row r="3"> not XML at all')
    assert first_row(pkg, L.MAIN_SHEET) == ("Pass", None, marker(L.POINTS_SHEET))
    assert owned_sheet_names(pkg) == {L.RECORD_SHEET}   # read past its first row, the main sheet would fail


def test_the_launch_window_example_is_made_whole_then_saved_once(tmp_path, capsys, monkeypatch):
    """Its winds are fetched into a copy of the template elsewhere: a failure there leaves the
    path as it was (a bare template was left in its place before), and its wind table beside
    the book is made with O_EXCL, never through a link planted under its name."""
    from driftsheet.commands import wind as wind_command
    from driftsheet.errors import ForecastProblem
    book = user_book(tmp_path)
    before = digest(book)

    def fails(*a, **k):
        raise ForecastProblem("the table could not be read")
    monkeypatch.setattr(wind_command, "fetch_winds", fails)
    rc, out, err = cli("new", book, "--force", "--example", "launch-window", capsys=capsys)
    assert rc == 1 and "could not be read" in err and digest(book) == before
    monkeypatch.undo()
    (tmp_path / "launch-window-winds.csv").symlink_to(tmp_path / "made-through-the-link")
    assert cli("new", tmp_path / "w.xlsx", "--example", "launch-window", "-q", capsys=capsys)[0] == 0
    assert not (tmp_path / "made-through-the-link").exists() and (tmp_path / "launch-window-winds.csv").is_symlink()


# ---------------------------------------------------------------------- --report, --plot, --kml, --geojson: the -o rule
OUTPUT_OPTIONS = {"--report": "r.pdf", "--plot": "p.png", "--kml": "k.kml", "--geojson": "g.geojson"}
OUTPUT_COMMANDS = {   # each command's output options, on the launch-window sample (it has a site and a range)
    "run": ("{book} --no-save -q --points 100", ("--report", "--plot", "--kml", "--geojson")),
    "window": ("window {book} --no-save -q --points 100", ("--report",)),
    "limits": ("limits {book} --no-save -q --points 100", ("--report", "--kml", "--geojson")),
}


def users_outputs(folder):
    """A report, a picture and maps of the user's own, at the names the outputs take."""
    out = {}
    for option, name in OUTPUT_OPTIONS.items():
        (folder / name).write_bytes(f"the user's own {name}, made by hand\n".encode())
        out[option] = folder / name
    return out


@pytest.mark.parametrize("command", list(OUTPUT_COMMANDS))
def test_an_output_option_never_replaces_a_file_driftsheet_did_not_write_from_this_book(tmp_path, capsys, command):
    """`driftsheet book.xlsx --report r.pdf` replaced a user's r.pdf (and --plot, --kml,
    --geojson theirs; window's and limits' too): the -o rule holds for them. Refused before
    any work, each by its option."""
    import shutil
    book = tmp_path / "lw.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    mine = users_outputs(tmp_path)
    before = {o: digest(p) for o, p in mine.items()}
    line, options = OUTPUT_COMMANDS[command]
    for option in options:
        rc, out, err = cli(*line.format(book=book).split(), option, mine[option], capsys=capsys)
        assert rc == 1 and (f"{mine[option]}: {option} names a file that exists and is not ") in err, err
        assert "driftsheet wrote from lw.xlsx; it was left as it is (use --force to replace it" in err
        assert err.count("\n") == 1
    assert {o: digest(p) for o, p in mine.items()} == before


def test_a_run_replaces_its_own_outputs_of_this_book_and_anything_with_force(tmp_path, capsys, monkeypatch):
    """With --force the user's files are replaced; what driftsheet wrote then carries the book
    it was written from (a PDF's keywords, a PNG's comment, a KML comment, a GeoJSON member),
    so the next run of the same book replaces it unasked, and a run of another book does not.
    (The report's and the picture's figures are blank pages here: what is tried is how they
    are saved.)"""
    import shutil
    from driftsheet.errors import FileProblem
    from driftsheet.outputs import figures, rso_page
    from driftsheet.workbook.targets import check_targets, outputs
    monkeypatch.setattr(rso_page, "report_figures", lambda *a, **k: [figures.plt.figure(figsize=(1, 1))])
    monkeypatch.setattr(figures, "overview_figure", lambda *a, **k: figures.plt.figure(figsize=(1, 1)))
    book = tmp_path / "lw.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    mine = users_outputs(tmp_path)
    args = [x for o, p in mine.items() for x in (o, p)]
    rc, out, err = cli(book, "--no-save", "-q", "--points", 100, "--force", *args, capsys=capsys)
    assert rc == 0, err
    assert all(b"made by hand" not in p.read_bytes() for p in mine.values())
    kw = {o.strip("-"): p for o, p in mine.items()}
    check_targets(outputs(book, **kw), force=False)       # what the next run of lw.xlsx checks: all its own
    other = new_book(tmp_path, "other.xlsx")
    for option, path in mine.items():
        with pytest.raises(FileProblem, match=f"{option} names a file that exists and is not .* driftsheet wrote "
                                              f"from other.xlsx"):
            check_targets(outputs(other, **{option.strip("-"): path}), force=False)


def test_the_launch_window_example_named_relative_to_the_folder_is_saved_there(tmp_path, capsys, monkeypatch):
    """With a different launch-window-winds.csv of the user's beside it, the example was
    made in a temporary folder it had moved into, and a relative name was saved there and
    thrown away with it: "Wrote the 'launch-window' example n.xlsx", and no n.xlsx."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "launch-window-winds.csv").write_text("the user's own winds\n")
    rc, out, err = cli("new", "n.xlsx", "--example", "launch-window", capsys=capsys)
    assert rc == 0 and "Wrote the 'launch-window' example n.xlsx" in out, err
    from driftsheet.workbook import layout as L
    from driftsheet.xlsx.package import Package
    assert L.FORECAST_SHEET in {s.name for s in Package.from_bytes((tmp_path / "n.xlsx").read_bytes()).sheets()}
    assert (tmp_path / "launch-window-winds.csv").read_text() == "the user's own winds\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["launch-window-winds.csv", "n.xlsx"]


def test_limits_maps_without_a_launch_area_are_refused_before_the_search(tmp_path, capsys, monkeypatch):
    """`limits lw.xlsx --kml k.kml` on a book with no launch area searched every apogee, saved
    the Limits sheet into the book, and only then said the map needs a launch area: it is
    said before the search now, and nothing is written."""
    import shutil
    from driftsheet.commands import limits as limits_command
    book = tmp_path / "lw.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    before = digest(book)

    def never(*a, **k):
        raise AssertionError("the search ran")
    monkeypatch.setattr(limits_command, "_hour_limit", never)
    for option in ("--kml", "--geojson"):
        rc, out, err = cli("limits", book, "--points", 100, option, tmp_path / f"m.{option[2:]}", capsys=capsys)
        assert rc == 1 and f"option {option} draws the best pad: give a launch area" in err, err
        assert "already saved" not in err and digest(book) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lw.xlsx"]
