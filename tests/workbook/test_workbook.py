"""The workbook: template, reading by defined name, results written back, reruns, saving."""
import io
import json
import os
import re
import zipfile
from pathlib import Path

import numpy as np
import openpyxl
import pytest

from driftsheet import Inputs, simulate
from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.model.inputs import BOOK_SPECS as SPECS, paper_example
from driftsheet.xlsx.ooxml import sheet_parts
from driftsheet.workbook.template import template_bytes
from driftsheet.workbook.reader import read_book_inputs

from helpers import cli, committed_template_path, digest, named_value, new_book, read_book, rewrite, set_cell

NUMERIC = [s.key for s in SPECS if s.key not in L.TABLE_AREAS]  # every single-value input is a number


def test_committed_template_is_what_the_code_generates():
    assert committed_template_path().read_bytes() == template_bytes()


def test_template_round_trip_gives_the_paper_defaults(tmp_path):
    path = new_book(tmp_path)
    book = read_book_inputs(path, path.read_bytes())
    assert Inputs.from_dict(book.values) == Inputs.from_dict(paper_example())
    assert book.results_anchor == L.RESULTS.title() and not book.notes


def test_every_input_has_a_defined_name_units_and_an_input_style(tmp_path):
    """Every input on its sheet of the layout: its name there, its label, unit and style."""
    wb = openpyxl.load_workbook(new_book(tmp_path))
    for spec in SPECS:
        assert spec.key in wb.defined_names, spec.key
        sheet = L.input_sheet(spec.key)
        if spec.key in L.TABLE_AREAS:
            rng = L.TABLE_AREAS[spec.key].data_range()
            assert list(wb.defined_names[spec.key].destinations)[0] == (sheet, a1.qualified("x", rng).split("!")[1])
            continue
        assert list(wb.defined_names[spec.key].destinations)[0][0] == sheet
        ws = wb[sheet]
        r, c = a1.rc(L.input_cell(spec.key))
        assert ws.cell(r, c - 1).value == spec.label
        assert ws.cell(r, c + 1).value == spec.unit
        assert ws.cell(r, c).fill.fgColor.rgb.endswith("FFF2CC")
    covered = {(ws.title, str(rng)): dv for ws in wb for dv in ws.data_validations.dataValidation
               for rng in dv.sqref.ranges}
    r0, c0, r1, _ = a1.span(L.F214_AREA.data_range())
    vrb = f"{a1.ref(r0, c0 + 2)}:{a1.ref(r1, c0 + 2)}"
    assert (L.MAIN_SHEET, L.input_cell("mass_kg")) in covered and (L.MAIN_SHEET, vrb) in covered  # VRB: 0/1
    for spec in SPECS:  # every input cell carries the validation its rule gives
        if spec.key in L.TABLE_AREAS:
            continue
        dv = covered[L.input_sheet(spec.key), L.input_cell(spec.key)]
        want = spec.rule.validation(L.input_cell(spec.key))
        assert (dv.type, dv.formula1) == (want.kind, want.formula1), spec.key
        assert dv.error.startswith(spec.label) and dv.allow_blank == (not spec.required)
    assert "auto" in covered[L.MAIN_SHEET, L.input_cell("points")].formula1  # docs/inputs.md advertises points = auto


def test_inputs_are_read_from_moved_areas(tmp_path):
    """A user moves every area (Excel updates the defined names); the reader follows."""
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    for sheet, areas in L.AREAS_OF_SHEET.items():   # on each of the input sheets
        wb[sheet].move_range(f"B3:E{max(L.last_row(a) for a in areas)}", rows=60, cols=20)
    for name, dn in list(wb.defined_names.items()):
        sheet, rng = list(dn.destinations)[0]
        if name.startswith("result") or name == L.RESULTS_NAME:
            continue
        parts = []
        for p in rng.replace("$", "").split(":"):
            r, c = a1.rc(p)
            parts.append(a1.ref(r + 60, c + 20))
        dn.attr_text = a1.qualified(sheet, ":".join(parts))
    wb.save(path)
    book = read_book_inputs(path, path.read_bytes())
    assert Inputs.from_dict(book.values) == Inputs.from_dict(paper_example())
    r, c = a1.rc(L.input_cell("mass_kg"))
    assert book.locator.place("mass_kg") == f"sheet 'Input & Output' cell {a1.ref(r + 60, c + 20)} (Rocket dry mass)"


def test_missing_name_says_run_driftsheet_new(tmp_path, capsys):
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    del wb.defined_names["mass_kg"]
    wb.save(path)
    before = digest(path)
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and "'mass_kg'" in err and "driftsheet new" in err
    assert digest(path) == before


