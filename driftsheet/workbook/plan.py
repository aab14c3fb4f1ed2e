"""The write plan: what a run writes into a workbook, described once for every backend.

:func:`build_plan` turns a :class:`~driftsheet.model.simulate.Result` into a
:class:`WritePlan`: the Results area cells, the output sheets' tables and the native charts,
all positioned by :mod:`driftsheet.workbook.layout`. The openpyxl writer and the xlwings
writer (:mod:`driftsheet.excel.xlwings_book`) only apply it.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import __version__
from ..model.descent import wind_table
from ..model.decision import VERDICT_WORDS
from ..model.failures import SPEC_OF, mode_probabilities
from ..model.simulate import Result
from ..model.stats import range_bearing
from ..outputs.style import COLOURS, DIRECTION_LIMITS, scatter_limits
from ..units import KNOT
from . import layout as L


@dataclass
class Cell:
    """One value on a sheet; ``style`` is a tag the backend maps to its formatting:
    title, header, unit, label, value, warning, note."""

    row: int
    col: int
    value: Any
    fmt: str = "General"
    style: str = "value"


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
    style: str  # "markers" (small dots), "marker" (one big marker), "line"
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


@dataclass
class WritePlan:
    """Everything one run writes."""

    results_anchor: tuple[int, int]
    results_cells: list[Cell]           # on the main sheet, relative to nothing: absolute
    names: dict[str, tuple[str, int, int]]  # result defined names -> (sheet, row, col)
    sheets: list[Sheet]
    main_charts: list[Chart]
    run: L.RunInfo

    def data(self, result: Result) -> dict[str, Any]:
        """The JSON of the run: ``result.to_dict()`` plus the "run" section."""
        d = result.to_dict()
        d["run"] = self.run.to_dict()
        return d

    def series_values(self, s: Series) -> tuple[np.ndarray, np.ndarray]:
        """The x and y values of a chart series, from the plan's own tables."""
        sheet = next(sh for sh in self.sheets if sh.name == s.sheet)
        out = []
        for col in (s.x_col, s.y_col):
            t = next(t for t in sheet.tables if t.col <= col < t.col + len(t.columns)
                     and t.first_data_row <= s.first_row and s.last_row < t.first_data_row + t.nrows)
            c = t.columns[col - t.col]
            out.append(np.asarray(c[s.first_row - t.first_data_row:s.last_row - t.first_data_row + 1], dtype=float))
        return out[0], out[1]


def run_info(result: Result, now: _dt.datetime | None = None) -> L.RunInfo:
    """When the run was, and how many landings the chart and the Landing Points sheet hold."""
    now = now or _dt.datetime.now(_dt.timezone.utc)
    n_pts = result.points
    shown = min(n_pts, L.CHART_MAX_POINTS)
    listed = min(n_pts, L.EXCEL_MAX_ROWS - L.POINTS_HEADER_ROWS)
    note = (f"all {n_pts:,} landings plotted" if shown == n_pts else
            f"{shown:,} of {n_pts:,} landings plotted (every landing is on '{L.POINTS_SHEET}')")
    if listed < n_pts:
        note += f"; '{L.POINTS_SHEET}' lists the first {listed:,} (Excel's row limit)"
    return L.RunInfo(now.strftime("%Y-%m-%d %H:%M:%S"), __version__, note, shown, listed)


def build_plan(result: Result, results_anchor: tuple[int, int] | None = None,
               now: _dt.datetime | None = None, picture: bool = True) -> WritePlan:
    """Describe the results of ``result`` for a workbook whose Results area starts at
    ``results_anchor`` (row, col; default the layout's). ``picture`` adds the one-page RSO
    report as a PNG on the Report sheet."""
    run = run_info(result, now)
    layout = L.ResultsLayout(L.ref(*results_anchor)) if results_anchor else L.RESULTS
    cells, names = _results_cells(layout, result, run)
    points_sheet, scatter = _points_sheet(result, run, layout)
    sheets = [_wind_sheet(result), _descent_sheet(result), points_sheet]
    if picture:
        sheets.append(_report_sheet(result, run))
    return WritePlan(results_anchor=layout.title(), results_cells=cells, names=names, sheets=sheets,
                     main_charts=[scatter], run=run)


# ---------------------------------------------------------------------- results area
def blank_results(layout: L.ResultsLayout | None = None):
    """The Results area's labels and names with no values (the template's)."""
    return _results_cells(layout or L.RESULTS, None, None)


