"""The cell reader (no openpyxl on a run's way) gives every kind of cell the value openpyxl's
own read-only reader gives: the independent check of :class:`driftsheet.xlsx.cell_reader.Book`;
and a part it cannot read is a :class:`~driftsheet.xlsx.cell_reader.BadPart` saying which and why."""
import io

import openpyxl
import pytest
from helpers import BROKEN, ENTITIES, every_kind_of_cell_book, rewrite

from driftsheet.xlsx.cell_reader import BadPart, Book

SHEET1 = "xl/worksheets/sheet1.xml"

@pytest.mark.parametrize("date1904", [False, True])
def test_every_kind_of_cell_reads_as_openpyxl_reads_it(date1904):
    data = every_kind_of_cell_book(date1904)
    theirs = openpyxl.load_workbook(io.BytesIO(data), read_only=True, data_only=True)["S"]
    want = {(c.row, c.column): c.value for row in theirs.iter_rows() for c in row if c.value is not None}
    ours = Book(data)["S"]
    got = {k: c.value for k, c in ours.cells.items() if c.value is not None}
    assert got == want
    rows = list(ours.iter_rows())
    assert len(rows) == 20 and all(len(r) == 3 for r in rows) and rows[19][2] == "far" and rows[16] == (None,) * 3




def test_a_sheet_with_entities_or_broken_xml_is_a_bad_part_naming_the_file_and_part():
    for body, kind, detail in ((ENTITIES, BadPart.ENTITIES, "EntitiesForbidden"), (BROKEN, BadPart.NOT_WELL_FORMED, "line 1")):
        with pytest.raises(BadPart) as e:
            Book(rewrite(every_kind_of_cell_book(), {SHEET1: lambda _, body=body: body}), "b.xlsx")["S"]
        assert (e.value.path, e.value.part, e.value.kind) == ("b.xlsx", "xl/worksheets/sheet1.xml", kind)
        assert detail in e.value.detail and str(e.value).startswith("b.xlsx: its part xl/worksheets/sheet1.xml is ")


def test_the_callers_own_error_is_raised_for_a_bad_part():
    class Mine(Exception):
        pass

    with pytest.raises(Mine, match="not well-formed"):
        Book(rewrite(every_kind_of_cell_book(), {SHEET1: lambda _: BROKEN}), "b.xlsx", problem=lambda e: Mine(str(e)))["S"]
