"""The Report sheet: the one-page RSO report as formatted cells and a native chart, so that it
prints crisply, its text can be selected and copied, and no picture is drawn on a run.

Its facts, in their order, are :func:`driftsheet.outputs.report.report`'s, the same as the PDF
page's. Every position comes from :class:`ReportLayout`: the verdict banner across the page,
the key inputs on the left and the results on the right, the scatter around the pad (a
native chart, with the range boundary) under them, the failure-mode and error-model tables,
the warnings and the footer. The chart's data sit beyond the print area.
"""
from __future__ import annotations

import textwrap
from dataclasses import dataclass

from ..model.simulate import Result
from ..outputs.report import FactTable, report
from . import layout as L
from ..xlsx import a1
from .cells import Cell, Sheet
from .scatter import scatter_chart
from ..xlsx.wrap import column_px, lines_of

#: Characters of a wrapped line across the page, and in a warning.
LINE_WIDTH = 120
#: Warnings shown at most (the Results area lists every one).
MAX_WARNINGS = 6


@dataclass(frozen=True)
class ReportLayout:
    """Where each part of the Report sheet goes (1-based rows and columns): the banner takes
    the headline and every line of the advice (at least ``MIN_ADVICE_LINES``), and what
    follows it moves down with it, so no advice is cut."""

    advice_lines: int = 4
    LAST_COL = 12                       # A to L: one A4 page wide
    TITLE_ROW = 1
    LINES_ROW = 2                       # the run, in words
    BANNER_ROW = 5                      # headline, then the advice's lines
    MIN_ADVICE_LINES = 4
    FACTS_ROWS = 11                     # "Key inputs" | "Results" headers and the facts below them
    INPUT_COLS = (1, 3)                 # label, value
    RESULT_COLS = (7, 10)               # labels of three columns, values of three
    CHART_ROWS = 25
    CHART_SIZE_CM = (19.0, 12.5)
    DATA_COL = LAST_COL + 3             # the chart's data, beyond the print area

    @property
    def banner_rows(self) -> int:
        return 1 + max(self.MIN_ADVICE_LINES, self.advice_lines)

    @property
    def facts_row(self) -> int:
        return self.BANNER_ROW + self.banner_rows + 1

    @property
    def chart_row(self) -> int:
        return self.facts_row + self.FACTS_ROWS + 1

    @property
    def tables_row(self) -> int:
        return self.chart_row + self.CHART_ROWS + 1

    def print_area(self, last_row: int) -> str:
        return f"A1:{a1.ref(last_row, self.LAST_COL)}"


LAYOUT = ReportLayout()
WIDTHS = {c: 10.5 for c in range(1, ReportLayout.LAST_COL + 1)}


def _facts_cells(row: int, cols: tuple[int, int], title: str, facts, last_col: int) -> list[Cell]:
    """A block of facts: each label, and its value wrapped across the columns up to ``last_col``."""
    label_col, value_col = cols
    cells = [Cell(row, label_col, title, style="header")]
    for i, f in enumerate(facts, start=1):
        cells += [Cell(row + i, label_col, f.label, "@", "label"),
                  Cell(row + i, value_col, f.text, "@", "fact", wrap=_span(f.text, value_col, last_col))]
    return cells


def _span(text: str, first: int, last: int) -> int:
    """The columns from ``first`` to ``last`` a text wraps across where it is wider than its
    own column (0 where it fits there: one line)."""
    return 0 if lines_of(text, column_px(WIDTHS[first])) <= 1 else last - first + 1


def _table_cells(row: int, table: FactTable) -> list[Cell]:
    """A fact table from ``row``: its title, header and rows, spread over the page's columns."""
    starts, at = [], 0.0
    for w in table.widths:   # the page's shares of the width, on the sheet's columns
        starts.append(1 + round(at * LAYOUT.LAST_COL))
        at += w
    cells = [Cell(row, 1, table.title, style="header")]
    ends = [s - 1 for s in starts[1:]] + [LAYOUT.LAST_COL]
    for i, line in enumerate([table.header] + table.rows, start=1):
        for j, text in enumerate(line):
            if j < len(starts) and starts[j] <= LAYOUT.LAST_COL and text != "":   # wrapped in its columns
                cells.append(Cell(row + i, starts[j], text, "@", "header" if i == 1 else "label",
                                  wrap=_span(text, starts[j], min(ends[j], LAYOUT.LAST_COL))))
    return cells


def report_sheet(result: Result, run_at: str, book: str = "") -> Sheet:
    """The Report sheet of ``result``."""
    facts = report(result, run_at, book)
    advice = facts.advice_lines(LINE_WIDTH)
    lay = ReportLayout(len(advice))
    cells = [Cell(lay.TITLE_ROW, 1, facts.title, style="title"), Cell(lay.TITLE_ROW, lay.LAST_COL - 2, facts.book,
                                                                        "@", "note")]
    for i, line in enumerate(facts.lines):
        cells.append(Cell(lay.LINES_ROW + i, 1, line, "@", "note"))
    banner = f"verdict_{facts.verdict or 'none'}"
    lines = [facts.headline] + advice
    for i in range(lay.banner_rows):
        for c in range(1, lay.LAST_COL + 1):
            text = lines[i] if c == 1 and i < len(lines) else None
            cells.append(Cell(lay.BANNER_ROW + i, c, text, "@", banner + ("_head" if i == 0 else "")))
    cells += _facts_cells(lay.facts_row, lay.INPUT_COLS, "Key inputs", facts.inputs, lay.RESULT_COLS[0] - 2)
    cells += _facts_cells(lay.facts_row, lay.RESULT_COLS, facts.results_title, facts.results, lay.LAST_COL)
    row = lay.tables_row
    for table in (facts.modes, facts.models):
        cells += _table_cells(row, table)
        row += len(table.rows) + 3
    if facts.same_note:
        cells.append(Cell(row - 1, 1, facts.same_note, "@", "note", wrap=_span(facts.same_note, 1, lay.LAST_COL)))
    cells.append(Cell(row, 1, "Warnings", style="header"))
    warnings = facts.warnings[:MAX_WARNINGS] or ["none"]
    if len(facts.warnings) > MAX_WARNINGS:
        warnings[-1] = f"... and {len(facts.warnings) - MAX_WARNINGS + 1} more: see the Results area"
    r = row + 1
    for w in warnings:
        for part in textwrap.wrap(w, LINE_WIDTH) or [w]:
            cells.append(Cell(r, 1, part, "@", "warning" if facts.warnings else "note"))
            r += 1
    r += 1
    for line in facts.footer:
        for part in textwrap.wrap(line, LINE_WIDTH + 20):
            cells.append(Cell(r, 1, part, "@", "note"))
            r += 1
    shown = min(result.points, L.CHART_MAX_POINTS)
    chart_tab, marks, chart = scatter_chart(result, shown, L.REPORT_SHEET, lay.DATA_COL, L.REPORT_SHEET,
                                            a1.ref(lay.chart_row, 1), "Where it lands, around the pad", True,
                                            lay.CHART_SIZE_CM, legend="r")
    widths = dict(WIDTHS)
    # two pages, as the PDF's: the decision, its facts and the map; then the tables, the
    # warnings and the footer (fitted on one page, the type went under 7 pt)
    return Sheet(L.REPORT_SHEET, cells, [chart_tab, marks], [chart], widths, freeze_rows=0,
                 print_setup=L.PrintSetup(False, 1, 0, lay.print_area(r), breaks_after=(lay.tables_row - 1,)))
