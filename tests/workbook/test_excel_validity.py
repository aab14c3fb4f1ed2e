"""Every file driftsheet writes opens clean in Excel, checked the way Excel would check it:
legal defined names, Zip64 only where a part needs it, parts valid against the ISO/IEC 29500
schemas (an independent validator, openxml-audit), the same bytes with or without lxml, a
book that prints as the RSO needs it, and .xlsm macros put back after LibreOffice."""
import json
import re
import shutil
import struct
import subprocess
import sys
import zipfile
from pathlib import Path

import openpyxl
import pytest
from openpyxl.utils import column_index_from_string   # openpyxl's converter: a check independent of ours

from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.xlsx.names import check_defined_names
from driftsheet.xlsx.package import Package

from helpers import ROOT, cli, committed_template_path, digest, named_value
from helpers import read_book

DATA = ROOT / "tests" / "data"
SAMPLES = sorted((ROOT / "samples").glob("*.xlsx"))


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> dict[str, Path]:
    """Every kind of file the project writes: both templates, every sample, a results book
    of each sample, an .xlsm after two runs, a calibration workbook, a flights template and
    a launch window."""
    d = tmp_path_factory.mktemp("written")
    out = {"template.xlsx": committed_template_path(), "template.xlsm": committed_template_path(".xlsm")}
    for s in SAMPLES:
        out[f"sample {s.name}"] = s
        if s.name.startswith("flights"):
            continue
        res = d / f"results-{s.name}"
        assert cli(s, "--points", 500, "--seed", 1, "-q", "-o", res)[0] == 0
        out[f"results {s.name}"] = res
    xlsm = d / "book.xlsm"
    shutil.copy(committed_template_path(".xlsm"), xlsm)
    for seed in (1, 2):
        assert cli(xlsm, "--points", 400, "--seed", seed, "-q")[0] == 0
    out["xlsm after two runs"] = xlsm
    flights = d / "flights.xlsx"
    shutil.copy(ROOT / "samples" / "flights-synthetic.xlsx", flights)
    assert cli("calibrate", flights)[0] == 0
    out["calibration"] = flights
    real = d / "real.xlsx"   # recorded tracks into a flights book, then its Verification sheet and chart
    assert cli("flight", *sorted((ROOT / "samples" / "real-descents").glob("*.csv")), "-o", real)[0] == 0
    assert cli("verify", real)[0] == 0
    out["verification"] = real
    new = d / "new-flights.xlsx"
    assert cli("new", "--flights", new)[0] == 0
    out["flights template"] = new
    window = d / "window.xlsx"   # the Launch Window sheet and its date-axis charts
    assert cli("window", ROOT / "samples" / "launch-window.xlsx", "--points", 300, "-q", "-o", window)[0] == 0
    out["launch window"] = window
    limits = d / "limits.xlsx"   # the Limits sheet and its charts
    assert cli("limits", ROOT / "samples" / "launch-window.xlsx", "--from", "2027-06-12T11:00Z", "--to",
               "2027-06-12T12:00Z", "--points", 2000, "-q", "-o", limits)[0] == 0
    out["limits"] = limits
    designed = d / "designed.xlsx"   # an import's Design sheet and the input cells it wrote
    assert cli("new", designed, "--from", ROOT / "samples" / "dual-deploy.ork", "-q")[0] == 0
    out["design import"] = designed
    return out


# ---------------------------------------------------------------------- defined names
# (the rules themselves are tested in tests/xlsx/test_names.py)
def test_every_defined_name_in_every_file_we_write_is_legal_in_excel(written):
    for what, path in written.items():
        names = [d.name for d in Package.from_bytes(path.read_bytes()).defined_names()]
        assert names or what.startswith(("sample flights", "calibration", "flights")), what
        check_defined_names(names)


