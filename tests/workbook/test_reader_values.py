"""The book reader (no openpyxl on a run's way) gives every kind of cell the value openpyxl's
own read-only reader gives: the independent check of :class:`driftsheet.workbook.xlsx_reader.Book`."""
import datetime as dt
import io

import openpyxl
import pytest
from openpyxl.cell.rich_text import CellRichText, TextBlock
from openpyxl.cell.text import InlineFont

from driftsheet.errors import FileProblem
from driftsheet.workbook.reader import FormulaWithoutValue
from driftsheet.workbook.xlsx_reader import Book, BookSource, excel_date

VALUES = [5, -12, 2.5, 1e-9, 123456789012, "text", " 7 ", "VRB", True, False, "#N/A", "#REF!",
          dt.datetime(2026, 1, 2, 3, 4, 5), dt.datetime(1900, 1, 15), None]


def book_bytes(date1904=False):
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "S"
    for i, v in enumerate(VALUES, start=1):
        ws.cell(i, 1, v)
    ws.cell(1, 2, CellRichText(["bold ", TextBlock(InlineFont(b=True), "part")]))
    ws.cell(2, 2, "=1+1")                     # openpyxl saves no result: none was ever computed
    ws.cell(3, 2, 44000).number_format = "dd/mm/yyyy"
    ws.cell(4, 2, 0.5).number_format = "[Red]0.00"   # a colour, not a date
    ws.cell(5, 2, 45000).number_format = '"day "0'   # quoted text, not a date
    ws.cell(20, 3, "far")
    if date1904:
        wb.epoch = openpyxl.utils.datetime.CALENDAR_MAC_1904
    buf = io.BytesIO()
    wb.save(buf)
    return buf.getvalue()


@pytest.mark.parametrize("date1904", [False, True])
def test_every_kind_of_cell_reads_as_openpyxl_reads_it(date1904):
    data = book_bytes(date1904)
    theirs = openpyxl.load_workbook(io.BytesIO(data), read_only=True, data_only=True)["S"]
    want = {(c.row, c.column): c.value for row in theirs.iter_rows() for c in row if c.value is not None}
    ours = Book(data)["S"]
    got = {k: c.value for k, c in ours.cells.items() if c.value is not None}
    assert got == want
    rows = list(ours.iter_rows())
    assert len(rows) == 20 and all(len(r) == 3 for r in rows) and rows[19][2] == "far" and rows[16] == (None,) * 3


def test_a_formula_without_a_saved_result_is_said_so_and_one_with_it_reads_its_result():
    data = book_bytes()
    src = BookSource(Book(data))
    with pytest.raises(FormulaWithoutValue):
        src.value("S", "B2")
    assert src.value("S", "A13") == "the date/time 2026-01-02 03:04:05"
    # a saved result (as Excel and LibreOffice write it) is read through
    xml = (b'<?xml version="1.0"?><worksheet xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main">'
           b'<sheetData><row r="1"><c r="A1"><f>2*3</f><v>6</v></c><c r="B1" t="str"><f>"a"&amp;"b"</f><v>ab</v></c>'
           b'<c r="C1" t="inlineStr"><is><t>inline</t></is></c></row></sheetData></worksheet>')
    import zipfile
    zin = zipfile.ZipFile(io.BytesIO(data))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        for i in zin.infolist():
            z.writestr(i, xml if i.filename == "xl/worksheets/sheet1.xml" else zin.read(i))
    src = BookSource(Book(out.getvalue()))
    assert (src.value("S", "A1"), src.value("S", "B1"), src.value("S", "C1")) == (6, "ab", "inline")


def test_a_sheet_with_entities_or_broken_xml_is_refused_naming_the_file():
    import zipfile
    data = book_bytes()
    for body, words in ((b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaa">]><worksheet>&a;</worksheet>',
                         "XML bomb"), (b"<worksheet><sheetData><row>", "not well-formed")):
        zin = zipfile.ZipFile(io.BytesIO(data))
        out = io.BytesIO()
        with zipfile.ZipFile(out, "w") as z:
            for i in zin.infolist():
                z.writestr(i, body if i.filename == "xl/worksheets/sheet1.xml" else zin.read(i))
        with pytest.raises(FileProblem, match=words) as e:
            Book(out.getvalue(), "b.xlsx")["S"]
        assert str(e.value).startswith("b.xlsx: ")


def test_date_serials():
    assert excel_date(1) == dt.datetime(1900, 1, 1) and excel_date(61) == dt.datetime(1900, 3, 1)
    assert excel_date(45658) == dt.datetime(2025, 1, 1) and excel_date(0, True) == dt.datetime(1904, 1, 1)


def test_a_percent_typed_as_excel_stores_it_is_read_as_the_cell_shows_it(tmp_path, capsys):
    """Typed as 5% (or 2.5%), Excel stores 0.05 (0.025) in a percent format: the threshold and
    the failure chances are read as the cell shows them, 5 and 2.5 %; a number that is not a
    percentage (the mass) is read as stored whatever its format, and a percent input in an
    ordinary format as typed."""
    import json

    from driftsheet.workbook import layout as L
    from helpers import ROOT, cli
    path = tmp_path / "book.xlsx"
    wb = openpyxl.load_workbook(ROOT / "samples" / "launch-window.xlsx")
    ws = wb[L.MAIN_SHEET]
    for key, value, fmt in (("outside_threshold_pct", 0.05, "0%"), ("p_main_fails_pct", 0.025, "0.0%"),
                            ("p_drogue_fails_pct", 0.5, "General"), ("mass_kg", 8.0, "0%")):
        cell = ws[L.input_cell(key)]
        cell.value, cell.number_format = value, fmt
    wb.save(path)
    rc, out, err = cli(path, "--points", 300, "--no-save", "--json", capsys=capsys)
    assert rc == 0, err
    inp = json.loads(out)["inputs"]
    assert inp["outside_threshold_pct"] == pytest.approx(5.0, rel=1e-12)
    assert inp["p_main_fails_pct"] == pytest.approx(2.5, rel=1e-12)
    assert inp["p_drogue_fails_pct"] == 0.5 and inp["mass_kg"] == 8.0
    assert json.loads(out)["probability_outside"]["threshold"] == pytest.approx(0.05, rel=1e-12)