def run_template(tmp_path, capsys, *extra, points=3000, seed=7) -> Path:
    path = new_book(tmp_path)
    rc, out, err = cli(path, "--points", points, "--seed", seed, *extra, capsys=capsys)
    assert rc == 0, err
    return path


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    """The template run at 3,000 points, seed 7, once for the tests that only read it, and its
    full openpyxl load (their cell-by-cell reads of Landing Points need one)."""
    path = run_template(tmp_path_factory.mktemp("ran"), None)
    return path, openpyxl.load_workbook(path)


def test_result_cells_equal_simulate(ran):
    path, wb = ran
    r = simulate(paper_example(), points=3000, seed=7)
    names = L.RESULTS.names()
    for stem, _, _, summary_of in L.STATS_ROWS:
        for col, _ in L.STATS_COLUMNS:
            want = getattr(summary_of(r), col)
            assert named_value(wb, f"result_{stem}_{col}") == pytest.approx(want, rel=1e-12)
    for line in L.MEAN_PASS_LINES + L.SCATTER_LINES + L.RUN_LINES[:3]:
        got, want = named_value(wb, line.name), line.value(r, None)
        assert got == (pytest.approx(want, rel=1e-12) if isinstance(want, float) else want), line.name
    for i, el in enumerate(r.scatter.ellipses):
        for col, _, _ in L.ELLIPSE_COLUMNS:
            assert named_value(wb, f"result_ellipse{i + 1}_{col}") == pytest.approx(getattr(el, col), rel=1e-12)
    # the warnings, one a row from the named first cell, as the run gave them
    sheet, cell = list(wb.defined_names["result_warnings"].destinations)[0]
    r0, c0 = a1.rc(cell.replace("$", ""))
    rows = [wb[sheet].cell(r0 + i, c0).value for i in range(len(r.warnings))]
    assert rows == r.warnings and any("above the top of the wind data" in w for w in rows)
    assert set(names) <= set(wb.defined_names)


def test_output_sheets_hold_the_model_numbers(ran):
    path, wb = ran
    n = 3000
    r = simulate(paper_example(), points=n, seed=7)
    pts = wb[L.POINTS_SHEET]
    col = lambda ws, c, n, first=3: np.array([ws.cell(first + i, c).value for i in range(n)], dtype=float)
    np.testing.assert_allclose(col(pts, 2, n), r.east_m, atol=1e-3)
    np.testing.assert_allclose(col(pts, 3, n), r.north_m, atol=1e-3)
    rng, brg = r.range_bearing()
    np.testing.assert_allclose(col(pts, 4, n), rng, atol=1e-3)
    assert pts.cell(n + 2, 1).value == n and pts.cell(n + 3, 1).value is None
    # the chart sample holds at most CHART_MAX_POINTS, and says so
    assert L.CHART_MAX_POINTS < n
    assert pts.cell(3 + L.CHART_MAX_POINTS - 1, 9).value is not None
    assert pts.cell(3 + L.CHART_MAX_POINTS, 9).value is None
    assert "2,000 of 3,000" in pts.cell(*L.PointsLayout(8).note).value   # no boundary: 2 + 6 chart columns
    # the pad frame: east/north of the pad (no apogee offset in the paper's example)
    np.testing.assert_allclose(col(pts, 6, n), r.east_m, atol=1e-3)
    d2 = wb[L.DESCENT_SHEET]
    mp = r.mean_pass
    np.testing.assert_allclose(col(d2, 12, mp.n), mp.cum_time_s, rtol=1e-9)
    np.testing.assert_allclose(col(d2, 10, mp.n), mp.velocity_ms, rtol=1e-9)
    w = wb[L.WIND_SHEET]
    alt = col(w, 9, 248)
    assert alt[0] == 0 and alt[240] == 24000 and np.all(np.diff(alt) == 100)
    np.testing.assert_allclose(col(w, 10, 248), r.wind.speed_kt_at(alt), rtol=1e-9)


def _resolve(base_part: str, target: str) -> str:
    if target.startswith("/"):
        return target.lstrip("/")
    return os.path.normpath(os.path.join(os.path.dirname(base_part), target)).replace("\\", "/")


