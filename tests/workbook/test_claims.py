"""The record of what driftsheet owns is a claim, not a licence (docs: workbook/ownership.py):
a sheet of the user's with driftsheet's name is never replaced, a damaged or hostile record
never clears a cell of the user's, the Results area is found again after the user moves it
or inserts rows through it, and defined names in the forms Excel writes (#REF!, whole
columns and rows) get a one-line message. Books are edited the way Excel and LibreOffice
edit them: openpyxl for sheets and cells, LibreOffice itself for moved cells and rows."""
import json
import re
import shutil

import openpyxl
import pytest

from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.workbook.ownership import marker
from driftsheet.workbook.record import results_cells

from helpers import ROOT, cli, digest, named_value, new_book, ran_template, read_book, rewrite

HERE = ROOT / "tests" / "workbook"
CSV = ROOT / "samples" / "launch-window-winds.csv"


QUIET_SEED = ("--seed", 3, "-q")
RUN = ("--points", 1000, *QUIET_SEED)    # run()'s own, for a template's first run


def run(path, capsys, *args, points=1000):
    """A run of ``path`` (1,000 points: the fewest without the 'Only N points' warning, so the
    Results area has the rows of a decision's run; each openpyxl edit of the book loads and
    saves every landing's row). A template's first run is made once (helpers.ran_template)."""
    rc, out, err = cli(path, "--points", points, *QUIET_SEED, *args, capsys=capsys)
    return rc, err


def values(path, sheet=L.MAIN_SHEET):
    ws = read_book(path)[sheet]
    return {(c.row, c.column): c.value for row in ws.iter_rows() for c in row if c.value is not None}


def results_only_in_the_area(path, anchor):
    """Every value in columns G onward of the main sheet (only the Results area is there)
    lies inside the Results area written from ``anchor``; returns the strays."""
    area = results_cells(anchor)
    return {p: v for p, v in values(path).items() if p[1] >= 7 and p not in area}


# ---------------------------------------------------------------------- 3: a sheet with driftsheet's name
def test_a_users_own_report_sheet_is_never_replaced(tmp_path, capsys):
    path = ran_template(tmp_path, *RUN)
    wb = openpyxl.load_workbook(path)
    assert marker(L.REPORT_SHEET) in [c.value for c in wb[L.REPORT_SHEET][1]]
    del wb[L.REPORT_SHEET]
    mine = wb.create_sheet(L.REPORT_SHEET)
    mine["A1"], mine["B7"] = "My own report for the club", 42
    wb.save(path)
    before = digest(path)
    rc, err = run(path, capsys)
    assert rc == 1 and "has a sheet 'Report' that driftsheet did not create" in err and err.count("\n") == 1
    assert digest(path) == before


def test_a_users_own_forecast_sheet_is_never_replaced_nor_read(tmp_path, capsys):
    path = new_book(tmp_path)
    assert cli("wind", path, "--csv", CSV, capsys=capsys)[0] == 0
    wb = openpyxl.load_workbook(path)
    del wb[L.FORECAST_SHEET]
    mine = wb.create_sheet(L.FORECAST_SHEET)
    for r in range(1, 40):  # what a user might keep there: anything at all
        mine.cell(r, 1, f"note {r}")
        mine.cell(r, 4, "sunny" if r % 2 else r * 1.5)
    wb.save(path)
    before = digest(path)
    rc, out, err = cli("wind", path, "--csv", CSV, capsys=capsys)
    assert rc == 1 and "has a sheet 'Forecast' that driftsheet did not create" in err and digest(path) == before
    # a run does not read it (no TypeError), says so, and leaves it alone
    rc, err = run(path, capsys)
    assert rc == 0 and "the sheet 'Forecast' is not driftsheet's" in err
    assert values(path, L.FORECAST_SHEET)[(3, 1)] == "note 3"
    rc, out, err = cli("window", path, capsys=capsys)
    assert rc == 1 and "has no 'Forecast' sheet of driftsheet's" in err


# ---------------------------------------------------------------------- 10: edits to driftsheet's Forecast sheet
def test_a_bad_cell_on_driftsheets_forecast_sheet_is_named(tmp_path, capsys):
    path = new_book(tmp_path)
    assert cli("wind", path, "--csv", CSV, capsys=capsys)[0] == 0
    wb = openpyxl.load_workbook(path)
    r = L.FORECAST_TABLE_ROW + 4
    wb[L.FORECAST_SHEET].cell(r, 7, "fast")
    wb.save(path)
    before = digest(path)
    for args in ([path, "--points", 300, "-q"], ["window", path, "--points", 300, "-q"]):
        rc, out, err = cli(*args, capsys=capsys)
        assert rc == 1 and err.count("\n") == 1, err
        assert f"sheet 'Forecast' cell G{r} (Speed, kt): is 'fast'; expected a speed in knots" in err
        assert "unexpected" not in err and digest(path) == before