def _results_cells(lay: L.ResultsLayout, result: Result | None, run: L.RunInfo | None):
    cells: list[Cell] = []
    names: dict[str, tuple[str, int, int]] = {}
    r0, c0 = lay.title()
    cells.append(Cell(r0, c0, "Results ±3σ — landings relative to the sub-apogee point", style="title"))
    hr = r0 + lay.STATS_AT
    for j, (_, head) in enumerate(L.STATS_COLUMNS):
        cells.append(Cell(hr, c0 + 1 + j, head, style="header"))
    cells.append(Cell(hr, c0 + 1 + len(L.STATS_COLUMNS), "unit", style="header"))
    for i, (_, label, unit, summary_of) in enumerate(L.STATS_ROWS):
        cells.append(Cell(hr + 1 + i, c0, label, style="label"))
        summary = summary_of(result) if result else None
        for j, (col, _) in enumerate(L.STATS_COLUMNS):
            r, c = lay.stats_cell(i, j)
            cells.append(Cell(r, c, getattr(summary, col) if summary else None, "0.0"))
        cells.append(Cell(hr + 1 + i, c0 + 1 + len(L.STATS_COLUMNS), unit or None, style="unit"))

    for at, title, lines in lay.SECTIONS:
        cells.append(Cell(r0 + at, c0, title, style="header"))
        for i, line in enumerate(lines):
            r, c = lay.line_cell(at, i)
            value = line.value(result, run) if result else None
            cells += [Cell(r, c, line.label, style="label"), Cell(r, c + 1, value, line.fmt),
                      Cell(r, c + 2, line.unit or None, style="unit")]

    cells.append(Cell(r0 + lay.ELLIPSE_AT, c0, "Containment ellipses (around the scatter mean)", style="header"))
    for j, (_, head, _) in enumerate(L.ELLIPSE_COLUMNS):
        cells.append(Cell(r0 + lay.ELLIPSE_AT + 1, c0 + 1 + j, head, style="header"))
    for i, el in enumerate(result.scatter.ellipses if result else [None] * 3):
        r, c = lay.ellipse_cell(i, 0)
        cells.append(Cell(r, c0, f"Ellipse {i + 1}", style="label"))
        for j, (col, _, fmt) in enumerate(L.ELLIPSE_COLUMNS):
            cells.append(Cell(r, c + j, getattr(el, col) if el else None, fmt))

    cells += _mode_cells(lay, result)
    cells += _model_cells(lay, result)

    cells.append(Cell(r0 + lay.WARN_AT, c0, "Warnings", style="header"))
    warnings = (result.warnings or ["none"]) if result else []
    if len(warnings) > L.WARNING_ROWS:
        warnings = warnings[:L.WARNING_ROWS - 1] + [f"... and {len(warnings) - L.WARNING_ROWS + 1} more"]
    for i, w in enumerate(warnings):
        r, c = lay.warning_cell(i)
        cells.append(Cell(r, c, w, "@", "warning" if result and result.warnings else "note"))

    for name, (r, c) in lay.names().items():
        names[name] = (L.MAIN_SHEET, r, c)
    names[L.RESULTS_NAME] = (L.MAIN_SHEET, r0, c0)
    return cells, names


MODE_TITLE = "Failure modes: the same winds and error model, with the chutes that fail removed"
MODELS_TITLE = "Advice by error model: P(outside) under each; the advice follows the most cautious"


def outcome_of(result: Result, key: str):
    """The outcome that mode ``key`` flies (its own, or the mode it is the same descent as)."""
    return next(o for o in result.modes if o.key == key or key in o.mode.same_as)


def mode_values(result: Result, key: str) -> dict[str, Any]:
    """The failure-mode table's column of mode ``key``, by row stem of ``layout.MODE_ROWS``."""
    o = outcome_of(result, key)
    td = o.touchdown
    out: dict[str, Any] = dict(probability=mode_probabilities(result.inputs)[key], pad_range_m=o.pad_range_m,
                               pad_bearing_deg=o.pad_bearing_deg, descent_time_s=td.descent_time_s,
                               landing_speed_ms=td.landing_speed_ms, landing_energy_j=td.landing_energy_j,
                               energy_verdict=("ABOVE" if o.energy.above else "below") + f" {o.energy.threshold_j:g} J")
    out["deployment"] = td.deployment if o.key == key else f"same descent as {o.mode.label.lower()}: {td.deployment}"
    if not o.flown:
        out["p_outside"] = "not flown: probability 0"
        return out
    if o.outside:
        out.update(p_outside=o.outside.p, p_outside_ci_low=o.outside.ci_low, p_outside_ci_high=o.outside.ci_high)
    else:
        out["p_outside"] = "no boundary"
    el = o.rso.pad_stats.ellipses[-1]
    out.update(radius_997_m=o.rso.radii[0.997], ellipse_major_m=el.semi_major_m, ellipse_minor_m=el.semi_minor_m,
               ellipse_orientation_deg=el.orientation_deg)
    return out


