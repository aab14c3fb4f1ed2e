"""The pieces every sheet of driftsheet's is described in, for every backend: cells, tables
of columns, chart series and charts, data validations, and the sheet that holds them."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import layout as L
from ..xlsx.wrap import DEFAULT_WIDTH
from ..xlsx.wrap import row_heights as wrapped_row_heights


#: The widest a column is made to show its heading whole (characters); a longer heading is
#: cut where the next cell holds something.
MAX_HEADING_WIDTH = 45


@dataclass
class Cell:
    """One value on a sheet; ``style`` is a tag the backend maps to its formatting:
    title, header, unit, label, value, warning, note."""

    row: int
    col: int
    value: Any
    fmt: str = "General"
    style: str = "value"
    #: Wrapped across this many columns from its own (merged where more than one), the row
    #: made tall enough for every line (:mod:`driftsheet.xlsx.wrap`); 0: one line.
    wrap: int = 0


@dataclass
class Table:
    """Columns of data starting at (row, col): a header row, a units row, then the values."""

    row: int
    col: int
    header: list[str]
    units: list[str]
    columns: list[np.ndarray]
    formats: list[str]

    @property
    def first_data_row(self) -> int:
        return self.row + 2

    @property
    def nrows(self) -> int:
        return max((len(c) for c in self.columns), default=0)

    def rows(self, start: int = 0, stop: int | None = None):
        """Data rows as lists of Python values (None where a column is shorter)."""
        stop = self.nrows if stop is None else stop
        cols = [c.tolist() if isinstance(c, np.ndarray) else list(c) for c in self.columns]
        for i in range(start, stop):
            yield [c[i] if i < len(c) else None for c in cols]


@dataclass
class Series:
    title: str
    sheet: str
    x_col: int
    y_col: int
    first_row: int
    last_row: int
    style: str  # "markers" (small dots), "marker" (one big marker), "line", "held" (a dashed line: no data)
    colour: str


@dataclass
class Chart:
    sheet: str
    anchor: str
    title: str
    x_title: str
    y_title: str
    series: list[Series]
    x_lim: tuple[float, float] | None = None
    y_lim: tuple[float, float] | None = None
    size_cm: tuple[float, float] = (16.0, 10.0)
    x_format: str = "#,##0"     # the axes' number formats (Excel codes)
    y_format: str = "#,##0"
    legend: str = "b"           # where the legend goes: "b" (below) or "r" (right)
    square: bool = False        # a plot area as tall as it is wide, so a circle is drawn round
    x_major: float | None = None   # the x axis's tick spacing (None: Excel's choice), in its own units
    y_major: float | None = None   # the y axis's
    #: The type of its tick labels, legend and axis titles (pt; the title 2 pt more): large
    #: enough that the sheet's print scale takes none under 7 pt.
    text_pt: float = 10.0
    hidden_legend: tuple[int, ...] = ()   # series (by index) the legend leaves out
    y_log: bool = False         # a logarithmic y axis (base 10; ``y_lim`` then powers of ten)


@dataclass
class CellValidation:
    """A data validation on the cells ``sqref`` (the template's input cells)."""

    sqref: str
    kind: str
    operator: str | None
    formula1: str | None
    formula2: str | None
    title: str
    error: str
    allow_blank: bool = True
    prompt_title: str = ""       # the input message Excel shows when the cell is selected
    prompt: str = ""


@dataclass
class Sheet:
    """A sheet driftsheet writes whole: its own output sheets (replaced on each run), and
    the sheets of a new template."""

    name: str
    cells: list[Cell] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    charts: list[Chart] = field(default_factory=list)
    widths: dict[int, float] = field(default_factory=dict)
    images: list[tuple[str, bytes]] = field(default_factory=list)  # (anchor cell, PNG)
    freeze_rows: int = 2
    print_setup: L.PrintSetup | None = None
    validations: list[CellValidation] = field(default_factory=list)
    state: str | None = None     # None (visible), "hidden" or "veryHidden"
    code_name: str | None = None  # the sheet's VBA code name (.xlsm)

    def heading_cells(self) -> list[Cell]:
        """Each table's header and units as cells wrapped in their columns (a unit longer than
        its column, 'm from the pad, nominal descent', printed cut by the next)."""
        return [Cell(t.row + k, t.col + j, text, style=("header", "unit")[k], wrap=1)
                for t in self.tables for k, row in enumerate((t.header, t.units)) for j, text in enumerate(row)
                if text]

    def row_heights(self) -> dict[int, float]:
        """The height (pt) of every row with a wrapped cell (or a table's heading) of more than
        one line."""
        return wrapped_row_heights(self.cells + self.heading_cells(), self.column_widths(), DEFAULT_WIDTH)

    def column_widths(self) -> dict[int, float]:
        """The declared widths, each column widened (up to :data:`MAX_HEADING_WIDTH`) so that
        its headings show whole: a table's headings, and a heading cell with something on
        its right (bold: two characters of room); a wrapped heading wraps instead. The input
        sheets keep their declared widths, which their print rests on."""
        out = dict(self.widths)
        if self.name in L.INPUT_SHEETS:
            return out
        filled = {(c.row, c.col) for c in self.cells}
        heads = [(t.col + j, h) for t in self.tables for j, h in enumerate(t.header)]
        heads += [(c.col, c.value) for c in self.cells
                  if c.style == "header" and not c.wrap and isinstance(c.value, str) and (c.row, c.col + 1) in filled]
        for col, text in heads:
            out[col] = max(out.get(col, DEFAULT_WIDTH), min(len(str(text)) + 2, MAX_HEADING_WIDTH))
        return out


def series_of(title, sheet, table: Table, x_i, y_i, n, style, colour):
    return Series(title, sheet, table.col + x_i, table.col + y_i, table.first_data_row,
                  table.first_data_row + max(n, 1) - 1, style, colour)