# ---------------------------------------------------------------------- 5: a damaged or hostile record
def add_claims(path, *rows):
    """Rows appended to the record sheet, as anyone who unhides it can."""
    wb = openpyxl.load_workbook(path)
    ws = wb[L.RECORD_SHEET]
    r = ws.max_row + 1
    for i, row in enumerate(rows):
        for j, v in enumerate(row):
            cell = ws.cell(r + i, j + 1, v)
            cell.data_type = "s"  # text, even where it starts with "="
    wb.save(path)


def test_a_record_claiming_the_inputs_never_clears_them(tmp_path, capsys):
    path = ran_template(tmp_path, *RUN)
    f214 = L.F214_AREA.data_range()
    inputs = " ".join([f214] + [L.input_cell(k) for a in L.INPUT_AREAS for k in a.keys])
    add_claims(path, ("cells", L.MAIN_SHEET, inputs), ("cells", L.MAIN_SHEET, "B1:E2 Z500"))
    wb = openpyxl.load_workbook(path)
    wb[L.MAIN_SHEET]["Z500"] = "the user's note"
    wb.save(path)
    before = {p: v for p, v in values(path).items() if p[1] < 7}
    rc, err = run(path, capsys)
    assert rc == 0
    assert "claims" in err and re.search(r"claims [\d,]+ input cells \(such as", err) and "outside driftsheet's Results area" in err
    after = values(path)
    assert {p: v for p, v in after.items() if p[1] < 7} == before
    assert after[(500, 26)] == "the user's note"
    assert run(path, capsys)[0] == 0 and named_value(read_book(path), "mass_kg") == 8


@pytest.mark.parametrize("claim,words", [
    ("A1:XFD1048576", "which is not a cell or a block of cells of at most 20,000"),
    ("foo", "claims 'foo', which is not a cell"),
    ("A0", "claims 'A0'"),
    ("=SUM(A1)", "claims '=SUM(A1)'"),
])
def test_garbage_and_huge_claims_are_ignored_with_a_warning(tmp_path, capsys, claim, words):
    path = ran_template(tmp_path, *RUN)
    add_claims(path, ("cells", L.MAIN_SHEET, claim), ("sheet", "My data"), ("stuff", "x"))
    rc, err = run(path, capsys)
    assert rc == 0 and words in err, err
    assert "claims the sheet 'My data', which is not one of driftsheet's" in err
    assert "holds 'stuff', which driftsheet does not write" in err


# ---------------------------------------------------------------------- 11, 12: names as Excel writes them
def with_name(path, name, text):
    """The book with the defined name ``name`` pointing at ``text`` (as Excel writes it)."""
    def edit(xml):
        pat = re.compile(rb'(<definedName name="' + name.encode() + rb'"[^>]*>)(.*?)(</definedName>)')
        assert pat.search(xml), name
        return pat.sub(lambda m: m.group(1) + text.replace("&", "&amp;").encode() + m.group(3), xml)
    path.write_bytes(rewrite(path.read_bytes(), {"xl/workbook.xml": edit}))


@pytest.mark.parametrize("name,text,words", [
    ("mass_kg", "'Input & Output'!#REF!", "the defined name 'mass_kg' (Rocket dry mass) points to a deleted cell "
                                         "(#REF!)"),
    ("f214_input", "'Input & Output'!$B:$E", "the defined name 'f214_input' (F214 wind forecast) refers to whole "
                                            "columns B:E"),
    ("apogee_ft", "'Input & Output'!$52:$52", "the defined name 'apogee_ft' (Apogee altitude) refers to whole rows"),
    ("seed", "'Input & Output'!$C$60,'Input & Output'!$C$61", "not one block of cells (several areas"),
    ("results", "'Input & Output'!#REF!", "the defined name 'results' (the top-left cell of the Results area) "
                                         "points to a deleted cell"),
    ("results", "'Input & Output'!$XFD$1048570", "where the Results area"),
    ("results", "'Input & Output'!$H$1048500", "does not fit on the sheet"),
])
def test_names_in_the_forms_excel_writes_get_one_line(tmp_path, capsys, name, text, words):
    path = new_book(tmp_path)
    with_name(path, name, text)
    before = digest(path)
    rc, err = run(path, capsys)
    assert rc == 1 and words in err and err.count("\n") == 1, err
    assert "unexpected" not in err and digest(path) == before


def test_a_deleted_optional_input_may_lose_its_name(tmp_path, capsys):
    """The Range sheet deleted (a range given by its radius has no use for it): Excel leaves
    the polygons' names at #REF!. The line names the cells it expects, and says the name of an
    optional input may go instead; without it the run takes the default (no polygon). A
    required input's line does not offer that."""
    path = new_book(tmp_path)
    with_name(path, "range_polygon", "#REF!")
    rc, err = run(path, capsys)
    assert rc == 1 and err.count("\n") == 1
    assert (f"expected a block of cells such as {a1.qualified(L.RANGE_SHEET, L.RANGE_AREA.data_range())}. Point it "
            f"at the input's cell in Formulas > Name Manager, or delete the name to take the default (none)") in err
    wb = openpyxl.load_workbook(path)
    del wb.defined_names["range_polygon"]
    wb.save(path)
    rc, out, err = cli(path, "--points", 200, "--no-save", "--json", capsys=capsys)
    assert rc == 0 and json.loads(out)["inputs"]["range_polygon"] == []
    with_name(path, "mass_kg", "'Input & Output'!#REF!")
    rc, err = run(path, capsys)
    assert rc == 1 and "delete the name" not in err