def _mode_cells(lay: L.ResultsLayout, result: Result | None) -> list[Cell]:
    r0, c0 = lay.title()
    cells = [Cell(r0 + lay.MODES_AT, c0, MODE_TITLE, style="header")]
    heads = [SPEC_OF[k].label for k in L.MODE_KEYS] + ["Combined", "unit"]
    for j, head in enumerate(heads):
        cells.append(Cell(r0 + lay.MODES_AT + 1, c0 + 1 + j, head, style="header"))
    columns = [mode_values(result, k) for k in L.MODE_KEYS] if result else [{}] * len(L.MODE_KEYS)
    comb = result.combined if result else None
    combined = dict(probability=1.0, p_outside=comb.p, p_outside_ci_low=comb.ci_low,
                    p_outside_ci_high=comb.ci_high) if comb else {}
    if result and not comb:
        combined = dict(probability="no failure probabilities" if not result.failures_set else "no boundary")
    for i, (stem, label, unit, fmt) in enumerate(L.MODE_ROWS):
        r, c = lay.mode_cell(i, 0)
        cells.append(Cell(r, c0, label, style="label"))
        for j, col in enumerate(columns):
            v = col.get(stem)
            cells.append(Cell(r, c + j, v, "@" if isinstance(v, str) else fmt))
        if stem in L.COMBINED_ROWS:
            v = combined.get(stem)
            cells.append(Cell(r, c + len(columns), v, "@" if isinstance(v, str) else fmt))
        cells.append(Cell(r, c + len(columns) + 1, unit or None, style="unit"))
    return cells


def _model_cells(lay: L.ResultsLayout, result: Result | None) -> list[Cell]:
    r0, c0 = lay.title()
    cells = [Cell(r0 + lay.MODELS_AT, c0, MODELS_TITLE, style="header"),
             Cell(r0 + lay.MODELS_AT + 1, c0, "Error model", style="header")]
    for j, (_, head, _) in enumerate(L.ERROR_MODEL_COLUMNS):
        cells.append(Cell(r0 + lay.MODELS_AT + 1, c0 + 1 + j, head, style="header"))
    decision = result.decision if result else None
    risks = list(decision.risks) if decision else []
    for i in range(L.ERROR_MODEL_ROWS):
        risk = risks[i] if i < len(risks) else None
        r, c = lay.model_cell(i, -1)
        name = None
        if risk:
            name = risk.model.short + (" (as configured)" if risk.configured else "")
        elif i == 0 and result:
            name = "no range boundary: nothing to compare"
        cells.append(Cell(r, c, name, "@", "label"))
        for j, (col, _, fmt) in enumerate(L.ERROR_MODEL_COLUMNS):
            v = None
            if risk:
                v = dict(p=risk.p, ci_low=risk.ci_low, ci_high=risk.ci_high, verdict=VERDICT_WORDS[risk.verdict],
                         driver="yes" if risk is decision.driver else "", points=risk.points)[col]
            cells.append(Cell(r, c + 1 + j, v, fmt))
    return cells


# ---------------------------------------------------------------------- output sheets
def series_of(title, sheet, table: Table, x_i, y_i, n, style, colour):
    return Series(title, sheet, table.col + x_i, table.col + y_i, table.first_data_row,
                  table.first_data_row + max(n, 1) - 1, style, colour)


