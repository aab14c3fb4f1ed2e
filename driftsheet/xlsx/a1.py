"""A1 references: column letters and numbers, cells, ranges and a defined name's text.

The one converter between column letters and numbers in driftsheet ('A' is 1, 'XFD' is
16,384, Excel's last column), and the references built from it: a cell as (row, column),
a block of cells, an absolute reference with its sheet. Rows and columns are 1-based, as
Excel counts them.
"""
from __future__ import annotations

import re
from functools import lru_cache

MAX_COLUMNS, MAX_ROWS = 16_384, 1_048_576   # XFD, the last row (ECMA-376 Part 4, "Limits")

CELL = re.compile(r"^\$?([A-Za-z]{1,3})\$?(\d+)$")   # a cell in A1 style, absolute or not
_COLS = re.compile(r"^\$?([A-Za-z]{1,3}):\$?([A-Za-z]{1,3})$")
_ROWS = re.compile(r"^\$?(\d+):\$?(\d+)$")
_BARE_CELL = re.compile(r"^([A-Za-z]{1,3})(\d+)$")


@lru_cache(maxsize=4096)
def column_number(letters: str) -> int:
    """'A' -> 1, 'XFD' -> 16384 (cached: a run reads every defined name's cells)."""
    n = 0
    for ch in letters.upper():
        n = n * 26 + ord(ch) - 64
    return n


def column_letters(col: int) -> str:
    """1 -> 'A', 16384 -> 'XFD'."""
    if not 1 <= col <= MAX_COLUMNS:
        raise ValueError(f"column {col} is outside A to XFD")
    out = ""
    while col:
        col, rem = divmod(col - 1, 26)
        out = chr(65 + rem) + out
    return out


@lru_cache(maxsize=4096)
def rc(ref: str) -> tuple[int, int]:
    """'C5' (or '$C$5') -> (5, 3), 1-based row and column (cached: every result cell is
    placed from its area's anchor)."""
    m = _BARE_CELL.match(ref.replace("$", "").strip())
    if not m or int(m.group(2)) < 1:
        raise ValueError(f"{ref!r} is not a cell reference")
    return int(m.group(2)), column_number(m.group(1))


def ref(row: int, col: int, absolute: bool = False) -> str:
    """(5, 3) -> 'C5' (or '$C$5')."""
    c = column_letters(col)
    return f"${c}${row}" if absolute else f"{c}{row}"


def span(cell_or_range: str) -> tuple[int, int, int, int]:
    """'B6:E25' -> (6, 2, 25, 5): first row, first column, last row, last column (1-based;
    a single cell spans itself)."""
    parts = cell_or_range.replace("$", "").split(":")
    (r0, c0), (r1, c1) = rc(parts[0]), rc(parts[-1])
    return min(r0, r1), min(c0, c1), max(r0, r1), max(c0, c1)


def absolute(span: str) -> str:
    """A cell, a range, whole rows ("20:21") or whole columns ("A:A") as an absolute
    reference: $C$5, $A$1:$M$54, $20:$21, $A:$A."""
    return ":".join(ref(*rc(p), absolute=True) if _BARE_CELL.match(p) else f"${p}" for p in span.split(":"))


def qualified(sheet: str, span: str) -> str:
    """A reference with its sheet, for a defined name: 'Input & Output'!$C$5, 'Flights'!$1:$2."""
    return "'" + sheet.replace("'", "''") + "'!" + absolute(span)


# ---------------------------------------------------------------------- what a name points at
class BadReference(ValueError):
    """A defined name's text that is not one block of cells on one sheet; the message says
    what it is instead, in words ("points to a deleted cell (#REF!)")."""


def cell_block(text: str) -> tuple[int, int, int, int]:
    """'C5' or '$B$6:$E$45' as (first row, first column, last row, last column), 1-based,
    inside the sheet's grid; :class:`BadReference` for anything else (whole columns or
    rows, #REF!, text that is not a reference)."""
    t = text.strip()
    if "#REF!" in t.upper():
        raise BadReference("points to a deleted cell (#REF!), as Excel leaves a name whose cells were deleted")
    m = _COLS.match(t)
    if m:
        return _whole("columns", f"{m.group(1).upper()}:{m.group(2).upper()}")
    m = _ROWS.match(t)
    if m:
        return _whole("rows", f"{m.group(1)}:{m.group(2)}")
    parts = t.split(":")
    if len(parts) > 2 or not t:
        raise BadReference(f"is {_quote(t)}, not a cell or a block of cells")
    ends = []
    for p in parts:
        m = CELL.match(p)
        if not m:
            raise BadReference(f"is {_quote(t)}, not a cell or a block of cells")
        row, col = int(m.group(2)), column_number(m.group(1))
        if not (1 <= row <= MAX_ROWS and 1 <= col <= MAX_COLUMNS):
            raise BadReference(f"is {_quote(t)}, beyond the sheet's last column (XFD) or row ({MAX_ROWS:,})")
        ends.append((row, col))
    (r0, c0), (r1, c1) = ends[0], ends[-1]
    return min(r0, r1), min(c0, c1), max(r0, r1), max(c0, c1)


def _whole(kind: str, span: str) -> tuple[int, int, int, int]:
    raise BadReference(f"refers to whole {kind} {span}, not a block of cells")


def _quote(text: str, limit: int = 40) -> str:
    return repr(text if len(text) <= limit else text[:limit] + "...")


def reference(text: str) -> tuple[str, str]:
    """A defined name's text ("'Input & Output'!$C$5") as (sheet, 'C5' or 'B6:E45');
    :class:`BadReference` where it is not one block of cells on one sheet."""
    t = text.strip().lstrip("=")
    if "#REF!" in t.upper():
        raise BadReference("points to a deleted cell (#REF!), as Excel leaves a name whose cells were deleted")
    if t.startswith("'"):
        end, i = None, 1
        while i < len(t):
            if t[i] == "'":
                if t[i + 1:i + 2] == "'":
                    i += 2
                    continue
                end = i
                break
            i += 1
        if end is None or t[end + 1:end + 2] != "!":
            raise BadReference(f"is {_quote(t)}, not a reference to cells on a sheet")
        sheet, rest = t[1:end].replace("''", "'"), t[end + 2:]
    elif "!" in t:
        sheet, rest = t.split("!", 1)
    else:
        raise BadReference(f"is {_quote(t)}, a formula or constant, not a reference to cells on a sheet")
    if "," in rest or "!" in rest or "(" in rest:
        raise BadReference(f"is {_quote(t)}, not one block of cells (several areas, or a formula)")
    r0, c0, r1, c1 = cell_block(rest)
    first = ref(r0, c0)
    return sheet, first if (r0, c0) == (r1, c1) else f"{first}:{ref(r1, c1)}"
