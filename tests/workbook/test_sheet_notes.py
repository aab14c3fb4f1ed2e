"""Issue 35: what a user types on one of driftsheet's own sheets (Report, Landing Points,
Design...) is never thrown away by the next run: it is found before the sheet is rewritten,
moved to the Notes column the sheet keeps, and said. Books are edited through openpyxl,
which rewrites every part as Excel does."""
import openpyxl

from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.workbook import sheet_notes
from driftsheet.workbook.record import Written, fingerprint
from driftsheet.workbook.sheet_notes import NOTES_ROW, NOTES_TITLE, found_in

from helpers import ROOT, cli, new_book

DESIGN = ROOT / "samples" / "dual-deploy.ork"


def run(book, capsys, *args):
    rc, out, err = cli(book, "--points", 100, "--seed", 1, "-q", *args, capsys=capsys)
    assert rc == 0, err
    return err


def notes_of(book, sheet: str) -> list:
    """The Notes column of ``sheet``: what is under its heading (read as the file holds it)."""
    from driftsheet.xlsx.package import Package
    from driftsheet.xlsx.cell_reader import part_values
    pkg = Package.from_bytes(book.read_bytes())
    values = part_values(pkg, pkg.sheet_part(sheet))
    col = next(c for (r, c), v in values.items() if r == 2 and v == NOTES_TITLE)
    return [v for (r, c), v in sorted(values.items()) if c == col and r >= NOTES_ROW]


def edit(book, changes):
    wb = openpyxl.load_workbook(book)
    changes(wb)
    wb.save(book)


def test_a_sign_off_typed_on_the_report_is_kept_in_its_notes_run_after_run(tmp_path, capsys):
    book = new_book(tmp_path)
    run(book, capsys)

    def sign(wb):
        ws = wb[L.REPORT_SHEET]
        ws.cell(ws.max_row + 2, 2, "RSO signed off: J. Smith, 14:05")
        ws["A2"] = "my own title over driftsheet's"          # over a cell driftsheet wrote
        ws["A1"].comment = openpyxl.comments.Comment("check the winds at 14:00", "RSO")
    edit(book, sign)
    err = run(book, capsys)
    assert "the 'Report' sheet held 3 entries of yours outside its Notes column (A2, B" in err
    assert "the comment on A1): driftsheet rewrites that sheet whole, so they were moved to its Notes column" in err
    kept = notes_of(book, L.REPORT_SHEET)
    assert kept[0] == "A2: my own title over driftsheet's" and kept[1].endswith(": RSO signed off: J. Smith, 14:05")
    assert kept[2] == "A1 (a comment by RSO): check the winds at 14:00"
    assert openpyxl.load_workbook(book)[L.REPORT_SHEET]["A2"].value != "my own title over driftsheet's"
    err = run(book, capsys)                                   # kept again, as it is, and nothing more said
    assert "entries of yours" not in err and notes_of(book, L.REPORT_SHEET) == kept

    def more(wb):   # typed in the Notes column itself: kept as typed
        ws = wb[L.REPORT_SHEET]
        col = next(c.column for c in ws[2] if c.value == NOTES_TITLE)
        ws.cell(NOTES_ROW + 5, col, 42)
    edit(book, more)
    err = run(book, capsys)
    assert "of yours" not in err and notes_of(book, L.REPORT_SHEET) == kept + [42]


def test_a_mark_on_landing_points_is_kept_also_where_the_sheet_is_scanned_not_parsed(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sheet_notes, "LARGE", 1000)     # as a sheet of tens of thousands of landings is read
    book = new_book(tmp_path)
    run(book, capsys)

    def mark(wb):
        ws = wb[L.POINTS_SHEET]
        ws["H5"] = "X: this one came down in the car park"   # a column no table fills
        ws["B7"] = "bad fix"                                   # text in the landings' own column
        ws["C9"] = "=B9*2"                                     # a formula of the user's
        ws.cell(200, 2, 12.5)                                  # a number below the table
    edit(book, mark)
    err = run(book, capsys)
    assert "the 'Landing Points' sheet held 4 entries of yours outside its Notes column (H5, B7, C9, B200)" in err
    assert notes_of(book, L.POINTS_SHEET) == ["H5: X: this one came down in the car park", "B7: bad fix",
                                              "C9: =B9*2 (a formula, whose last result was None)", "B200: 12.5"]


def test_what_is_typed_on_the_design_sheet_survives_the_next_import(tmp_path, capsys):
    book = new_book(tmp_path)
    assert cli("import", DESIGN, book, "-q", capsys=capsys)[0] == 0

    def note(wb):
        ws = wb[L.DESIGN_SHEET]
        ws["A40"] = "the chute was repacked: Cd measured 1.35"
        ws["B41"] = 1.35
        ws["A1"].comment = openpyxl.comments.Comment("ask the flyer", "RSO")
    edit(book, note)
    rc, out, err = cli("import", DESIGN, book, "-q", capsys=capsys)
    assert rc == 0 and "the 'Design' sheet held 3 entries of yours" in err, err
    assert notes_of(book, L.DESIGN_SHEET) == ["A40: the chute was repacked: Cd measured 1.35", "B41: 1.35",
                                              "A1 (a comment by RSO): ask the flyer"]