def _wind_sheet(result: Result) -> Sheet:
    w = result.wind
    h, spd, hdg, var = wind_table(w, result.inputs.top_amsl_ft)
    f214 = Table(1, L.WIND_F214_COL, ["Alt", "Alt", "Heading FROM", "Variable", "Speed", "Speed"],
                 ["k ft AMSL", "ft AMSL", "° true", "1 = VRB", "kt", "m/s"],
                 [w.alt_ft / 1000, w.alt_ft, w.heading_deg, w.variable.astype(int), w.speed_kt, w.speed_kt * KNOT],
                 ["0.0", "#,##0", "0", "0", "0.0", "0.00"])
    prof = Table(1, L.WIND_PROFILE_COL, ["Altitude", "Speed", "Speed", "Direction FROM", "Variable"],
                 ["ft AMSL", "kt", "m/s", "° true", "1 = VRB"],
                 [h, spd, spd * KNOT, hdg, var.astype(int)], ["#,##0", "0.00", "0.00", "0.0", "0"])
    nf, nh = len(w.alt_ft), len(h)
    charts = [
        Chart(L.WIND_SHEET, L.WIND_CHARTS[0], "Wind speed against altitude", "Speed (kt)", "Altitude (ft AMSL)",
              [series_of("Interpolated (100 ft)", L.WIND_SHEET, prof, 1, 0, nh, "line", COLOURS["profile"]),
               series_of("F214 rows", L.WIND_SHEET, f214, 4, 1, nf, "marker", COLOURS["f214"])]),
        Chart(L.WIND_SHEET, L.WIND_CHARTS[1], "Wind direction (FROM) against altitude", "Direction (° true)",
              "Altitude (ft AMSL)",
              [series_of("Interpolated (100 ft)", L.WIND_SHEET, prof, 3, 0, nh, "line", COLOURS["profile"]),
               series_of("F214 rows", L.WIND_SHEET, f214, 2, 1, nf, "marker", COLOURS["f214"])],
              x_lim=DIRECTION_LIMITS),
    ]
    return Sheet(L.WIND_SHEET, [Cell(nf + 4, L.WIND_F214_COL, "F214 rows as read (sorted); the profile is interpolated every "
                                    "100 ft, direction along the shorter arc", style="note")],
                 [f214, prof], charts, {c: 11.0 for c in range(1, 15)}, print_setup=L.PRINT[L.WIND_SHEET])


def _descent_sheet(result: Result) -> Sheet:
    p = result.mean_pass
    mid_agl = (p.top_agl_ft + p.bottom_agl_ft) / 2
    t = Table(1, L.DESCENT_TABLE_COL, ["Top", "Bottom", "Mid", "Mid", "Phase", "Density", "Wind speed", "Wind FROM", "Variable",
                     "Descent velocity", "Time in slice", "Time since apogee", "Drift east", "Drift north"],
              ["ft AGL", "ft AGL", "ft AGL", "ft AMSL", "1 drogue, 2 main", "kg/m³", "m/s", "° true", "1 = VRB",
               "m/s", "s", "s", "m", "m"],
              [p.top_agl_ft, p.bottom_agl_ft, mid_agl, p.mid_amsl_ft, p.phase, p.density, p.wind_speed_ms,
               p.wind_from_deg, p.variable.astype(int), p.velocity_ms, p.time_s, p.cum_time_s, p.east_m, p.north_m],
              ["#,##0", "#,##0", "#,##0", "#,##0", "0", "0.0000", "0.00", "0.0", "0", "0.00", "0.00", "0.0", "0.0",
               "0.0"])
    n = p.n
    charts = [
        Chart(L.DESCENT_SHEET, L.DESCENT_CHARTS[0], "Descent time against altitude", "Time since apogee (s)", "Altitude (ft AGL)",
              [series_of("Mean pass", L.DESCENT_SHEET, t, 11, 2, n, "line", COLOURS["profile"])]),
        Chart(L.DESCENT_SHEET, L.DESCENT_CHARTS[1], "Descent velocity against altitude", "Descent velocity (m/s)",
              "Altitude (ft AGL)",
              [series_of("Mean pass", L.DESCENT_SHEET, t, 9, 2, n, "line", COLOURS["mean_pass"])]),
    ]
    return Sheet(L.DESCENT_SHEET, [], [t], charts, {c: 11.0 for c in range(1, 16)},
                 print_setup=L.PRINT[L.DESCENT_SHEET])


