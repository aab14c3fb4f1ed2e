"""What Excel accepts as a defined name: the rules of driftsheet.xlsx.names, on names Excel
refuses (cell references in A1 and R1C1 style, bad characters, too long) and names it takes."""
import pytest

from driftsheet.xlsx.names import check_defined_names, name_problem


@pytest.mark.parametrize("name,why", [("f214", "F214"), ("A1", "A1"), ("XFD1048576", "XFD1048576"),
                                      ("R1C1", "R1C1"), ("R", "R1C1"), ("c", "R1C1"), ("rc", "R1C1"),
                                      ("1abc", "must start"), ("a b", "must start"), ("x" * 256, "256"),
                                      ("", "empty")])
def test_names_excel_refuses_are_refused(name, why):
    assert why in name_problem(name)


@pytest.mark.parametrize("name", ["f214_input", "XFE1", "A1048577", "ABCD1", "results", "_x", "\\odd", "a.b",
                                  "R1C1x", "_xlnm.Print_Area", "x" * 255])
def test_names_excel_takes_are_taken(name):
    assert name_problem(name) is None


def test_names_are_unique_without_regard_to_case():
    with pytest.raises(ValueError, match="repeats"):
        check_defined_names(["Mass", "mass"])