def chart_xml(path: Path) -> dict[str, list[str]]:
    """Sheet name -> the XML of each chart drawn on it."""
    with zipfile.ZipFile(path) as z:
        parts = sheet_parts(z)
        out = {}
        for name, part in parts.items():
            rels = part.replace("worksheets/", "worksheets/_rels/") + ".rels"
            if rels not in z.namelist():
                continue
            for drawing in re.findall(r'Target="([^"]*drawing[^"]*)"', z.read(rels).decode()):
                dpath = _resolve(part, drawing)
                drels = dpath.replace("drawings/", "drawings/_rels/") + ".rels"
                charts = re.findall(r'Target="([^"]*chart[^"]*)"', z.read(drels).decode())
                out[name] = [z.read(_resolve(dpath, c)).decode() for c in charts]
    return out


def test_native_charts_have_the_right_series(ran):
    path, _ = ran
    charts = chart_xml(path)
    assert L.MAIN_SHEET not in charts     # the landing scatter is on Landing Points, beside its data
    assert len(charts[L.POINTS_SHEET]) == 1 and len(charts[L.WIND_SHEET]) == 2 and len(charts[L.DESCENT_SHEET]) == 2
    sc = charts[L.POINTS_SHEET][0]
    refs = re.findall(r"<(?:c:)?f>([^<]*)</(?:c:)?f>", sc)
    assert "'Landing Points'!$I$3:$I$2002" in refs and "'Landing Points'!$J$3:$J$2002" in refs
    # landings, 3 ellipses, 4 markers (with the pad): the lines and markers on both
    # sides of the landings (LibreOffice draws the first series on top, Excel the last), each
    # named once in the legend
    titles = re.findall(r"<c:ser>.*?<c:tx><c:v>([^<]*)</c:v>", sc)
    marks = ["Sub-apogee point", "Mean-pass touchdown", "Scatter mean", "Pad"]
    lines = ["68.2 % ellipse", "95.4 % ellipse", "99.7 % ellipse"]
    assert titles == marks + lines + ["Landings (2,000)"] + lines + marks, titles
    hidden = [int(i) for i in re.findall(r'<c:legendEntry><c:idx val="(\d+)"/><c:delete val="1"/>', sc)]
    assert sorted(titles[i] for i in range(len(titles)) if i not in hidden) == sorted(set(titles))
    # the axes fit the landings and the boundary (issue 21: no fixed ±5,000 m hiding the ellipses)
    lims = [float(v) for _, v in re.findall(r'<(?:c:)?(max|min) val="([-0-9.eE+]+)"', sc)]
    (x_hi, x_lo, y_hi, y_lo) = lims[:4]
    wb = read_book(path)
    e, n = named_value(wb, "result_mean_pass_east_m"), named_value(wb, "result_mean_pass_north_m")
    assert x_lo < e < x_hi and y_lo < n < y_hi and x_lo <= 0 <= x_hi and y_lo <= 0 <= y_hi
    assert (x_hi - x_lo) < 10_000 and (x_hi, x_lo) != (5000.0, -5000.0)
    # issue 39: the ticks fall on 0 (they ran -2,500, -1,500, -500, 500): both axes' bounds are
    # whole multiples of one tick spacing, written as the major unit; and the landings are small
    # dots with no outline (3 pt squares with one buried the ellipses and the markers)
    for chart in (sc, charts[L.REPORT_SHEET][0]):
        lo_hi = [float(v) for _, v in re.findall(r'<(?:c:)?(max|min) val="([-0-9.eE+]+)"', chart)][:4]
        majors = {float(v) for v in re.findall(r'<c:majorUnit val="([-0-9.eE+]+)"/>', chart)}
        assert len(majors) == 1 and all(abs(v / min(majors) - round(v / min(majors))) < 1e-9 for v in lo_hi)
        assert lo_hi[1] <= 0 <= lo_hi[0] and lo_hi[3] <= 0 <= lo_hi[2]
        landings = re.search(r"<c:ser>(?:(?!</c:ser>).)*?<c:v>Landings \(2,000\)</c:v>.*?</c:ser>", chart).group(0)
        assert '<c:size val="2"/>' in landings and "<a:ln><a:noFill/></a:ln></c:spPr></c:marker>" in landings
    wind = " ".join(charts[L.WIND_SHEET])
    # speed (kt) every 100 ft over the flight's heights: data from the ground (750 ft, so 800)
    # to the table's top (24,000), held from there to the axis's top (27,500: 24,750 ft + 10 %)
    assert "'Plot 1 - Wind Profile'!$J$11:$J$243" in wind and "'Plot 1 - Wind Profile'!$J$243:$J$278" in wind
    descent = " ".join(charts[L.DESCENT_SHEET])
    assert "'Plot 2 - Descent'!$L$3:$L$242" in descent  # time since apogee per slice


