"""What Excel accepts as a defined name (ECMA-376 Part 1, 18.2.5, and Part 4 "Limits").

Excel removes a name that breaks these rules when it opens the book ("We found a problem
with some content"), and with it whatever relied on the name: ``f214`` (column F, row 214)
was such a name. Every name driftsheet writes is checked here where the template is built.
"""
from __future__ import annotations

import re
from functools import lru_cache

MAX_COLUMNS, MAX_ROWS = 16_384, 1_048_576   # XFD, the last row
MAX_LENGTH = 255
_A1 = re.compile(r"^\$?([A-Za-z]{1,3})\$?(\d+)$")
_R1C1 = re.compile(r"^[Rr](\[?-?\d*\]?)?[Cc](\[?-?\d*\]?)?$|^[Rr]\d*$|^[Cc]\d*$")
_CHARS = re.compile(r"^[A-Za-z_\\][A-Za-z0-9_.\\]*$")


@lru_cache(maxsize=4096)
def column_number(letters: str) -> int:
    """'A' -> 1, 'XFD' -> 16384 (cached: a run reads every defined name's cells)."""
    n = 0
    for ch in letters.upper():
        n = n * 26 + ord(ch) - 64
    return n


_column = column_number


def name_problem(name: str) -> str | None:
    """Why Excel would refuse ``name``, or None if it is a legal defined name. Built-in names
    (``_xlnm.Print_Area`` and the like) are legal."""
    if name.startswith("_xlnm."):
        return None
    if not name:
        return "is empty"
    if len(name) > MAX_LENGTH:
        return f"has {len(name)} characters (at most {MAX_LENGTH})"
    if not _CHARS.match(name):
        return "must start with a letter, an underscore or a backslash and hold only letters, digits, underscores, dots"
    m = _A1.match(name)
    if m and _column(m.group(1)) <= MAX_COLUMNS and 1 <= int(m.group(2)) <= MAX_ROWS:
        return f"is the cell reference {m.group(1).upper()}{m.group(2)} (A1 style)"
    if _R1C1.match(name):
        return "is a cell reference in R1C1 style (or R or C)"
    return None


def check_defined_names(names: list[str]) -> None:
    """Raise ValueError naming the first name Excel would refuse, or a repeat (names are
    the same without regard to case)."""
    seen: dict[str, str] = {}
    for n in names:
        why = name_problem(n)
        if why:
            raise ValueError(f"defined name {n!r} {why}; Excel would remove it")
        key = n.lower()
        if key in seen and not n.startswith("_xlnm."):
            raise ValueError(f"defined name {n!r} repeats {seen[key]!r} (names are compared without regard to case)")
        seen.setdefault(key, n)


# ---------------------------------------------------------------------- what a name points at
class BadReference(ValueError):
    """A defined name's text that is not one block of cells on one sheet; the message says
    what it is instead, in words ("points to a deleted cell (#REF!)")."""


_CELL = re.compile(r"^\$?([A-Za-z]{1,3})\$?(\d+)$")
_COLS = re.compile(r"^\$?([A-Za-z]{1,3}):\$?([A-Za-z]{1,3})$")
_ROWS = re.compile(r"^\$?(\d+):\$?(\d+)$")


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
        m = _CELL.match(p)
        if not m:
            raise BadReference(f"is {_quote(t)}, not a cell or a block of cells")
        row, col = int(m.group(2)), _column(m.group(1))
        if not (1 <= row <= MAX_ROWS and 1 <= col <= MAX_COLUMNS):
            raise BadReference(f"is {_quote(t)}, beyond the sheet's last column (XFD) or row ({MAX_ROWS:,})")
        ends.append((row, col))
    (r0, c0), (r1, c1) = ends[0], ends[-1]
    return min(r0, r1), min(c0, c1), max(r0, r1), max(c0, c1)


def _whole(kind: str, span: str):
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
    first = f"{_letters(c0)}{r0}"
    return sheet, first if (r0, c0) == (r1, c1) else f"{first}:{_letters(c1)}{r1}"


def column_letters(col: int) -> str:
    """1 -> 'A', 16384 -> 'XFD'."""
    if not 1 <= col <= MAX_COLUMNS:
        raise ValueError(f"column {col} is outside A to XFD")
    out = ""
    while col:
        col, rem = divmod(col - 1, 26)
        out = chr(65 + rem) + out
    return out


_letters = column_letters
