"""Reading a book's inputs through the cell reader: a formula without a saved result said so,
a date as its words, a part that cannot be read worded for the user, a percent read as shown."""
import io
import zipfile

import openpyxl
import pytest

from driftsheet.errors import FileProblem
from driftsheet.workbook.reader import BookSource, FormulaWithoutValue, open_book
from driftsheet.xlsx.cell_reader import Book

from helpers import BROKEN, ENTITIES, every_kind_of_cell_book, rewrite


def test_a_formula_without_a_saved_result_is_said_so_and_one_with_it_reads_its_result():
    data = every_kind_of_cell_book()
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
    for body, words in ((ENTITIES, "XML bomb"), (BROKEN, "not well-formed")):
        with pytest.raises(FileProblem, match=words) as e:
            open_book("b.xlsx", rewrite(every_kind_of_cell_book(), {"xl/worksheets/sheet1.xml": lambda _, body=body: body}))["S"]
        assert str(e.value).startswith("b.xlsx: ")


def test_a_part_is_read_by_the_fast_parser_only_where_it_can_hold_no_dtd():
    """Parts are parsed by expat's C parser where they can hold no DTD, else by defusedxml:
    an entity is refused in every encoding the parser reads (a UTF-16 part's "<!DOCTYPE" is
    not the UTF-8 bytes the check looks for), and a part without one gives defusedxml's tree."""
    from xml.etree import ElementTree as ET

    from defusedxml import DefusedXmlException
    from defusedxml import ElementTree as DET

    from driftsheet.xlsx.xmltext import first_inside, parse
    doc = '<!DOCTYPE x [<!ENTITY a "aaaa">]><x><r>&a;</r></x>'
    for data in (doc.encode(), b"\xef\xbb\xbf" + doc.encode(), doc.encode("utf-16"), doc.encode("utf-16-le"),
                 doc.encode("utf-16-be"), b'<?xml version="1.0" encoding="ISO-8859-1"?>' + doc.encode("latin-1"), doc):
        with pytest.raises(DefusedXmlException):
            parse(data)
        with pytest.raises(DefusedXmlException):
            first_inside(data if isinstance(data, bytes) else data.encode(), "r", "x")
    book = every_kind_of_cell_book()
    with zipfile.ZipFile(io.BytesIO(book)) as z:
        for name in z.namelist():
            if name.endswith((".xml", ".rels")):
                data = z.read(name)
                assert ET.tostring(parse(data)) == ET.tostring(DET.fromstring(data)), name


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


def test_a_first_row_longer_than_the_first_chunks_is_read_whole():
    """first_inside reads a sheet 4 KB at a time at first, doubling: a first row of 20,000
    cells (half a megabyte) comes back whole, and no row where the sheet's data ends first."""
    from driftsheet.xlsx.xmltext import first_inside
    cells = b"".join(b'<c r="A1"><v>%d</v></c>' % i for i in range(20_000))
    row = first_inside(b'<worksheet><sheetData><row r="1">' + cells + b'</row><row r="2"/></sheetData></worksheet>',
                       "row", "sheetData")
    assert row.get("r") == "1" and len(row) == 20_000 and row[-1][0].text == "19999"
    assert first_inside(b"<worksheet><sheetData></sheetData><row/></worksheet>", "row", "sheetData") is None