def workbook_state(path: Path):
    wb = read_book(path)
    cells = {}
    for ws in wb.worksheets:
        for row in ws.iter_rows():
            for c in row:
                if c.value is not None:
                    cells[(ws.title, c.coordinate)] = c.value
    run_at = list(wb.defined_names["result_run_at"].destinations)[0]
    cells.pop((run_at[0], run_at[1].replace("$", "")), None)
    # the record's fingerprints of what was written include the run's time, and so does the
    # Report's footer: leave them out too
    for key in [k for k in cells if k[0] == L.RECORD_SHEET and k[1].startswith("D")
                or k[0] == L.REPORT_SHEET and isinstance(cells[k], str)
                and re.search(r"Run \d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC", cells[k])]:
        cells.pop(key)
    names = {n: dn.attr_text for n, dn in wb.defined_names.items()}
    with zipfile.ZipFile(path) as z:
        charts = sorted(n for n in z.namelist() if n.startswith("xl/charts/"))
    return wb.sheetnames, cells, names, charts


def test_rerun_is_idempotent(tmp_path, capsys):
    path = run_template(tmp_path, capsys, seed=3)
    first = workbook_state(path)
    assert cli(path, "--points", 3000, "--seed", 3, capsys=capsys)[0] == 0
    second = workbook_state(path)
    assert first[0] == second[0] and first[2] == second[2] and first[3] == second[3]
    assert first[1] == second[1]


def test_users_content_survives_a_run(tmp_path, capsys):
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    notes = wb.create_sheet("My notes")
    notes["A1"] = "Launch window 10:00-16:00"
    notes["B2"] = "=1+1"
    notes.column_dimensions["A"].width = 44
    from openpyxl.comments import Comment
    notes["A1"].comment = Comment("checked with the RSO", "me")
    from openpyxl.workbook.defined_name import DefinedName
    wb.defined_names["my_window"] = DefinedName("my_window", attr_text="'My notes'!$A$1")
    note = f"B{L.INPUTS_LAST_ROW + 5}"   # below every input area
    wb[L.MAIN_SHEET][note] = "Flight card 42"
    wb.save(path)
    assert cli(path, "--points", 500, "--seed", 1, capsys=capsys)[0] == 0
    wb = openpyxl.load_workbook(path)
    assert wb["My notes"]["A1"].value == "Launch window 10:00-16:00" and wb["My notes"]["B2"].value == "=1+1"
    assert wb["My notes"]["A1"].comment.text == "checked with the RSO"
    assert wb["My notes"].column_dimensions["A"].width == 44
    assert wb.defined_names["my_window"].attr_text == "'My notes'!$A$1"
    assert wb[L.MAIN_SHEET][note].value == "Flight card 42"
    assert wb[L.MAIN_SHEET][L.input_cell("mass_kg")].fill.fgColor.rgb.endswith("FFF2CC")
    assert len(wb[L.MAIN_SHEET].data_validations.dataValidation) >= 20


def test_output_option_leaves_the_input_byte_identical(tmp_path, capsys):
    path = new_book(tmp_path)
    before = digest(path)
    out = tmp_path / "results.xlsx"
    assert cli(path, "-o", out, "--points", 500, "--seed", 1, capsys=capsys)[0] == 0
    assert digest(path) == before
    assert named_value(read_book(out), "result_points") == 500


