"""The tests' own hand on a book (tests/cell_edit.py, behind helpers.set_cell) types what openpyxl,
an independent reader, reads back, and changes nothing else: every other cell's value, and
every other part byte for byte."""
import functools
import io
import zipfile

import openpyxl

from cell_edit import EXCEL_CELL_CHARACTERS, set_cell_value
from driftsheet.workbook import layout as L
from helpers import ROOT, template

NAME = "mass_kg"


@functools.cache
def book(kind: str) -> bytes:
    if kind == "template":        # no shared strings: the edit makes the part
        return template()
    if kind == "0.1":             # a book with shared strings of its own
        return (ROOT / "tests" / "data" / "v0_1-template.xlsx").read_bytes()
    wb = openpyxl.load_workbook(io.BytesIO(template()))   # openpyxl's writing: spans, a <dimension>
    wb[L.MAIN_SHEET]["Z300"] = "far away"
    out = io.BytesIO()
    wb.save(out)
    return out.getvalue()


def cells(data: bytes) -> dict:
    wb = openpyxl.load_workbook(io.BytesIO(data), read_only=True)
    out = {}
    for ws in wb.worksheets:
        ws.reset_dimensions()
        out.update({(ws.title, c.coordinate): c.value for row in ws.iter_rows() for c in row
                    if getattr(c, "value", None) is not None})
    wb.close()
    return out


def parts(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        return {n: z.read(n) for n in z.namelist()}


def test_a_typed_cell_reads_back_and_nothing_else_changes():
    cases = [("template", "12x"), ("template", 241.71254941584746), ("template", None), ("template", True),
             ("0.1", "a < b & 'c' \"d\""), ("0.1", " 7 "), ("0.1", 12000), ("openpyxl", "x" * 40_000),
             ("openpyxl", -1.25)]
    for kind, value in cases:
        data = book(kind)
        edited, cell = set_cell_value(data, NAME, value)
        wb = openpyxl.load_workbook(io.BytesIO(data), read_only=True)
        sheet, ref = list(wb.defined_names[NAME].destinations)[0]
        assert cell == ref.replace("$", ""), kind
        before, after = cells(data), cells(edited)
        want = value[:EXCEL_CELL_CHARACTERS] if isinstance(value, str) else value
        assert after.pop((sheet, cell), None) == want, (kind, value)
        before.pop((sheet, cell), None)
        assert after == before, (kind, value)
        old, new = parts(data), parts(edited)
        changed = {n for n in new if old.get(n) != new[n]}
        sheets = {n for n in changed if n.startswith("xl/worksheets/")}
        assert len(sheets) == 1 and changed - sheets <= (
            {"xl/sharedStrings.xml", "xl/_rels/workbook.xml.rels", "[Content_Types].xml"}
            if isinstance(value, str) else set()), (kind, value, changed)


def test_the_typed_cell_keeps_its_style():
    edited, cell = set_cell_value(template(), NAME, 9.5)
    before, after = (openpyxl.load_workbook(io.BytesIO(d))[L.input_sheet(NAME)][cell] for d in (template(), edited))
    assert after.value == 9.5 and (after.number_format, after.font.b, after.fill.fgColor.rgb) == (
        before.number_format, before.font.b, before.fill.fgColor.rgb)
