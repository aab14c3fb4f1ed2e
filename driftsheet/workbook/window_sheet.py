"""The "Launch Window" sheet of ``driftsheet window``: one row an hour, the best hour marked
and why, and native charts of P(outside) and of the touchdown range against time."""
from __future__ import annotations

import datetime as _dt

import numpy as np

from ..model.window import NOMINAL_DESCENT, Window, p_descent
from ..outputs.style import COLOURS
from ..utc import UTC, parse_utc
from . import layout as L
from .cells import Cell, Chart, Series, Sheet, Table, series_of
from .sheetxml import as_written

#: The charts' type (pt): the sheet prints at about 0.7 of full size, the table's width on a
#: landscape page, and its charts' ticks and legends at 7 pt or more.
CHART_PT = 11.0
#: The time axis's tick labels: the day and the hour.
TIME_AXIS_FORMAT = "dd hh:mm"
EXCEL_EPOCH = _dt.datetime(1899, 12, 30, tzinfo=UTC)
HEADER = ["Valid time", "Surface wind", "Within the limit", "Mean-pass touchdown", "  bearing",
          "99.7 % radius (model)", "P(outside) (model)", "95 % low", "95 % high", "Model", "Landing energy", "Advice",
          "Best hour"]
def units(win: Window) -> list[str]:
    """The table's units, each figure's naming its descent (model.window.NOMINAL_DESCENT)."""
    nominal, p = f"{NOMINAL_DESCENT}", p_descent(win.combined)
    return ["UTC", "mph", "", f"m from the pad, {nominal}", "° true", f"m round the pad, {nominal}", p, "", "",
            "of the advice", f"J, {nominal}", "", ""]
FORMATS = ["yyyy-mm-dd hh:mm", "0.0", "@", "#,##0", "0", "#,##0", L.P_OUTSIDE, L.P_OUTSIDE, L.P_OUTSIDE, "@", "#,##0",
           "@", "@"]


def excel_time(text: str) -> float:
    """The valid time as an Excel date serial (days since 1899-12-30, UTC)."""
    return (parse_utc(text) - EXCEL_EPOCH).total_seconds() / 86400.0


