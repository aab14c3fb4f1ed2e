"""The Design sheet of `driftsheet import`: written, and read back so that a run can say
"rocket from DESIGN" and, for a cell edited since, "typed"."""
from __future__ import annotations

import math
from pathlib import Path

from ..model.inputs import SPEC_BY_KEY
from . import layout as L
from .cells import Cell, Sheet
from .reader import open_book

TITLE = "The rocket from its design (driftsheet import)"
HEADER = ("Input", "Label", "Value", "Unit", "Source")
#: The rows above the table: (key of ``about``, label on the sheet).
ABOUT = (("file", "File"), ("digest", "SHA-256"), ("creator", "Written by"), ("rocket", "Rocket"),
         ("simulation", "Simulation"), ("check", "Check"))
LABEL = dict(ABOUT)


def design_sheet(about: dict, values: dict, sources: dict, notes: list[str], places: dict | None = None) -> Sheet:
    """The sheet: ``about`` (keys of :data:`ABOUT`), then each imported input with its value
    (shown to its ``places`` decimals, 3 where none is given: as the book's cell holds it) and
    the element it came from, then the notes."""
    places = places or {}
    cells = [Cell(1, 1, TITLE, style="title")]
    rows = [(label, about.get(key) or ("none used" if key == "simulation" else None)) for key, label in ABOUT]
    rows = [(k, v) for k, v in rows if v]
    for i, (k, v) in enumerate(rows, start=2):
        cells += [Cell(i, 1, k, style="label"), Cell(i, 2, v, "@")]
    r = len(rows) + 3
    cells += [Cell(r, j, h, style="header") for j, h in enumerate(HEADER, 1)]
    for key, value in values.items():
        r += 1
        spec = SPEC_BY_KEY[key]
        cells += [Cell(r, 1, key, style="label"), Cell(r, 2, spec.label, style="label"),
                  Cell(r, 3, value, "#,##0" + ("." + "0" * places.get(key, 3) if places.get(key, 3) else ""), "label"),
                  Cell(r, 4, spec.unit, style="label"),
                  Cell(r, 5, sources.get(key, ""), style="label")]
    for note in notes:
        r += 1
        cells.append(Cell(r, 1, note, style="warning"))
    return Sheet(L.DESIGN_SHEET, cells, widths={1: 22, 2: 30, 3: 14, 4: 14, 5: 70}, freeze_rows=0,
                 print_setup=L.PrintSetup(True, 1, 0))


def read_design(path: Path, data: bytes, owned: set[str]) -> tuple[dict, dict[str, float]] | None:
    """(about: File, Written by, Simulation..., imported values by input key), or None where
    the book has no Design sheet of driftsheet's."""
    if L.DESIGN_SHEET not in owned:
        return None
    wb = open_book(path, data)
    try:
        if L.DESIGN_SHEET not in wb.sheetnames:
            return None
        rows = list(wb[L.DESIGN_SHEET].iter_rows())
    finally:
        wb.close()
    about, values, table = {}, {}, False
    for row in rows:
        row = tuple(row) + (None,) * 5
        if tuple(row[:5]) == HEADER:
            table = True
            continue
        if not table and isinstance(row[0], str) and row[1] is not None:
            about[row[0]] = row[1]
        elif table and isinstance(row[0], str) and isinstance(row[2], (int, float)):
            values[row[0]] = float(row[2])
    return about, values


def rocket_source(design: tuple[dict, dict] | None, inputs) -> str:
    """"typed", or "from FILE (PROGRAM, simulation 'S')", naming the inputs typed since."""
    if design is None:
        return "typed"
    about, values = design
    sim = about.get(LABEL["simulation"])
    head = f"from {about.get(LABEL['file'], 'a design')} ({about.get(LABEL['creator'], 'OpenRocket')}" + (
        f", simulation '{sim}')" if sim and sim != "none used" else ")")
    typed = [k for k, v in values.items()
             if not math.isclose(float(getattr(inputs, k, v) or 0.0), v, rel_tol=1e-9, abs_tol=1e-9)]
    return head + (f"; typed since: {', '.join(typed)}" if typed else "")
