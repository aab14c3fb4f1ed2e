"""The "Launch Window" sheet of ``driftsheet window``: one row an hour, the best hour marked
and why, and native charts of P(outside) and of the touchdown range against time."""
from __future__ import annotations

import math

import numpy as np

from ..model.window import NOMINAL_DESCENT, Window, p_descent
from ..outputs.style import COLOURS, P_LOG_FLOOR_SHARE
from ..utc import parse_utc
from . import layout as L
from ..xlsx import a1
from .cells import Cell, Chart, Series, Sheet, Table, series_of
from ..xlsx.numfmt import excel_serial
from ..xlsx.sheetxml import as_written

#: The charts' type (pt): the sheet prints at about 0.7 of full size, the table's width on a
#: landscape page, and its charts' ticks and legends at 7 pt or more.
CHART_PT = 11.0
#: The time axis's tick labels: the day and the hour.
TIME_AXIS_FORMAT = "dd hh:mm"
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
    return excel_serial(parse_utc(text))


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


#: A P(outside) chart's value axis (logarithmic: :func:`p_log_axis`).
P_AXIS_TITLE = "P(outside), log scale"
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


def p_log_axis(threshold: float, highs) -> tuple[float, float]:
    """(foot, top) of a P(outside) chart's logarithmic axis, powers of ten: the foot
    :data:`~driftsheet.outputs.style.P_LOG_FLOOR_SHARE` of the threshold (0.1 % for 1 %), so
    the threshold's line stands a decade above it, clear of the baseline it lay on in a 0 to
    100 % linear axis; the top the decade above the highest of ``highs`` and 1.2 times the
    threshold, at most 1 (100 %)."""
    foot = 10.0 ** math.floor(math.log10(threshold * P_LOG_FLOOR_SHARE) + 1e-9)
    most = max([float(v) for v in highs if v is not None and np.isfinite(v)] + [1.2 * threshold])
    return foot, min(1.0, 10.0 ** math.ceil(math.log10(most) - 1e-9))


def p_log_format(foot: float) -> str:
    """The tick labels of a P(outside) log axis from ``foot`` (a power of ten): each decade
    to its own digits, 0.1 %, 1 %, 10 % (one format's "0.0%" read 0.01 % as "0.0%")."""
    k = round(math.log10(foot))
    digits = -k - 2    # the foot's decimals as a per cent
    fmt = lambda n: "0" + ("." + "0" * n if n > 0 else "") + "%"
    if digits <= 0:
        return fmt(0)
    bound = lambda j: f"{10.0 ** j:.{max(0, -j)}f}"
    return f"[<{bound(k + 1)}]{fmt(digits)};[<{bound(k + 2)}]{fmt(digits - 1)};{fmt(max(digits - 2, 0))}"


def p_chart_table(row: int, col: int, p: np.ndarray, high: np.ndarray, foot: float, places: int) -> Table:
    """The points a P(outside) chart draws on its log axis, as a table of two columns at
    (``row``, ``col``), row for row beside the table of their x values: each P(outside) and
    95 % upper bound, one under the axis's ``foot`` (0 among them) drawn at the foot, where a
    log axis cannot reach; the table beside holds every value as it is."""
    from ..model.wording import level_pct
    at_foot = lambda v: np.where(np.isnan(v), np.nan, np.maximum(v, foot))
    fmt = L.cell_format(L.P_OUTSIDE, places)
    charted = f"charted (under {level_pct(foot)}: at {level_pct(foot)}, the log axis's foot)"
    return Table(row, col, ["P(outside)", "95 % high"], [charted, charted],
                 [at_foot(np.asarray(p, dtype=float)), at_foot(np.asarray(high, dtype=float))], [fmt, fmt])


def p_chart_series(sheet: str, x_table: Table, x_i: int, points: Table, high_style: str) -> list[Series]:
    """A P(outside) chart's P(outside) and 95 % high (``high_style``) series: the x values from
    column ``x_i`` of ``x_table``, the y from :func:`p_chart_table`'s ``points`` on the same rows."""
    first, last = points.first_data_row, points.first_data_row + max(points.nrows, 1) - 1
    return [Series("P(outside)", sheet, x_table.col + x_i, points.col, first, last, "marker", COLOURS["mean_pass"]),
            Series("95 % high", sheet, x_table.col + x_i, points.col + 1, first, last, high_style, COLOURS["upper"])]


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
    highs = [h.risk.ci_high for h in win.hours if h.risk is not None]
    at = L.window_chart_anchors(n)
    p_series = [series_of("P(outside)", s, table, 0, 6, n, "marker", COLOURS["mean_pass"]),
                series_of("95 % high", s, table, 0, 8, n, "line", COLOURS["upper"])]
    tables = [table]
    p_axis: dict = dict(y_format="0.0%")
    if threshold is not None and x_lim and highs:   # below the charts, on their page
        # a log axis from a tenth of the threshold, the points under it at its foot
        foot, top = p_log_axis(threshold, highs)
        below = a1.rc(at[0])[0] + L.rows_of_cm(Chart.size_cm[1]) + 1
        line = threshold_table(below, 1, x_lim, threshold, FORMATS[0], places)
        # the points' x and y in columns wide enough for their headings (a wider one shrank the print)
        hours = Table(below, 4, [HEADER[0]], [units(win)[0]], [arrays[0]], [FORMATS[0]])
        points = p_chart_table(below, 6, arrays[6], arrays[8], foot, places)
        tables += [line, hours, points]
        p_series = p_chart_series(s, hours, 0, points, "line") + [threshold_series(s, line, threshold)]
        p_axis = dict(y_lim=(foot, top), y_log=True, y_format=p_log_format(foot))
    ranges = [v for h in ran for v in (h.touchdown_range_m, h.radius_997_m)]
    charts = [
        Chart(s, at[0], "P(landing outside the range) by hour", "Valid time (UTC)", P_AXIS_TITLE, p_series,
              x_lim=x_lim, x_format=x_fmt, x_major=step, text_pt=CHART_PT, **p_axis),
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
                 print_setup=L.PrintSetup(True, 1, 0, breaks_after=(a1.rc(at[0])[0] - 2,)))
