"""A1 references (driftsheet.xlsx.a1): the one column-letter converter, checked against
openpyxl's own (an independent implementation) on every column from A to XFD, and the
references built on it."""
import pytest
from openpyxl.utils import column_index_from_string, get_column_letter

from driftsheet.xlsx import a1


def test_every_column_from_a_to_xfd_has_openpyxls_letters_both_ways():
    for col in range(1, a1.MAX_COLUMNS + 1):
        letters = a1.column_letters(col)
        assert letters == get_column_letter(col)
        assert a1.column_number(letters) == col == column_index_from_string(letters)
        assert a1.column_number(letters.lower()) == col
    assert a1.column_letters(a1.MAX_COLUMNS) == "XFD"


@pytest.mark.parametrize("col", [0, -1, a1.MAX_COLUMNS + 1])
def test_a_column_outside_a_to_xfd_has_no_letters(col):
    with pytest.raises(ValueError, match="outside A to XFD"):
        a1.column_letters(col)


def test_cells_ranges_and_qualified_references():
    assert a1.rc("C5") == a1.rc("$C$5") == a1.rc(" c5 ") == (5, 3)
    assert a1.ref(5, 3) == "C5" and a1.ref(5, 3, absolute=True) == "$C$5"
    assert a1.span("E25:B6") == (6, 2, 25, 5) and a1.span("C5") == (5, 3, 5, 3)
    assert [a1.absolute(s) for s in ("C5", "A1:M54", "20:21", "A:A")] == ["$C$5", "$A$1:$M$54", "$20:$21", "$A:$A"]
    assert a1.qualified("Bob's sheet", "B2:C3") == "'Bob''s sheet'!$B$2:$C$3"
    for bad in ("C0", "5C", "ABCD1", "", "C"):
        with pytest.raises(ValueError, match="not a cell reference"):
            a1.rc(bad)


@pytest.mark.parametrize("text,where", [("'Input & Output'!$C$5", ("Input & Output", "C5")),
                                        ("=Sheet1!$B$6:$E$45", ("Sheet1", "B6:E45")),
                                        ("'It''s'!e45:b6", ("It's", "B6:E45"))])
def test_a_defined_names_text_is_its_sheet_and_block(text, where):
    assert a1.reference(text) == where


@pytest.mark.parametrize("text,words", [("Sheet1!#REF!", "deleted cell"), ("Sheet1!$A:$B", "whole columns A:B"),
                                        ("Sheet1!$3:$4", "whole rows 3:4"), ("Sheet1!$XFE$1", "beyond"),
                                        ("Sheet1!A1,Sheet1!B2", "not one block"), ("42", "formula or constant"),
                                        ("'Open!A1", "not a reference to cells")])
def test_what_is_not_one_block_of_cells_says_what_it_is(text, words):
    with pytest.raises(a1.BadReference, match=words):
        a1.reference(text)