# ---------------------------------------------------------------------- 6, 7: moved areas, inserted rows
def libreoffice_edit(tmp_path, jobs):
    """Apply edits through LibreOffice (the session's one office, for every book)."""
    import session_office
    spec = tmp_path / "job.json"
    spec.write_text(json.dumps([dict(j, **{"in": str(j["in"]), "out": str(j["out"])}) for j in jobs]))
    p = session_office.run_script(HERE / "uno_edit_book.py", tmp_path / "profile", spec, timeout=240)
    assert p.returncode == 0, p.stderr
    for j in jobs:
        assert j["out"].exists()


@pytest.fixture(scope="module")
def edited(tmp_path_factory):
    """A run book, and copies of it edited in LibreOffice: the Results area cut and pasted
    to R3; the same, then the moved copy cleared and a note typed where the area was; a
    row inserted inside the F214 table; two rows deleted through the Results area's
    warnings."""
    d = tmp_path_factory.mktemp("edited")
    base = ran_template(d, *RUN, name="base.xlsx")
    r0, c0 = L.RESULTS.title()
    last = r0 + L.ResultsLayout.HEIGHT
    area = f"H{r0}:P{last}"
    row_in_f214 = a1.span(L.F214_AREA.data_range())[0] + 10
    jobs = [dict(name="moved", edits=[["move", area, "R3"]]),
            dict(name="moved-cleared", edits=[["move", area, "R3"], ["clear", f"R3:Z{last}"],
                                              ["set", "I5", "my own note"]]),
            dict(name="inserted", edits=[["insert_rows", row_in_f214, 1]]),
            dict(name="inserted-twice", edits=[["insert_rows", row_in_f214, 1], ["insert_rows", r0 + 40, 2]])]
    for j in jobs:
        j.update({"in": base, "out": d / f"{j['name']}.xlsx"})
    libreoffice_edit(d, jobs)
    return {j["name"]: j["out"] for j in jobs}


@pytest.mark.libreoffice
def test_a_results_area_moved_by_cut_and_paste_is_followed(edited, tmp_path, capsys):
    path = tmp_path / "moved.xlsx"
    shutil.copy(edited["moved"], path)
    rc, err = run(path, capsys, points=2000)        # not the edited book's 1,000: these are new results
    assert rc == 0, err
    wb = read_book(path)
    assert named_value(wb, "result_points") == 2000
    assert list(wb.defined_names["results"].destinations)[0][1] == "$R$3"
    assert results_only_in_the_area(path, (3, 18)) == {}
    # a second run changes nothing more, and finds nothing of the user's in the way
    assert run(path, capsys, points=2000)[0] == 0
    assert results_only_in_the_area(path, (3, 18)) == {}


@pytest.mark.libreoffice
def test_a_note_typed_where_the_moved_area_was_is_kept(edited, tmp_path, capsys):
    path = tmp_path / "cleared.xlsx"
    shutil.copy(edited["moved-cleared"], path)
    rc, err = run(path, capsys)
    assert rc == 0, err
    assert values(path)[(5, 9)] == "my own note"
    strays = results_only_in_the_area(path, (3, 18))
    assert strays == {(5, 9): "my own note"}


@pytest.mark.libreoffice
@pytest.mark.parametrize("name,shifted", [("inserted", 1), ("inserted-twice", 3)])
def test_inserted_rows_leave_no_stale_copy_of_the_results(edited, tmp_path, capsys, name, shifted):
    path = tmp_path / f"{name}.xlsx"
    shutil.copy(edited[name], path)
    # fewer points: one warning more than the run before ("Only 400 points")
    rc, err = run(path, capsys, points=400)
    assert rc == 0, err
    wb = read_book(path)
    texts = [v for v in values(path).values() if isinstance(v, str)]
    assert texts.count("Ellipse 3") == 1 and texts.count("Warnings") == 1
    assert results_only_in_the_area(path, L.RESULTS.title()) == {}
    assert named_value(wb, "result_points") == 400
    # the inputs moved down with the inserted rows and are read where they are now
    assert list(wb.defined_names["apogee_ft"].destinations)[0][1] != "$" + L.input_cell("apogee_ft")[0] + "$" + \
        L.input_cell("apogee_ft")[1:]
    assert named_value(wb, "apogee_ft") == 24000
    assert run(path, capsys)[0] == 0
    assert results_only_in_the_area(path, L.RESULTS.title()) == {}