# ---------------------------------------------------------------------- zip headers
def zip64_extras(path: Path) -> list[str]:
    """Parts whose local or central header carries a Zip64 extra (id 0x0001)."""
    data = path.read_bytes()
    out = []
    with zipfile.ZipFile(path) as z:
        for info in z.infolist():
            if any(struct.unpack_from("<H", info.extra, i)[0] == 1 for i in range(0, len(info.extra) - 3, 4)):
                out.append(f"central {info.filename}")
            off = info.header_offset
            name_len, extra_len = struct.unpack_from("<HH", data, off + 26)
            extra = data[off + 30 + name_len:off + 30 + name_len + extra_len]
            i = 0
            while i + 4 <= len(extra):
                hid, size = struct.unpack_from("<HH", extra, i)
                if hid == 1:
                    out.append(f"local {info.filename}")
                i += 4 + size
            local_sizes = struct.unpack_from("<II", data, off + 18)
            if local_sizes != (info.compress_size, info.file_size) and not info.flag_bits & 0x08:
                out.append(f"sizes disagree {info.filename}")
    return out


def test_no_part_carries_a_zip64_extra_it_does_not_need(written):
    for what, path in written.items():
        assert zip64_extras(path) == [], what


@pytest.mark.slow
def test_a_million_landings_still_need_no_zip64(tmp_path):
    out = tmp_path / "big.xlsx"
    assert cli(ROOT / "samples" / "paper-example.xlsx", "--points", 1_000_000, "--seed", 1, "-q", "-o", out)[0] == 0
    assert zip64_extras(out) == []


# ---------------------------------------------------------------------- schema validation
def validate(path: Path):
    from openxml_audit import OpenXmlValidator
    return OpenXmlValidator(max_errors=0).validate(str(path))


@pytest.mark.slow
def test_every_file_we_write_passes_the_schema_validator(written):
    for what, path in written.items():
        r = validate(path)
        errors = [f"{e.part_uri}: {e.description}" for e in r.errors
                  if getattr(e.severity, "value", "error") == "error"]
        assert errors == [], what


def test_the_validator_catches_what_we_fixed(tmp_path):
    """It is not a validator that passes anything: a chart without scatterStyle fails it."""
    from helpers import rewrite
    res = tmp_path / "res.xlsx"
    assert cli(committed_template_path(), "--points", 200, "--seed", 1, "-q", "-o", res)[0] == 0
    bad = tmp_path / "bad.xlsx"
    chart = next(n for n in zipfile.ZipFile(res).namelist() if n.startswith("xl/charts/"))
    bad.write_bytes(rewrite(res.read_bytes(), {chart: lambda x: x.replace(b'<c:scatterStyle val="lineMarker"/>',
                                                                          b"")}))
    errors = [e for e in validate(bad).errors if getattr(e.severity, "value", "error") == "error"]
    assert any("scatterStyle" in e.description or chart in (e.part_uri or "") for e in errors)
    assert not [e for e in validate(res).errors if getattr(e.severity, "value", "error") == "error"]


def test_charts_carry_scatter_style(written):
    with zipfile.ZipFile(written["results paper-example.xlsx"]) as z:
        charts = [z.read(n) for n in z.namelist() if n.startswith("xl/charts/")]
    # the scatter, two wind plots, two descent plots and the Report's scatter around the pad
    assert len(charts) == 6 and all(b'<c:scatterStyle val="lineMarker"/>' in c for c in charts)


# ---------------------------------------------------------------------- lxml or not
BUILD = """
import sys, hashlib
if sys.argv[1] == "no-lxml":
    sys.modules["lxml"] = None  # import lxml fails, as on a machine without it
import openpyxl.xml
from driftsheet.workbook.template import template_bytes
from driftsheet.excel.xlsm import xlsm_template_bytes
from driftsheet.workbook.flights import flights_template_bytes
print(openpyxl.xml.LXML, *(hashlib.sha256(b).hexdigest() for b in
      (template_bytes(), xlsm_template_bytes(), flights_template_bytes())))
"""


