"""Number formats: which show a date or a time, which a percentage (ECMA-376 Part 1, 18.8.30
and 18.8.31). The one test of a date format, for the cells a reader turns into dates and the
columns a writer writes to every digit; and a date as the serial number a cell holds, both ways."""
from __future__ import annotations

import datetime as _dt
import re

#: Excel's built-in number formats that are dates or times (ECMA-376 Part 1, 18.8.30).
DATE_FORMAT_IDS = frozenset(range(14, 23)) | {45, 46, 47}
#: Excel's built-in percent formats, 0% and 0.00% (ECMA-376 Part 1, 18.8.30).
PERCENT_FORMAT_IDS = frozenset({9, 10})


def is_date_format(code: str) -> bool:
    """Is a number format a date or time? Its quoted text, escapes and [colour] or
    [condition] brackets set aside, it shows a day, month, year, hour or second."""
    bare = re.sub(r'"[^"]*"|\\.|\[(?![hms]+\])[^\]]*\]', "", code)
    return bool(re.search(r"[dmyhsDMYHS]", bare)) and code.lower() != "general"


def is_percent_format(code: str) -> bool:
    """Does a number format show a percentage (a % outside quoted text and escapes)?"""
    return "%" in re.sub(r'"[^"]*"|\\.', "", code)


def excel_date(serial: float, date1904: bool = False) -> _dt.datetime:
    """The date of an Excel serial number (1900 system, with its phantom 29 February 1900,
    or the 1904 system)."""
    if date1904:
        base = _dt.datetime(1904, 1, 1)
    else:
        base = _dt.datetime(1899, 12, 31) if serial < 60 else _dt.datetime(1899, 12, 30)
    return base + _dt.timedelta(days=serial)


def excel_serial(t: _dt.datetime) -> float:
    """The serial number of the time ``t`` (1900 system, from March 1900 on): days since
    1899-12-30, in ``t``'s own time zone where it has one (a UTC time counts UTC days)."""
    return (t - _dt.datetime(1899, 12, 30, tzinfo=t.tzinfo)).total_seconds() / 86400.0
