"""Number formats (driftsheet.xlsx.numfmt): the one test of a date format, which the cell
reader uses to give a date and the sheet writer to write a serial to every digit, and the test
of a percent format."""
import datetime as dt

import numpy as np
import pytest

from driftsheet.xlsx.numfmt import excel_date, excel_serial, is_date_format, is_percent_format
from driftsheet.xlsx.sheetxml import DATA_DIGITS, as_written


def test_date_formats():
    assert is_date_format("dd/mm/yyyy") and is_date_format("[h]:mm") and is_date_format("yyyy-mm-dd hh:mm")
    assert is_date_format("mmm d") and is_date_format('hh:mm" UTC"')
    assert not is_date_format("[Red]0.00") and not is_date_format('"day "0') and not is_date_format("General")
    assert not is_date_format("0.0%") and not is_date_format("#,##0") and not is_date_format('0" s"')


def test_a_date_column_keeps_every_digit_of_its_serial_and_a_number_ten():
    """2027-06-12 10:00:01 is the serial 46550.41667824...: to 10 digits (46550.41668) it is
    0.15 s off. The writer keeps 15 digits (within 10 microseconds) where the format is a date,
    whatever letters it is written in ('mmm d h:mm:ss', which the writer's own test, 'yy', 'hh'
    or 'dd', once missed), and 10 elsewhere."""
    serial = 46550 + (10 * 3600 + 1) / 86400
    for fmt in ("yyyy-mm-dd hh:mm:ss", "mmm d h:mm:ss", "d/m h:mm"):
        assert abs(as_written(serial, fmt) - serial) * 86400 < 1e-5, fmt
    assert as_written(serial, "0.00") == float(f"%.{DATA_DIGITS}g" % serial)
    assert 0.1 < abs(as_written(serial, "0.00") - serial) * 86400 < 0.2
    assert np.isclose(as_written(serial, "0.00"), serial, rtol=5e-10, atol=0)


@pytest.mark.parametrize("code, percent", [("0%", True), ("0.00%", True), ("#,##0.0%", True), ("0.0\\%", False),
                                           ('0.0" %"', False), ("General", False), ("0.00", False)])
def test_percent_formats_are_told_from_a_quoted_or_escaped_percent_sign(code, percent):
    assert is_percent_format(code) is percent


def test_date_serials():
    assert excel_date(1) == dt.datetime(1900, 1, 1) and excel_date(61) == dt.datetime(1900, 3, 1)
    assert excel_date(45658) == dt.datetime(2025, 1, 1) and excel_date(0, True) == dt.datetime(1904, 1, 1)


def test_a_time_is_the_serial_excel_gives_it_and_back():
    """2027-06-12 10:00 UTC is 46,550 whole days after 1899-12-30 and 10/24 of one (Excel's
    DATE(2027,6,12)+TIME(10,0,0) = 46550.4166...); a serial read back is the time it was."""
    utc = dt.timezone.utc
    t = dt.datetime(2027, 6, 12, 10, 0, tzinfo=utc)
    assert excel_serial(t) == 46550 + 10 / 24
    assert excel_serial(dt.datetime(2025, 1, 1)) == 45658.0
    for serial in (61.0, 45658.25, 46550 + 10 / 24):
        assert excel_serial(excel_date(serial)) == pytest.approx(serial, abs=1e-9)
