"""What Excel accepts as a defined name (ECMA-376 Part 1, 18.2.5, and Part 4 "Limits").

Excel removes a name that breaks these rules when it opens the book ("We found a problem
with some content"), and with it whatever relied on the name: ``f214`` (column F, row 214)
was such a name. A writer checks every name it writes here.
"""
from __future__ import annotations

import re

from .a1 import CELL, MAX_COLUMNS, MAX_ROWS, column_number

MAX_LENGTH = 255
_R1C1 = re.compile(r"^[Rr](\[?-?\d*\]?)?[Cc](\[?-?\d*\]?)?$|^[Rr]\d*$|^[Cc]\d*$")
_CHARS = re.compile(r"^[A-Za-z_\\][A-Za-z0-9_.\\]*$")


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
    m = CELL.match(name)
    if m and column_number(m.group(1)) <= MAX_COLUMNS and 1 <= int(m.group(2)) <= MAX_ROWS:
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
