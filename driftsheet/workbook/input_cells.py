"""The cells of the template's input areas: each input's label, its cell, its unit and its note
(the unit and note wrapped in their columns), a table's title, header, units and rows, and the
data validation of every input cell from its rule. The template is built from them."""
from __future__ import annotations

from dataclasses import replace
from typing import Any

from ..errors import DriftsheetError
from ..model.inputs import Spec
from ..model.rules import Validation
from . import layout as L
from ..xlsx import a1
from .cells import Cell, CellValidation

#: Excel's limits on a data validation's title and error text, and on its input message's
#: title and text (characters).
ERROR_TITLE_MAX, ERROR_TEXT_MAX = 32, 225
PROMPT_TITLE_MAX, PROMPT_TEXT_MAX = 32, 255


def cell_validation(v: Validation, sqref: str, title: str, error: str, allow_blank: bool = True) -> CellValidation:
    """A data validation over ``sqref`` from a rule's :class:`~driftsheet.model.rules.Validation`."""
    return CellValidation(sqref, v.kind, v.operator, v.formula1, v.formula2, title[:ERROR_TITLE_MAX],
                          error[:ERROR_TEXT_MAX], allow_blank)


def _input_validation(spec: Spec, cell: str) -> CellValidation | None:
    """The input cell's data validation from its rule, with its note as the input message
    Excel shows when the cell is selected (the note is also beside the cell, wrapped in its
    column). An input without a rule but with a note gets the message alone."""
    v = spec.rule.validation(cell, spec.unit)
    prompt = dict(prompt_title=spec.label[:PROMPT_TITLE_MAX], prompt=(spec.note or "")[:PROMPT_TEXT_MAX])
    if v is None:
        return CellValidation(cell, "none", None, None, None, "", "", True, **prompt) if spec.note else None
    return replace(cell_validation(v, cell, spec.label, f"{spec.label}: {spec.expected}", allow_blank=not spec.required),
                   **prompt)


def table_cells(area: L.TableArea, defaults: dict[str, Any]) -> tuple[list[Cell], list[CellValidation]]:
    """A table input's title, header and units rows, its rows of ``defaults`` and a data
    validation for each column."""
    ar, ac = a1.rc(area.anchor)
    cells = [Cell(ar, ac, area.title, style="title")]
    validations = []
    for j, (head, unit) in enumerate(zip(area.columns, area.units)):
        cells += [Cell(ar + 1, ac + j, head, style="header"), Cell(ar + 2, ac + j, unit, style="unit", wrap=1)]
    r0, c0, r1, c1 = a1.span(area.data_range())
    rows = table_rows(area, defaults.get(area.key) or ())
    for i in range(area.rows):
        for j in range(c1 - c0 + 1):
            cells.append(Cell(r0 + i, c0 + j, rows[i][j], style="input"))
    rule = area.spec().rule
    for j, v in enumerate(rule.column_validations([a1.ref(r0, c0 + j) for j in range(c1 - c0 + 1)])):
        if v is not None:
            validations.append(cell_validation(v, f"{a1.ref(r0, c0 + j)}:{a1.ref(r1, c0 + j)}", area.columns[j],
                                               f"{area.columns[j]}: {rule.columns[j].expected()}"))
    return cells, validations


def area_cells(area: L.InputArea, defaults: dict[str, Any]) -> tuple[list[Cell], list[CellValidation]]:
    """A block of single inputs: its title, then label, value, unit and note of each (the
    label, unit and note wrapped in their columns)."""
    ar, ac = a1.rc(area.anchor)
    cells = [Cell(ar, ac, area.title, style="title")]
    validations = []
    for spec in area.specs():
        cell = area.cell(spec.key)
        r, c = a1.rc(cell)
        cells += [Cell(r, c - 1, spec.label, style="label", wrap=1),
                  Cell(r, c, spec.rule.cell_value(defaults.get(spec.key)), style="input"),
                  Cell(r, c + 1, spec.unit, style="unit", wrap=1)]
        if spec.note:   # wrapped in its column, the row as tall as it takes: printed whole
            cells.append(Cell(r, c + 2, spec.note, style="note", wrap=1))
        dv = _input_validation(spec, cell)
        if dv is not None:
            validations.append(dv)
    return cells, validations


def table_rows(area: L.TableArea, rows, room: int | None = None) -> list[list]:
    """A table input's rows padded with blank rows to the area's size (or ``room`` rows)."""
    room = area.rows if room is None else room
    if len(rows) > room:
        raise DriftsheetError(f"{area.key} has {len(rows)} rows; the book has room for {room}")
    width = len(area.columns)
    rows = list(rows)
    return [(list(rows[i]) + [None] * width)[:width] if i < len(rows) else [None] * width for i in range(room)]