def test_a_stale_mark_never_types_over_the_users_first_cell(tmp_path, capsys):
    book = new_book(tmp_path)
    run(book, capsys)
    edit(book, lambda wb: wb[L.REPORT_SHEET].__setitem__("A1", "Report for the 14:00 window (mine)"))
    table = tmp_path / "w.csv"
    table.write_text("height_ft,direction_deg,speed_kt\n1000,200,10\n3000,210,12\n6000,220,14\n24000,240,30\n")
    rc, out, err = cli("wind", book, "--csv", table, capsys=capsys)
    assert rc == 0 and "the 'Report' sheet's first cell (A1) holds text of yours, so it was not marked stale" in err
    assert openpyxl.load_workbook(book)[L.REPORT_SHEET]["A1"].value == "Report for the 14:00 window (mine)"
    run(book, capsys)
    assert notes_of(book, L.REPORT_SHEET) == ["A1: Report for the 14:00 window (mine)"]


def test_what_counts_as_driftsheets_on_its_sheet():
    """The rule itself: a cell holds what driftsheet wrote there (its fingerprint), a table's
    number column any number, a text column its own texts; anything else is the user's."""
    w = Written(cells={(1, 1): fingerprint("Title"), (2, 1): fingerprint(3.0)},
                blocks=[((3, 1, 10, 2), frozenset({"#"})), ((3, 3, 10, 3), frozenset({"#", fingerprint("12Z")}))],
                notes_at=(3, 9))
    values = {(1, 1): "Title", (2, 1): 3, (3, 1): 1.5, (4, 2): "typed", (5, 3): "12Z", (6, 3): "13Z",
              (11, 1): 7.0, (4, 9): "kept as typed", (1, 5): True}
    f = found_in(values, w)
    assert f.moved == ["E1", "B4", "C6", "A11"]
    assert f.notes == ["kept as typed", "E1: True", "B4: typed", "C6: 13Z", "A11: 7"]


def test_a_rerun_of_an_untouched_book_reads_nothing_of_its_sheets_but_their_notes(tmp_path, capsys, monkeypatch):
    """A sheet whose XML is as driftsheet wrote it holds nothing of the user's: it is not
    parsed (its digest is the record's)."""
    book = new_book(tmp_path)
    run(book, capsys)
    parsed = []
    real = sheet_notes._parsed
    monkeypatch.setattr(sheet_notes, "_parsed", lambda pkg, part: parsed.append(part) or real(pkg, part))
    run(book, capsys)
    assert parsed == []


def test_a_large_sheets_scan_finds_every_number_of_yours_that_parsing_it_whole_finds(tmp_path, capsys, monkeypatch):
    """A sheet over LARGE is scanned, not parsed: the scan skipped numbers in the columns of
    its tables, so one typed over a heading, or in a table's column above or below that
    table's rows (another table of the sheet reaching further down), was taken for
    driftsheet's and dropped. Scanned or parsed, the same cells are the user's."""
    from driftsheet.xlsx.package import Package
    from driftsheet.workbook.record import read_record
    from driftsheet.workbook.sheet_notes import found_on
    book = new_book(tmp_path)
    run(book, capsys)

    def mark(wb):
        ws = wb[L.POINTS_SHEET]
        ws["A1"] = 5                 # a number over a heading of the landings' table
        ws["R20"] = 7                # in a short table's column, within the rows of a long table beside it
        ws["K90"] = 3.5              # below its own table (K3:P75), above the end of the landings'
        ws["B50"] = 12.25            # over a landing's number: the table's column holds any number
        ws["H5"] = "X: car park"     # text, in a column no table fills
    edit(book, mark)
    pkg = Package.from_bytes(book.read_bytes())
    written = read_record(pkg, a1.rc(L.RESULTS.anchor)).written[L.POINTS_SHEET]
    parsed = found_on(pkg, L.POINTS_SHEET, written)
    monkeypatch.setattr(sheet_notes, "LARGE", 1000)     # as a sheet of tens of thousands of landings is read
    scanned = found_on(pkg, L.POINTS_SHEET, written)
    assert parsed.moved == ["A1", "H5", "R20", "K90"]
    assert scanned.moved == parsed.moved and scanned.notes == parsed.notes


def shipped_books():
    return sorted((ROOT / "samples").glob("*.xlsx")) + sorted((ROOT / "templates").glob("*.xls[xm]"))


def test_every_shipped_book_marks_its_driftsheet_sheets_with_todays_marker_and_notes_column():
    """samples/launch-window.xlsx was shipped with the marker of driftsheet 0.4 ('keep nothing
    of yours here') and no Notes column after they came in: every sheet of driftsheet's in a
    shipped book carries today's marker and its Notes column (regenerate the samples,
    `python3 samples/make_samples.py`, where this fails)."""
    from driftsheet.workbook.ownership import legacy_marker, marker
    from driftsheet.xlsx.package import Package
    from driftsheet.workbook.record import first_row, read_record
    from driftsheet.xlsx.cell_reader import part_values
    checked = 0
    for path in shipped_books():
        pkg = Package.from_bytes(path.read_bytes())
        record = read_record(pkg, a1.rc(L.RESULTS.anchor))
        for name in sorted(record.marked):
            first = first_row(pkg, name)
            assert legacy_marker(name) not in first and marker(name) in first, (path.name, name, first)
            values = part_values(pkg, pkg.sheet_part(name))
            assert any(r == 2 and v == NOTES_TITLE for (r, c), v in values.items()), (path.name, name)
            checked += 1
    assert checked >= 1     # the launch-window sample's Forecast sheet at least