def test_failed_save_leaves_the_original_intact(tmp_path, capsys, monkeypatch):
    path = new_book(tmp_path)
    cli(path, "--points", 300, "--seed", 1, capsys=capsys)
    before = digest(path)

    def full_disk(*a, **k):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "fsync", full_disk)
    rc, out, err = cli(path, "--points", 300, "--seed", 2, capsys=capsys)
    assert rc == 1 and "No space left on device" in err and "unchanged" in err
    assert digest(path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["book.xlsx"]


@pytest.mark.parametrize("key", NUMERIC)
def test_a_typo_in_any_numeric_input_names_its_cell(tmp_path, capsys, key):
    path = new_book(tmp_path)
    cell = set_cell(path, key, "12x")
    before = digest(path)
    rc, out, err = cli(path, capsys=capsys)
    spec = {s.key: s for s in SPECS}[key]
    assert rc == 1
    assert f"sheet '{L.input_sheet(key)}' cell {cell} ({spec.label})" in err and "'12x'" in err and "expected" in err
    assert digest(path) == before


def test_a_typo_in_the_f214_table_names_its_cell(tmp_path, capsys):
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    wb[L.MAIN_SHEET]["E9"] = "2O"  # the 5 kft row's speed, letter O for zero
    wb.save(path)
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and "cell E9 (F214 Input row 4, Speed)" in err and "'2O'" in err


def test_formula_inputs_use_their_saved_value(tmp_path, capsys):
    path = new_book(tmp_path)
    data = path.read_bytes()
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        part = sheet_parts(z)[L.MAIN_SHEET]

    mass = L.input_cell("mass_kg")

    def with_formula(xml, cached):
        v = f"<v>{cached}</v>" if cached else ""
        return re.sub(f'<c r="{mass}"([^>]*)><v>8</v></c>'.encode(), f'<c r="{mass}"\\1><f>4*2.5</f>{v}</c>'.encode(),
                      xml)
    path.write_bytes(rewrite(data, {part: lambda x: with_formula(x, "10")}))
    rc, out, err = cli(path, "--points", 200, "--seed", 1, "--json", capsys=capsys)
    assert rc == 0, err
    assert json.loads(out)["inputs"]["mass_kg"] == 10
    wb = openpyxl.load_workbook(path)
    assert wb[L.MAIN_SHEET][mass].value == "=4*2.5"  # the formula is kept
    path.write_bytes(rewrite(data, {part: lambda x: with_formula(x, None)}))
    before = digest(path)
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and f"cell {mass}" in err and "open and save the workbook in Excel or LibreOffice" in err.replace(
        "Open and save", "open and save")
    assert digest(path) == before


def test_numeric_text_in_cells_is_accepted(tmp_path, capsys):
    path = new_book(tmp_path)
    set_cell(path, "apogee_ft", "20000")
    rc, out, err = cli(path, "--points", 100, "--seed", 1, "--json", capsys=capsys)
    assert rc == 0 and json.loads(out)["inputs"]["apogee_ft"] == 20000


def test_xlsm_input_is_accepted(tmp_path, capsys):
    path = tmp_path / "book.xlsm"
    path.write_bytes(template_bytes())
    rc, out, err = cli(path, "--points", 100, "--seed", 1, "-q", capsys=capsys)
    assert rc == 0, err


def _print_scale(widths: dict[int, float], c0: int, c1: int, margins, pad_px: float) -> float:
    """The fit-to-width scale of columns c0 to c1 on landscape A4 (842 pt wide): Excel draws a
    column of width w (in Calibri 11's 7-pixel digits) as 7·w pixels at 96 dpi (ECMA-376
    18.3.1.13, the padding counted in w); LibreOffice adds ``pad_px`` more to each column."""
    width_pt = sum(7 * widths.get(c, 8.43) + pad_px for c in range(c0, c1 + 1)) * 72 / 96
    return min(1.0, (842 - 72 * (margins[0] + margins[1])) / width_pt)


def test_the_main_sheet_prints_one_page_wide_at_7_pt_or_more():
    """Issue 21, item 11, and issue 39: the print area is the inputs and the Results columns,
    landscape, one page wide and as many tall as its rows take (a wrapped note or result makes
    its row taller: fitted to two pages, the notes and the advice were cut), and Calibri 11
    prints at 7 pt or more: at a scale of 7/11 the columns fit the page's width, as Excel and as
    LibreOffice count them. (What LibreOffice prints is in test_excel_validity.py.)"""
    import re

    from driftsheet.xlsx.sheetxml import page_setup_xml
    from driftsheet.workbook.template import MAIN_WIDTHS
    setup = L.PRINT[L.MAIN_SHEET]
    r0, c0, r1, c1 = a1.span(setup.area)
    res_row, res_col = a1.rc(L.RESULTS.anchor)
    assert (r0, c0) == (1, 1) and c1 == res_col + L.ResultsLayout.WIDTH - 1
    assert r1 == max(L.INPUTS_LAST_ROW, res_row + L.ResultsLayout.HEIGHT - 1)   # every input and result
    tail = page_setup_xml(setup)[1]
    assert 'orientation="landscape"' in tail and 'fitToWidth="1" fitToHeight="0"' in tail
    margins = [float(v) for v in re.search(r'<pageMargins left="([\d.]+)" right="([\d.]+)" top="([\d.]+)" '
                                           r'bottom="([\d.]+)"', tail).groups()]
    for pad in (0, 5):   # Excel, LibreOffice
        assert _print_scale(MAIN_WIDTHS, c0, c1, margins, pad) >= 7 / 11, pad
    assert setup.title_rows == "1:1"


def test_a_drawn_seed_shows_whole_in_the_seed_cell():
    """A seed driftsheet drew (under 2**31: ten digits) typed back into the seed cell, as the
    Run section asks, shows whole: a General cell too narrow for it shows 2.15E+09. Excel fits
    d digits in a column of width w (7-pixel digits, 5 pixels of padding) where 7·w - 5 >= 7·d."""
    from driftsheet.workbook.template import MAIN_WIDTHS
    digits = len(str(2 ** 31 - 1))
    col = a1.rc(L.input_cell("seed"))[1]
    assert 7 * MAIN_WIDTHS[col] - 5 >= 7 * digits
    assert col == a1.rc(L.input_cell("points"))[1]      # and so does a count of passes up to 10 million


def test_the_other_input_sheets_print_on_one_page_at_11_pt_or_8():
    """The Range and Model tuning sheets print on one page each, their notes whole."""
    from driftsheet.workbook.template import INPUT_WIDTHS
    for name in (L.RANGE_SHEET, L.TUNING_SHEET):
        setup, widths = L.PRINT[name], INPUT_WIDTHS[name]
        assert (setup.fit_width, setup.fit_height) == (1, 1)
        page_w = (842 if setup.landscape else 595.3) - 72 * (setup.margins[0] + setup.margins[1])
        width_pt = sum(7 * widths[c] + 5 for c in widths) * 72 / 96
        assert page_w / width_pt >= 8 / 11, name


def test_a_whole_table_in_error_is_named_by_its_first_cell(tmp_path, capsys):
    """A polygon in latitude/longitude without a launch site is an error of the whole table:
    the line names the table's first cell and its title, not a defined name."""
    from helpers import cli, new_book
    book = new_book(tmp_path)
    wb = openpyxl.load_workbook(book)
    ws = wb[L.LAUNCH_AREA.sheet]
    r0, c0, _, _ = a1.span(L.LAUNCH_AREA.data_range())
    for i, (la, lo) in enumerate([(53.0, -1.0), (53.001, -1.0), (53.001, -1.001)]):
        ws.cell(r0 + i, c0 + 2, la)
        ws.cell(r0 + i, c0 + 3, lo)
    wb.save(book)
    rc, out, err = cli(book, "--points", 500, capsys=capsys)
    assert rc == 1 and err.count("\n") == 1
    assert (f"sheet '{L.RANGE_SHEET}' cell {a1.ref(r0, c0)} (Launch area polygon, the table from here): has vertices "
            f"in latitude/longitude but the launch site has none") in err


def test_every_inputs_note_is_its_cells_input_message(tmp_path):
    """The note beside an input is cut where the Results area begins (column E holds 14
    characters before H): Excel shows it whole as the cell's input message when the cell is
    selected. Every input of the sheet with a note has it, and its rule's error still."""
    from driftsheet.model.inputs import SPECS
    path = tmp_path / "t.xlsx"
    path.write_bytes(template_bytes())
    wb = openpyxl.load_workbook(path)
    by_cell = {(ws.title, str(d.sqref)): d for ws in wb for d in ws.data_validations.dataValidation}
    on_sheet = [s for s in SPECS if s.note and s.key in L.AREA_OF_KEY]
    assert len(on_sheet) >= 20
    for s in on_sheet:
        d = by_cell[L.input_sheet(s.key), L.input_cell(s.key)]
        assert (d.showInputMessage, d.promptTitle, d.prompt) == (True, s.label[:32], s.note), s.key
        assert d.type == "none" or (d.showErrorMessage and d.error.startswith(f"{s.label}: ")), s.key


def test_every_header_of_the_results_area_shows_whole_in_its_column():
    """Issue 21, item 11: a header wider than its column is cut where the next header starts
    ("Drives the advi"). Bold Calibri takes about a tenth more than the column's digit width."""
    from driftsheet.workbook.plan import blank_results
    from driftsheet.workbook.template import MAIN_WIDTHS
    cells, _ = blank_results()
    filled = {(c.row, c.col) for c in cells if c.value not in (None, "")}
    cut = [(a1.ref(c.row, c.col), c.value) for c in cells
           if c.style == "header" and isinstance(c.value, str) and (c.row, c.col + 1) in filled
           and len(c.value) * 1.1 > MAIN_WIDTHS.get(c.col, 8.43)]
    assert cut == []


def test_every_warning_is_in_the_results_area_however_many():
    """Past its eight rows the Results area said '... and 3 more', and the Report sheet sends
    its reader to the Results area for them: the last row now holds the rest, whole."""
    from driftsheet import simulate
    from driftsheet.model.inputs import paper_example
    from driftsheet.workbook import layout as L
    from driftsheet.workbook.plan import _results_cells
    r = simulate(paper_example(), points=200, seed=1)
    r.warnings[:] = [f"warning {i}" for i in range(11)]
    run = L.run_info(200)
    cells = {(c.row, c.col): c.value for c in _results_cells(L.RESULTS, r, run)[0]}
    rows = [cells[L.RESULTS.warning_cell(i)] for i in range(L.WARNING_ROWS)]
    assert rows[:7] == [f"warning {i}" for i in range(7)]
    assert rows[7] == "(4 warnings in this cell) warning 7 | warning 8 | warning 9 | warning 10"


def test_the_facts_above_a_table_are_never_dropped():
    """The Limits sheet has nine rows above its table: with notes and a best pad it held ten
    facts, and the best pad went; the last row now holds the rest, labelled."""
    from driftsheet.workbook.window_sheet import fit_facts
    rows = [(f"fact {i}", f"value {i}") for i in range(10)]
    assert fit_facts(rows, 10) == rows
    got = fit_facts(rows, 9)
    assert got[:8] == rows[:8] and got[8] == ("More", "fact 8: value 8; fact 9: value 9")


@pytest.mark.parametrize("sample", ["paper-example.xlsx", "launch-window.xlsx"])
def test_every_fact_of_the_report_sheet_shows_whole_in_its_columns(sample):
    """A fact's label ran under its value ("Range from pad ± 3σ, nor"), and a value wider than
    its columns ran past them ("2,870 m of the pad (the map's circle)"): each label fits the
    columns before its value; each value fits its own column on one line, or is wrapped in
    one cell merged across the columns up to the next block (or the page's edge), its row tall
    enough for its lines (15 pt a line of Calibri 11). Calibri's letters, spaces and
    punctuation average under nine-tenths of a digit's width (a: 0.48 em, i: 0.23, space: 0.23,
    a digit: 0.51), so a text takes at least 0.9 × its length ÷ the columns' width lines.
    What LibreOffice prints of it is in tests/workbook/test_libreoffice.py."""
    from driftsheet import simulate
    from driftsheet.outputs.report import report
    from driftsheet.workbook.report_sheet import LAYOUT, WIDTHS, report_sheet
    from driftsheet.xlsx.wrap import merges
    from driftsheet.workbook.reader import read_book_inputs
    from helpers import ROOT
    path = ROOT / "samples" / sample
    result = simulate(read_book_inputs(path, path.read_bytes()).values, points=2000, seed=1)
    facts = report(result, "now")
    sheet = report_sheet(result, "now")
    at = {(c.row, c.col): c for c in sheet.cells}
    merged = {(r, c0): c1 for r, c0, c1 in merges(sheet.cells)}
    heights = sheet.row_heights()

    def room(first, last):
        return sum(WIDTHS[c] for c in range(first, last + 1))
    blocks = ((LAYOUT.INPUT_COLS, LAYOUT.RESULT_COLS[0] - 2, facts.inputs),   # a column between the blocks
              (LAYOUT.RESULT_COLS, LAYOUT.LAST_COL, facts.results))
    wrapped = 0
    for (label_col, value_col), last, rows in blocks:
        for i, f in enumerate(rows, start=1):
            row = LAYOUT.facts_row + i
            assert at[(row, label_col)].value == f.label and at[(row, value_col)].value == f.text
            assert 0.9 * len(f.label) <= room(label_col, value_col - 1), f.label
            if 0.9 * len(f.text) <= room(value_col, value_col):
                continue                                   # one line in its own column
            wrapped += 1
            assert at[(row, value_col)].wrap and merged.get((row, value_col)) == last, (f.label, f.text)
            lines = -(-0.9 * len(f.text) // room(value_col, last))
            assert heights.get(row, 15.0) >= 15.0 * lines, (f.label, f.text, heights.get(row))
    assert wrapped                                         # the map's circle, at least
    assert facts.results_title.endswith("; the nominal descent's)") == (sample == "launch-window.xlsx")


def test_a_sheet_of_driftsheets_prints_what_it_wrote_not_a_long_lines_run():
    """The Limits sheet printed microscopic in LibreOffice: its 400-character best-pad line ran
    on to the right, and LibreOffice widened the page for it. A sheet of driftsheet's without
    a print area of its own prints its cells, tables, charts and pictures: a chart of 16 by
    10 cm at I12 covers 11 columns of 8.43 characters (7 px each: 59 px, 16 cm = 605 px) and
    19 rows of 20 px (10 cm = 378 px)."""
    from driftsheet.workbook.cells import Cell, Chart, Sheet
    from driftsheet.xlsx.package import Package
    from driftsheet.xlsx.sheetxml import print_extent
    from driftsheet.workbook.writer import StylesPart, print_names, write_sheet
    sheet = Sheet(L.LIMITS_SHEET, [Cell(2, 2, "x" * 400)], charts=[Chart(L.LIMITS_SHEET, "I12", "t", "x", "y", [],
                                                                         size_cm=(16.0, 10.0))],
                  print_setup=L.PrintSetup(True, 1, 0))
    assert print_extent(sheet) == (30, 19)
    pkg = Package.from_bytes(template_bytes())
    write_sheet(pkg, sheet, StylesPart(pkg))
    names = print_names(pkg, sheet)
    area = next(d for (n, _), d in names.items() if n == "_xlnm.Print_Area")
    assert area.text == a1.qualified(L.LIMITS_SHEET, "A1:S30")
    # the user's input sheets keep none: what they add there prints too
    assert print_names(pkg, Sheet(L.RANGE_SHEET, [], print_setup=L.PRINT[L.RANGE_SHEET]))[
        ("_xlnm.Print_Area", [s.name for s in pkg.sheets()].index(L.RANGE_SHEET))] is None


def test_the_flights_sheet_prints_at_full_size_across_pages_with_its_names_and_headers():
    """Its 35 columns fitted to one page wide printed at 2.6 pt: it prints at full size over
    as many pages as its columns take, the flights' names (column A) and the two header rows
    repeated on each, as Excel writes such print titles."""
    from driftsheet.workbook.flights import flights_template_bytes
    from driftsheet.xlsx.package import Package
    pkg = Package.from_bytes(flights_template_bytes())
    idx = [s.name for s in pkg.sheets()].index(L.FLIGHTS_SHEET)
    names = {(d.name, d.local_sheet_id): d.text for d in pkg.defined_names()}
    assert names[("_xlnm.Print_Titles", idx)] == "'Flights'!$A:$A,'Flights'!$1:$2"
    assert ("_xlnm.Print_Area", idx) not in names         # the user's sheet: flights added below it print too
    xml = pkg.get(pkg.sheet_part(L.FLIGHTS_SHEET)).decode()
    assert "fitToPage" not in xml and 'orientation="landscape"' in xml


def test_the_notes_that_send_a_user_to_another_sheet_name_the_layouts_sheet():
    """The radii's notes say where their polygon goes ("on the Range sheet"): the model words
    it, the layout places the table, and a sheet renamed in one must be renamed in the other."""
    from driftsheet.model.inputs import SPEC_BY_KEY
    for radius, table in (("range_radius_m", L.RANGE_AREA), ("launch_area_radius_m", L.LAUNCH_AREA)):
        assert f"on the {table.sheet} sheet" in SPEC_BY_KEY[radius].note
        assert L.input_sheet(radius) != table.sheet        # it is another sheet, which the note must name


def test_a_wrapped_result_is_sized_to_the_books_own_columns(tmp_path, capsys):
    """Issue 39: a long result (the advice) wraps in one cell merged across the Results area,
    its row as tall as its lines in the columns the book has: here narrowed by the user (a book
    of an older template had narrower ones too). The older template's fit to one page wide
    and two tall would print the grown rows under 7 pt: it becomes as many pages as the rows
    take. Calibri's characters average under 0.9 of a digit's width."""
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    ws = wb[L.MAIN_SHEET]
    r, c = L.RESULTS.names()["result_advice"]
    for col in range(c, c + 4):
        ws.column_dimensions[a1.column_letters(col)].width = 6
    ws.page_setup.fitToHeight = 2
    wb.save(path)
    assert cli(path, "--points", 300, "--seed", 1, "-q", capsys=capsys)[0] == 0
    wb = openpyxl.load_workbook(path)
    ws = wb[L.MAIN_SHEET]
    advice = ws.cell(r, c).value
    merged = next(m for m in ws.merged_cells.ranges if (m.min_row, m.min_col) == (r, c))
    room = sum(ws.column_dimensions[a1.column_letters(k)].width or 8.43 for k in range(merged.min_col, merged.max_col + 1))
    assert ws.cell(r, c).alignment.wrap_text and len(advice) > 200
    assert ws.row_dimensions[r].height >= 15.0 * -(-0.9 * len(advice) // room), (ws.row_dimensions[r].height, room)
    assert ws.page_setup.fitToWidth == 1 and ws.page_setup.fitToHeight == 0