def hourly_axis(valid_times: list[str]) -> tuple[tuple[float, float] | None, float, str]:
    """A time axis of hours for a native chart: (limits one tick before the first hour and
    one after the last, as Excel serials in the cells' own rounding (:func:`as_written`), so
    that the first and last hours' points are inside the axis, not cut by its edge or just
    outside it; the tick spacing, on whole hours: every hour up to 12 of them, then every
    2, 3... so at most a dozen ticks; the tick labels' format)."""
    if not valid_times:
        return None, 1 / 24.0, TIME_AXIS_FORMAT
    serials = [excel_time(t) for t in valid_times]
    step = max(1, -(-len(valid_times) // 12)) / 24.0
    return ((as_written(min(serials) - step, FORMATS[0]), as_written(max(serials) + step, FORMATS[0])), step,
            TIME_AXIS_FORMAT)


def axis_top(values, floor: float = 0.0) -> float:
    """The top of a value axis from 0 that holds every one of ``values`` (and ``floor``) with
    room above it: the next of 1, 2, 2.5, 5 times a power of ten past 105 % of the largest."""
    top = max([float(v) for v in values if v is not None and np.isfinite(v)] + [floor, 1e-12]) * 1.05
    power = 10.0 ** np.floor(np.log10(top))
    return float(next(m * power for m in (1, 2, 2.5, 5, 10) if m * power >= top))


#: The heading of the two-row table a P(outside) chart's threshold line is drawn from.
THRESHOLD_HEADER = ["Threshold line", "P(outside) threshold"]


def threshold_table(row: int, col: int, x_lim: tuple[float, float], threshold: float, x_format: str,
                    places: int) -> Table:
    """The two points of a P(outside) chart's threshold line (from one end of its x axis to
    the other, at the threshold), as a table at (``row``, ``col``): a chart draws only what
    cells hold."""
    return Table(row, col, THRESHOLD_HEADER, ["chart's x axis ends", ""],
                 [np.array(x_lim, dtype=float), np.array([threshold, threshold])],
                 [x_format, L.cell_format(L.P_OUTSIDE, places)])


def threshold_series(sheet: str, table: Table, threshold: float) -> Series:
    from ..model.wording import level_pct
    return series_of(f"Threshold {level_pct(threshold)}", sheet, table, 0, 1, 2, "line", COLOURS["threshold"])


def fit_facts(rows: list[tuple[str, object]], room: int) -> list[tuple[str, object]]:
    """(label, value) rows for ``room`` rows above a table: those past the room go, whole and
    labelled, into the last row, never dropped."""
    if len(rows) <= room:
        return rows
    return rows[:room - 1] + [("More", "; ".join(f"{k}: {v}" for k, v in rows[room - 1:]))]


def window_sheet(win: Window, about: list[tuple[str, object]]) -> Sheet:
    """The sheet: ``about`` (label, value) rows under the title, the best hour and why,
    then the table of hours and the charts."""
    cells = [Cell(1, 1, "Launch window: the same flight in each hour's forecast winds", style="title")]
    rows = [("Best hour (UTC)", win.best.valid_time if win.best else "none: no hour is GO")]
    if win.least_bad:
        rows.append(("Least bad (not GO)", win.least_bad.valid_time))
    rows += [("Why", win.why), ("Model", "each hour's radius and P(outside) come from the error model in its 'Model' "
                                         "column, the one its advice follows")]
    if win.missing:
        rows.append(("Missing hours", ", ".join(f"{h.valid_time} ({h.missing})" for h in win.missing)))
    if win.beyond_radius_note():
        rows.append(("Touchdown beyond 99.7 %", win.beyond_radius_note()[2:]))
    rows += list(about)
    for i, (label, value) in enumerate(fit_facts(rows, L.WINDOW_TABLE_ROW - 3), start=2):   # wrapped: whole
        cells += [Cell(i, 1, label, style="label"),
                  Cell(i, 2, value, "@" if isinstance(value, str) else "General", wrap=len(HEADER) - 1)]
    cols: list[list] = [[] for _ in HEADER]
    for h in win.hours:
        risk = h.risk
        values = [excel_time(h.valid_time), h.surface_wind_mph,
                  None if not h.ok else ("yes" if h.wind_within_limit else "NO"), h.touchdown_range_m,
                  h.touchdown_bearing_deg, h.radius_997_m, risk.p if risk else None, risk.ci_low if risk else None,
                  risk.ci_high if risk else None, h.model, h.landing_energy_j,
                  h.verdict_text if h.ok else f"missing: {h.missing}",
                  "BEST" if h is win.best else ("least bad" if h is win.least_bad else None)]
        for c, v in zip(cols, values):
            c.append(v)
    arrays = [np.array(c, dtype=object) if f == "@" else np.array([np.nan if v is None else v for v in c], dtype=float)
              for c, f in zip(cols, FORMATS)]
    # P(outside) to the decimals that keep every hour's bounds true against its threshold
    places = max((h.result.p_places for h in win.hours if h.ok), default=2)
    formats = [L.cell_format(f, places) for f in FORMATS]
    table = Table(L.WINDOW_TABLE_ROW, 1, HEADER, units(win), arrays, formats)
    n = len(win.hours)
    s = L.WINDOW_SHEET
    x_lim, step, x_fmt = hourly_axis([h.valid_time for h in win.hours])
    ran = [h for h in win.hours if h.ok]
    threshold = ran[0].result.inputs.outside_threshold_pct / 100.0 if ran else None
    # P(outside) zoomed to its own highest interval, the threshold always in view
    highs = [h.risk.ci_high for h in win.hours if h.risk is not None]
    y_top = min(1.0, axis_top(highs, 1.2 * threshold)) if highs and threshold else None
    at = L.window_chart_anchors(n)
    p_series = [series_of("P(outside)", s, table, 0, 6, n, "marker", COLOURS["mean_pass"]),
                series_of("95 % high", s, table, 0, 8, n, "line", COLOURS["upper"])]
    tables = [table]
    if threshold is not None and x_lim and highs:   # below the charts, on their page
        line = threshold_table(L.rc(at[0])[0] + L.rows_of_cm(Chart.size_cm[1]) + 1, 1, x_lim, threshold,
                               FORMATS[0], places)
        tables.append(line)
        p_series.append(threshold_series(s, line, threshold))
    ranges = [v for h in ran for v in (h.touchdown_range_m, h.radius_997_m)]
    charts = [
        Chart(s, at[0], "P(landing outside the range) by hour", "Valid time (UTC)", "P(outside)", p_series,
              x_lim=x_lim, y_lim=(0.0, y_top) if y_top else None, x_format=x_fmt, y_format="0.0%", x_major=step,
              text_pt=CHART_PT),
        Chart(s, at[1], "Touchdown range from the pad by hour", "Valid time (UTC)", "Range (m)",
              [series_of("Mean-pass touchdown", s, table, 0, 3, n, "marker", COLOURS["points"]),
               series_of("99.7 % radius", s, table, 0, 5, n, "line", COLOURS["radius"])], x_lim=x_lim,
              y_lim=(0.0, axis_top(ranges)) if ranges else None, x_format=x_fmt, x_major=step, text_pt=CHART_PT),
    ]
    # column A holds its longest label, "Error model (the first hour's)", whole (at 25 it printed cut)
    widths = {1: 26, 2: 13, 3: 12, 4: 20, 5: 12, 6: 16, 7: 13, 8: 12, 9: 12, 10: 12, 11: 15, 12: 16, 13: 11}
    # the facts and the table on the first page, the charts on a page of their own (no table
    # header repeated over them), the blank row above them with them: a chart's place is
    # reckoned from rows of the default height, and the title row is taller
    return Sheet(s, cells, tables, charts, widths, freeze_rows=0,
                 print_setup=L.PrintSetup(True, 1, 0, breaks_after=(L.rc(at[0])[0] - 2,)))