def test_the_same_bytes_with_or_without_lxml():
    import lxml  # noqa: F401  (openxml-audit brings it; the test needs both worlds)
    runs = {}
    for mode in ("lxml", "no-lxml"):
        p = subprocess.run([sys.executable, "-c", BUILD, mode], capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr
        runs[mode] = p.stdout.split()
    assert runs["lxml"][0] == "True" and runs["no-lxml"][0] == "False"  # openpyxl would write differently
    assert runs["lxml"][1:] == runs["no-lxml"][1:]


# ---------------------------------------------------------------------- driftsheet 0.1 books
@pytest.mark.parametrize("book", ["v0_1-template.xlsx", "v0_1-results.xlsx", "v0_1-template.xlsm"])
def test_a_0_1_book_with_f214_runs_and_comes_back_with_the_new_name(tmp_path, capsys, book):
    path = tmp_path / book
    shutil.copy(DATA / book, path)
    assert "f214" in {d.name for d in Package.from_bytes(path.read_bytes()).defined_names()}
    rc, out, err = cli(path, "--points", 300, "--seed", 5, capsys=capsys)
    assert rc == 0, err
    assert err.count("driftsheet 0.1") == 1 and "'f214'" in err and "f214_input" in err
    names = {d.name: d.text for d in Package.from_bytes(path.read_bytes()).defined_names()}
    assert "f214" not in names and names["f214_input"] == "'Input & Output'!$B$6:$E$25"
    wb = read_book(path)
    assert named_value(wb, "result_points") == 300
    rc, out, err = cli(path, "--points", 300, "--seed", 5, capsys=capsys)
    assert rc == 0 and "driftsheet 0.1" not in err  # told once
    check_defined_names(list(names))


def test_a_0_1_results_book_has_its_old_sheets_and_chart_replaced_not_refused(tmp_path, capsys):
    path = tmp_path / "old.xlsx"
    shutil.copy(DATA / "v0_1-results.xlsx", path)
    assert cli(path, "--points", 300, "--seed", 5, "-q", capsys=capsys)[0] == 0
    with zipfile.ZipFile(path) as z:
        charts = [n for n in z.namelist() if n.startswith("xl/charts/")]
        drawings = b"".join(z.read(n) for n in z.namelist() if n.startswith("xl/drawings/drawing"))
    assert len(charts) == 6 and b"Chart 1" not in drawings
    wb = read_book(path)
    assert [s for s in wb.sheetnames if s in L.OUTPUT_SHEETS] == list(L.OUTPUT_SHEETS)


def test_a_0_3_results_book_has_its_old_results_and_chart_cleared(tmp_path, capsys):
    """tests/data/v0_3-results.xlsx: the paper sample run by driftsheet 0.3.0 (500 points, seed
    1), its scatter's lines below the mean pass's and its chart on the main sheet. Run again,
    every cell of its old Results area that the new layout leaves out is cleared (a stale
    number left there would read as this run's), its chart goes, and nothing is refused."""
    from driftsheet.workbook.record import results_cells
    path = tmp_path / "old.xlsx"
    shutil.copy(DATA / "v0_3-results.xlsx", path)
    before = openpyxl.load_workbook(path)[L.MAIN_SHEET]
    r0, c0 = L.RESULTS.title()
    old = {(r, c) for r in range(r0, r0 + 98) for c in range(c0, c0 + 8) if before.cell(r, c).value is not None}
    assert len(old) > 250
    rc, out, err = cli(path, "--points", 300, "--seed", 5, capsys=capsys)
    assert rc == 0 and "claim" not in err, err
    book = openpyxl.load_workbook(path)
    after = book[L.MAIN_SHEET]
    now = results_cells((r0, c0))
    left = [a1.ref(r, c) for r, c in sorted(old - now) if after.cell(r, c).value is not None]
    assert left == [] and old - now
    # its inputs stay where its own names put them (its F214 Input area of 40 rows, not 100)
    assert named_value(book, "mass_kg") == 8 and after.cell(*L.RESULTS.line_cell(L.ResultsLayout.RUN_AT, 0)
                                                                    ).value == "Points (randomised passes)"
    pkg = Package.from_bytes(path.read_bytes())

    def charts_on(sheet):
        drawings = [r.target for r in pkg.rels(pkg.sheet_part(sheet)) if r.type.endswith("/drawing")]
        return sum(r.type.endswith("/chart") for d in drawings for r in pkg.rels(d))
    assert (charts_on(L.MAIN_SHEET), charts_on(L.POINTS_SHEET)) == (0, 1)


def test_a_0_1_json_file_with_f214_runs_with_a_note(tmp_path, capsys):
    from driftsheet.model.inputs import paper_example
    d = paper_example()
    d["f214"] = d.pop("f214_input")
    src = tmp_path / "old.json"
    src.write_text(json.dumps(d))
    rc, out, err = cli(src, "--points", 200, "--json", capsys=capsys)
    assert rc == 0 and "'f214'" in err and "f214_input" in json.loads(out)["inputs"]


# ---------------------------------------------------------------------- printing
def test_the_sheets_carry_a_page_setup(written):
    pkg = Package.from_bytes(written["results paper-example.xlsx"].read_bytes())
    for s in pkg.sheets():
        if s.state != "visible":
            continue
        xml = pkg.get(s.part)
        assert b"<pageSetup" in xml and b'fitToPage="1"' in xml, s.name
    names = {(d.name, d.local_sheet_id): d.text for d in pkg.defined_names()}
    idx = [s.name for s in pkg.sheets()].index(L.POINTS_SHEET)
    # the print area is the markers, the note (whole) and the chart, wherever the grown chart
    # data puts them: the paper sample has a boundary, so 2 + 6 + 2 columns of chart data
    place = L.PointsLayout(10)
    ws = openpyxl.load_workbook(written["results paper-example.xlsx"])[L.POINTS_SHEET]
    note = ws.cell(*place.note).value
    area = place.print_setup(len(note)).area
    assert names[("_xlnm.Print_Area", idx)] == a1.qualified(L.POINTS_SHEET, area)
    r0, c0, r1, c1 = a1.span(area)
    assert ws.cell(r0, c0).value == "Marker" and ws.cell(r0 + 2, c0).value == "Sub-apogee point"
    assert (c1 - place.note[1] + 1) * L.POINTS_COLUMN_WIDTH >= len(note)          # the note prints whole
    assert ws.column_dimensions[a1.column_letters(c0)].width >= len("Mean-pass touchdown")   # and the markers' names
    chart_row, chart_col = a1.rc(place.chart_anchor)
    assert c0 <= chart_col and chart_row + L.CHART_ROWS <= r1                      # and so does the chart


# ---------------------------------------------------------------------- macros that lost their way
@pytest.mark.libreoffice
def test_after_a_libreoffice_round_trip_driftsheet_warns_and_puts_the_macros_back(tmp_path, capsys):
    from oletools.olevba import VBA_Parser
    from driftsheet.excel.vba_project import XLWINGS_REFERENCE, bas_source
    from driftsheet.excel.xlsm import macro_problems, project_facts
    from helpers import soffice
    book = tmp_path / "book.xlsm"
    shutil.copy(committed_template_path(".xlsm"), book)
    assert cli(book, "--points", 300, "--seed", 1, "-q", capsys=capsys)[0] == 0
    out = tmp_path / "lo"
    p = soffice("--convert-to", "xlsm", "--outdir", str(out), str(book), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lo = out / "book.xlsm"
    problems = macro_problems(Package.from_bytes(lo.read_bytes()))
    assert "its VBA project has lost the reference to the xlwings add-in" in problems
    rc, _, err = cli(lo, "--points", 300, "--seed", 1, "-q", capsys=capsys)
    assert rc == 0 and "Press to Run will not work in Excel" in err and "driftsheet macros" in err
    before = read_book(lo, data_only=True)
    inputs = {s: before[L.MAIN_SHEET][L.input_cell(s)].value for s in ("mass_kg", "apogee_ft", "main_ft")}
    rc, msg, err = cli("macros", lo, capsys=capsys)
    assert rc == 0 and "put back" in msg, err
    pkg = Package.from_bytes(lo.read_bytes())
    assert macro_problems(pkg) == []
    facts = project_facts(pkg.get("xl/vbaProject.bin"))
    assert XLWINGS_REFERENCE.name in facts["references"] and "driftsheet" in facts["modules"]
    macros = {name: code for _, _, name, code in VBA_Parser(str(lo)).extract_macros()}
    assert macros["driftsheet.bas"] == bas_source()
    after = read_book(lo, data_only=True)
    assert {s: after[L.MAIN_SHEET][L.input_cell(s)].value for s in inputs} == inputs
    assert set(before.sheetnames) == set(after.sheetnames)
    # LibreOffice sees the button bound to our macro again
    probe = subprocess.run(["/usr/bin/python3", str(ROOT / "tests" / "excel" / "uno_probe.py"), str(lo),
                            str(tmp_path / "profile")], capture_output=True, text=True, timeout=240)
    assert probe.returncode == 0, probe.stderr
    buttons = json.loads(probe.stdout)["buttons"]
    assert [b["events"] for b in buttons if b["label"] == "Press to Run"] == [
        [["Script", "vnd.sun.star.script:VBAProject.driftsheet.PressToRun?language=Basic&location=document"]]]
    # a second repair has nothing to do, and leaves the book byte-identical
    before_digest = digest(lo)
    rc, msg, err = cli("macros", lo, capsys=capsys)
    assert rc == 0 and "nothing to do" in msg and digest(lo) == before_digest


# ---------------------------------------------------------------------- cells Excel would repair
_ROW = re.compile(rb"<(?:\w+:)?row\b[^>]*?\br=\"(\d+)\"[^>]*?(?:/>|>(.*?)</(?:\w+:)?row>)", re.S)
_CELL_REF = re.compile(rb"<(?:\w+:)?c\b[^>]*?\br=\"([A-Z]+)(\d+)\"")


def test_no_row_repeats_a_cell_or_puts_its_cells_out_of_order(written):
    """Excel offers to repair a sheet whose row holds one cell twice or out of order (and
    deletes what it cannot place): none of ours, with failure modes (the launch-window
    sample's results) or without."""
    for what, path in written.items():
        pkg = Package.from_bytes(path.read_bytes())
        for s in pkg.sheets():
            last_row = 0
            for m in _ROW.finditer(pkg.get(s.part)):
                r = int(m.group(1))
                assert r > last_row, (what, s.name, r)
                last_row = r
                cells = [(column_index_from_string(c.decode()), int(row)) for c, row in _CELL_REF.findall(m.group(2) or b"")]
                assert all(row == r for _, row in cells), (what, s.name, r)
                cols = [c for c, _ in cells]
                assert cols == sorted(set(cols)), (what, s.name, r, cols)


def test_no_defined_name_repeats_within_its_scope(written):
    for what, path in written.items():
        names = [(d.name.lower(), d.local_sheet_id) for d in Package.from_bytes(path.read_bytes()).defined_names()]
        assert len(names) == len(set(names)), what


def test_a_sheet_that_would_write_a_cell_twice_is_refused():
    from driftsheet.workbook.cells import Cell, Sheet, Table
    from driftsheet.xlsx.sheetxml import worksheet_xml
    import numpy as np
    t = Table(1, 1, ["a", "b"], ["", ""], [np.arange(3.0), np.arange(3.0)], ["0", "0"])
    for sheet, words in ((Sheet("x", [Cell(1, 2, "note")], [t]), "lies on the table"),
                         (Sheet("x", [], [t, Table(3, 2, ["c"], [""], [np.arange(2.0)], ["0"])]), "overlap"),
                         (Sheet("x", [Cell(9, 9, 1), Cell(9, 9, 2)]), "written twice")):
        with pytest.raises(ValueError, match=words):
            b"".join(worksheet_xml(sheet, lambda tag, fmt: 0))


# ---------------------------------------------------------------------- what Excel would repair or change
def with_calc_chain(path: Path, cells: list[str]) -> None:
    """A calculation chain over ``cells`` of the main sheet, as Excel writes one."""
    from driftsheet.xlsx.package import CT_PART, REL
    from driftsheet.workbook.template import package_bytes
    pkg = Package.from_bytes(path.read_bytes())
    body = "".join(f'<c r="{c}" i="1"/>' for c in cells)
    pkg.set("xl/calcChain.xml", ('<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n<calcChain xmlns="'
                                 'http://schemas.openxmlformats.org/spreadsheetml/2006/main">' + body +
                                 "</calcChain>").encode(),
            "application/vnd.openxmlformats-officedocument.spreadsheetml.calcChain+xml")
    pkg.add_rel(pkg.workbook_part, f"{REL}/calcChain", "xl/calcChain.xml")
    assert b"calcChain" in pkg.get(CT_PART)
    path.write_bytes(package_bytes(pkg))


def test_a_formula_replaced_takes_the_calc_chain_with_it(tmp_path, capsys):
    from helpers import new_book
    from driftsheet.xlsx.sheetxml import patch_cells
    from helpers import rewrite
    book = new_book(tmp_path)
    r0, c0 = a1.span(L.F214_AREA.data_range())[:2]
    cell = f"{a1.ref(r0, c0 + 3)}"
    part = Package.from_bytes(book.read_bytes()).sheet_part(L.MAIN_SHEET)
    # a speed worked out in the sheet, with the value Excel saved for it
    book.write_bytes(rewrite(book.read_bytes(), {part: lambda x: patch_cells(
        x, {(r0, c0 + 3): f'<c r="{cell}"><f>5*5</f><v>25</v></c>'})}))
    with_calc_chain(book, [cell])
    assert cli(book, "--points", 300, "-q", capsys=capsys)[0] == 0   # reads 25 kt; replaces no formula
    assert "xl/calcChain.xml" in Package.from_bytes(book.read_bytes())
    csv = ROOT / "samples" / "launch-window-winds.csv"
    assert cli("wind", book, "--csv", csv, "--time", "2027-06-12T12:00Z", capsys=capsys)[0] == 0
    pkg = Package.from_bytes(book.read_bytes())
    assert "xl/calcChain.xml" not in pkg and b"calcChain" not in pkg.get("[Content_Types].xml")
    assert not any(r.type.endswith("/calcChain") for r in pkg.rels(pkg.workbook_part))


def test_a_chain_over_other_cells_stays(tmp_path, capsys):
    from helpers import new_book
    book = new_book(tmp_path)
    wb = openpyxl.load_workbook(book)
    wb[L.MAIN_SHEET]["B200"] = "=1+1"
    wb.save(book)
    with_calc_chain(book, ["B200"])
    assert cli(book, "--points", 300, "-q", capsys=capsys)[0] == 0
    assert "xl/calcChain.xml" in Package.from_bytes(book.read_bytes())


def test_a_run_asks_excel_to_recalculate_the_users_formulas(tmp_path, capsys):
    from helpers import new_book
    book = new_book(tmp_path)
    assert cli(book, "--points", 300, "-q", capsys=capsys)[0] == 0
    xml = Package.from_bytes(book.read_bytes()).get("xl/workbook.xml")
    assert re.search(rb'<calcPr\b[^>]*\bfullCalcOnLoad="1"', xml)
    assert cli(book, "--points", 300, "--seed", 1, "-q", capsys=capsys)[0] == 0   # once is enough
    assert len(re.findall(rb"fullCalcOnLoad", Package.from_bytes(book.read_bytes()).get("xl/workbook.xml"))) == 1


def test_the_vba_project_gets_its_own_override_not_the_bin_default(tmp_path):
    from driftsheet.excel.xlsm import VBA_PART, xlsm_template_bytes
    from driftsheet.xlsx.package import CT
    pkg = Package.from_bytes(xlsm_template_bytes())
    ct = pkg.get("[Content_Types].xml")
    assert b'PartName="/xl/vbaProject.bin"' in ct and b'Extension="bin"' not in ct
    assert pkg.content_type(VBA_PART) == CT["bin"]


def test_a_hidden_active_tab_moves_to_a_visible_sheet(tmp_path, capsys):
    from helpers import new_book
    book = new_book(tmp_path)
    assert cli(book, "--points", 300, "-q", capsys=capsys)[0] == 0
    pkg = Package.from_bytes(book.read_bytes())
    hidden = [i for i, s in enumerate(pkg.sheets()) if s.state != "visible"]
    assert hidden
    wb = pkg.workbook_part
    pkg.set(wb, re.sub(rb'activeTab="\d+"', f'activeTab="{hidden[0]}" firstSheet="{hidden[0]}"'.encode(),
                       pkg.get(wb)))
    from driftsheet.workbook.template import package_bytes
    book.write_bytes(package_bytes(pkg))
    assert cli(book, "--points", 300, "-q", capsys=capsys)[0] == 0
    pkg = Package.from_bytes(book.read_bytes())
    view = re.search(rb"<workbookView\b[^>]*>", pkg.get(pkg.workbook_part)).group(0)
    states = [s.state for s in pkg.sheets()]
    for attr in (rb"activeTab", rb"firstSheet"):
        i = int(re.search(attr + rb'="(\d+)"', view).group(1))
        assert states[i] == "visible"