def _points_sheet(result: Result, run: L.RunInfo, lay: L.ResultsLayout):
    rso = result.rso
    shown, listed = run.chart_points, run.listed_points
    rng_m, brg = range_bearing(result.east_m[:listed], result.north_m[:listed])
    pts = Table(1, L.POINTS_TABLE_COL, list(L.POINTS_TABLE_COLUMNS), ["", "m", "m", "m", "° true", "m", "m"],
                [np.arange(1, listed + 1), result.east_m[:listed], result.north_m[:listed], rng_m, brg,
                 rso.pad_east_m[:listed], rso.pad_north_m[:listed]],
                ["0", "0.0", "0.0", "0.0", "0.0", "0.0", "0.0"])
    me, mn = result.scatter.mean_east_m, result.scatter.mean_north_m
    outlines = []
    for el in result.scatter.ellipses:
        outlines += list(el.outline(me, mn))
    be, bn = rso.boundary.outline()
    heads = ["Plotted east", "Plotted north"] + sum(
        ([f"{e.probability:.1%} east", f"{e.probability:.1%} north"] for e in result.scatter.ellipses), [])
    cols = [result.east_m[:shown], result.north_m[:shown]] + outlines
    if be.size:  # the range boundary, moved into the sub-apogee frame of the chart
        heads += ["Boundary east", "Boundary north"]
        cols += [be - rso.offset_e, bn - rso.offset_n]
    failed = [o for o in result.modes[1:] if o.flown]
    mode_at = {}
    for o in failed:  # each failure mode's own landings
        mode_at[o.key] = len(cols)
        heads += [f"{o.mode.label} east", f"{o.mode.label} north"]
        cols += [o.east_m[:shown], o.north_m[:shown]]
    place = L.PointsLayout(len(cols))
    chart_tab = Table(1, place.chart_col, heads, ["m"] * len(heads), cols, ["0.0"] * len(heads))
    td = result.touchdown
    marks = Table(1, place.marks_col, list(L.POINTS_MARKS_COLUMNS), ["", "m", "m"],
                  [np.array(list(L.POINTS_MARKS), dtype=object),
                   np.array([0.0, td.east_m, me, -rso.offset_e]),
                   np.array([0.0, td.north_m, mn, -rso.offset_n])], ["@", "0.0", "0.0"])
    s = L.POINTS_SHEET
    label = f"Landings ({shown:,})" if not failed else f"Nominal landings ({shown:,})"
    series = [series_of(label, s, chart_tab, 0, 1, shown, "markers", COLOURS["points"])]
    for i, e in enumerate(result.scatter.ellipses):
        series.append(series_of(f"{e.probability:.1%} ellipse", s, chart_tab, 2 + 2 * i, 3 + 2 * i,
                              len(outlines[2 * i]), "line", COLOURS[f"ellipse{i + 1}"]))
    if be.size:
        series.append(series_of("Range boundary", s, chart_tab, 8, 9, be.size, "line", COLOURS["boundary"]))
    for o in failed:
        at = mode_at[o.key]
        series.append(series_of(f"{o.mode.label}, {o.mode.chance}", s, chart_tab, at, at + 1, shown,
                              "markers", COLOURS[o.key]))
    for i, key in enumerate(("origin", "mean_pass", "mean", "pad")):
        r = marks.first_data_row + i
        series.append(Series(str(marks.columns[0][i]), s, marks.col + 1, marks.col + 2, r, r, "marker",
                             COLOURS[key]))
    extra = [(0.0, 0.0), (td.east_m, td.north_m), (-rso.offset_e, -rso.offset_n)]
    extra += list(zip(be - rso.offset_e, bn - rso.offset_n))
    all_e = np.concatenate([result.east_m[:shown]] + [o.east_m[:shown] for o in failed])
    all_n = np.concatenate([result.north_m[:shown]] + [o.north_m[:shown] for o in failed])
    xl, yl = scatter_limits(all_e, all_n, extra, result.inputs.plot_halfwidth_m)
    chart = Chart(L.MAIN_SHEET, lay.chart_anchor(), "Landing scatter around the sub-apogee point",
                  "East (m)", "North (m)", series, xl, yl, L.CHART_SIZE_CM)
    cells = [Cell(*place.note, run.chart_note, style="note")]
    return Sheet(s, cells, [pts, chart_tab, marks], [], {c: 12.0 for c in range(1, place.note[1])},
                 print_setup=place.print_setup), chart


def _report_sheet(result: Result, run: L.RunInfo) -> Sheet:
    from ..outputs.rso_page import report_png  # matplotlib, only for this picture
    return Sheet(L.REPORT_SHEET, [Cell(*L.REPORT_NOTE, "One-page RSO report (also `driftsheet BOOK --report report.pdf`). "
                                       "Advice from an experimental model, not a guarantee.", style="note")],
                 images=[(L.REPORT_PICTURE, report_png(result, run.at))], freeze_rows=0,
                 print_setup=L.PRINT[L.REPORT_SHEET])
