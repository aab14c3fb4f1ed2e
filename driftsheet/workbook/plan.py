"""The write plan: what a run writes into a workbook, described once for every backend.

:func:`build_plan` turns a :class:`~driftsheet.model.simulate.Result` into a
:class:`WritePlan`: the Results area cells, the output sheets' tables and the native charts,
all positioned by :mod:`driftsheet.workbook.layout`. The openpyxl writer and the xlwings
writer (:mod:`driftsheet.excel.xlwings_book`) only apply it.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, replace
from typing import Any

import numpy as np


from ..model.descent import wind_table
from ..model.decision import VERDICT_WORDS
from ..model.failures import SPEC_OF, mode_probabilities
from ..model.simulate import Result
from ..model.stats import range_bearing
from ..outputs.style import COLOURS, DIRECTION_LIMITS, altitude_axis
from ..units import KNOT
from . import layout as L
from ..xlsx import a1
from .cells import Cell, Chart, Series, Sheet, Table, series_of
from .flown import flown_inputs
from .report_sheet import report_sheet
from .scatter import scatter_chart
from ..xlsx.wrap import column_px, lines_of


@dataclass
class WritePlan:
    """Everything one run writes."""

    results_anchor: tuple[int, int]
    results_cells: list[Cell]           # on the main sheet, relative to nothing: absolute
    names: dict[str, tuple[str, int, int]]  # result defined names -> (sheet, row, col)
    sheets: list[Sheet]                 # the output sheets, their charts on them (none on the main sheet)
    run: L.RunInfo
    flown: str = ""     # the inputs the run flew, for the record (:func:`flown.flown_inputs`)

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


def build_plan(result: Result, results_anchor: tuple[int, int] | None = None,
               now: _dt.datetime | None = None, report: bool = True) -> WritePlan:
    """Describe the results of ``result`` for a workbook whose Results area starts at
    ``results_anchor`` (row, col; default the layout's). ``report`` adds the one-page RSO
    report, as cells and a native chart, on the Report sheet."""
    run = L.run_info(result.points, now, result.failures_flown)
    layout = L.ResultsLayout(a1.ref(*results_anchor)) if results_anchor else L.RESULTS
    cells, names = _results_cells(layout, result, run)
    points_sheet = _points_sheet(result, run)
    sheets = [_wind_sheet(result), _descent_sheet(result), points_sheet]
    if report:
        sheets.append(report_sheet(result, run.at))
    return WritePlan(results_anchor=layout.title(), results_cells=cells, names=names, sheets=sheets,
                     run=run, flown=flown_inputs(result.book_inputs))


# ---------------------------------------------------------------------- results area
def blank_results(layout: L.ResultsLayout | None = None):
    """The Results area's labels and names with no values (the template's)."""
    return _results_cells(layout or L.RESULTS, None, None)


def _results_cells(lay: L.ResultsLayout, result: Result | None, run: L.RunInfo | None):
    cells: list[Cell] = []
    rooms: list[tuple[int, int, int]] = []     # (row, column, columns) a long text may wrap across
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
        cells.append(Cell(hr + 1 + i, c0 + 1 + len(L.STATS_COLUMNS), L.stats_unit(unit, summary) or None,
                          style="unit", wrap=1))     # how to read the row, wrapped in its column

    # the P(outside) and radii below are the book's model's (not the advice's), and the nominal descent's
    note = "; ".join(n for n in ((result.decision.figures_note() if result and result.decision else ""),
                                 (result.nominal_note if result else "")) if n)
    for at, col, title, lines in lay.SECTIONS:
        if at == lay.RSO_AT and note:
            title = f"{title} ({note})"
        cells.append(Cell(r0 + at, c0 + col, title, style="header", wrap=_wraps(title, col)))
        rooms.append((r0 + at, c0 + col, lay.WIDTH - col))
        for i, line in enumerate(lines):
            r, c = lay.line_cell(at, i, col)
            value = line.value(result, run) if result else None
            cells += [Cell(r, c, line.label, style="label")]
            if line.unit:
                cells += [Cell(r, c + 1, value, line.number_format(result)), Cell(r, c + 2, line.unit, style="unit")]
            else:   # a text wider than its cell wraps across the area's columns
                cells.append(Cell(r, c + 1, value, line.number_format(result), wrap=_wraps(value, col + 1)))
                rooms.append((r, c + 1, lay.WIDTH - col - 1))

    cells.append(Cell(r0 + lay.ELLIPSE_AT, c0, "Containment ellipses (around the scatter mean)", style="header"))
    for j, (_, head, _) in enumerate(L.ELLIPSE_COLUMNS):
        cells.append(Cell(r0 + lay.ELLIPSE_AT + 1, c0 + 1 + j, head, style="header"))
    for i, el in enumerate(result.scatter.ellipses if result else [None] * 3):
        r, c = lay.ellipse_cell(i, 0)
        cells.append(Cell(r, c0, f"Ellipse {i + 1}", style="label"))
        for j, (col, _, fmt) in enumerate(L.ELLIPSE_COLUMNS):
            cells.append(Cell(r, c + j, _ellipse_value(el, col), fmt))

    cells += _mode_cells(lay, result)
    cells += _model_cells(lay, result)

    cells.append(Cell(r0 + lay.WARN_AT, c0, "Warnings", style="header"))
    warnings = (result.warnings or ["none"]) if result else []
    if len(warnings) > L.WARNING_ROWS:   # the last row holds the rest, whole: every warning is in the book
        rest = warnings[L.WARNING_ROWS - 1:]
        warnings = warnings[:L.WARNING_ROWS - 1] + [f"({len(rest)} warnings in this cell) " + " | ".join(rest)]
    for i, w in enumerate(warnings):
        r, c = lay.warning_cell(i)
        cells.append(Cell(r, c, w, "@", "warning" if result and result.warnings else "note", wrap=_wraps(w, 0)))
    rooms += [(*lay.warning_cell(i), lay.WIDTH) for i in range(L.WARNING_ROWS)]

    cells = _in_rooms(cells, rooms)
    for name, (r, c) in lay.names().items():
        names[name] = (L.MAIN_SHEET, r, c)
    names[L.RESULTS_NAME] = (L.MAIN_SHEET, r0, c0)
    return cells, names


def _wraps(text, offset: int) -> int:
    """1 where a text of the Results area (at column ``offset`` of it) is wider than its own
    column, and wraps (across its room, :func:`_in_rooms`); 0 where it shows whole there."""
    if not isinstance(text, str) or lines_of(text, column_px(L.results_width(offset))) <= 1:
        return 0
    return 1


def _in_rooms(cells: list[Cell], rooms: list[tuple[int, int, int]]) -> list[Cell]:
    """``cells`` with each wrapped text merged across its room (row, column, columns): the
    columns from its own up to the first that holds another cell of the area. Every other
    column of a room is the area's, blank whatever the text (so the cells a run may cover are
    the same on every run, and a user's entry there stops the run with the line that says so),
    and written: what a merge covers is hidden."""
    taken = {(c.row, c.col) for c in cells}
    room = {}
    for r, c, span in rooms:
        n = 1
        while n < span and (r, c + n) not in taken:
            n += 1
        room[(r, c)] = n
    out = [replace(c, wrap=room[(c.row, c.col)]) if c.wrap and (c.row, c.col) in room else c for c in cells]
    return out + [Cell(r, c + k, None) for (r, c), n in room.items() for k in range(1, n)]


MODE_TITLE = "Failure modes: the same winds and error model, with the chutes that fail removed"
MODELS_TITLE = "Advice by error model: P(outside) under each; the advice follows the one marked"


def outcome_of(result: Result, key: str):
    """The outcome that mode ``key`` flies (its own, or the mode it is the same descent as)."""
    return next(o for o in result.modes if o.key == key or key in o.mode.same_as)


def mode_values(result: Result, key: str) -> dict[str, Any]:
    """The failure-mode table's column of mode ``key``, by row stem of ``layout.MODE_ROWS``."""
    o = outcome_of(result, key)
    td = o.touchdown
    given = key == "nominal" or result.inputs.failure_given[key]   # blank is not 0: its cell says so
    out: dict[str, Any] = dict(probability=mode_probabilities(result.inputs)[key] if given else "not given",
                               pad_range_m=o.pad_range_m,
                               pad_bearing_deg=o.pad_bearing_deg, descent_time_s=td.descent_time_s,
                               landing_speed_ms=td.landing_speed_ms, landing_energy_j=td.landing_energy_j,
                               energy_verdict=o.energy.brief(o.rso.keep_clear_m if o.rso else None))
    out["deployment"] = td.deployment if o.key == key else f"same descent as {o.mode.label.lower()}: {td.deployment}"
    if not o.flown:
        out["p_outside"] = "not flown: probability 0" if o.mode.given else "not flown: chance not given"
        return out
    if o.outside:
        out.update(p_outside=o.outside.p, p_outside_ci_low=o.outside.ci_low, p_outside_ci_high=o.outside.ci_high)
    else:
        out["p_outside"] = "no boundary"
    el = o.rso.pad_stats.ellipses[-1]
    out.update(radius_997_m=o.rso.radii[0.997], ellipse_major_m=el.semi_major_m, ellipse_minor_m=el.semi_minor_m,
               ellipse_orientation_deg=el.orientation_deg,
               ellipse_orientation_se_deg=el.orientation_se_deg if el.axis_determined else
               "round: " + el.se_text())
    return out


def _ellipse_value(el, col: str):
    """An ellipse's figure for its cell; an axis whose bearing any direction fits says so."""
    if el is None:
        return None
    v = getattr(el, col)
    return "any" if col == "orientation_se_deg" and v is None else v


def _mode_cells(lay: L.ResultsLayout, result: Result | None) -> list[Cell]:
    places = L.places_of(result)   # P(outside) cells' decimals
    r0, c0 = lay.title()
    cells = [Cell(r0 + lay.MODES_AT, c0, MODE_TITLE, style="header")]
    # the short name ("Main only fails"): the row below says what each mode flies
    heads = [SPEC_OF[k].label.split(" (")[0] for k in L.MODE_KEYS] + ["Combined", "unit"]
    for j, head in enumerate(heads):
        cells.append(Cell(r0 + lay.MODES_AT + 1, c0 + 1 + j, head, style="header"))
    columns = [mode_values(result, k) for k in L.MODE_KEYS] if result else [{}] * len(L.MODE_KEYS)
    comb = result.combined if result else None
    combined = dict(probability=1.0, p_outside=comb.p, p_outside_ci_low=comb.ci_low,
                    p_outside_ci_high=comb.ci_high) if comb else {}
    if result and not comb:
        combined = dict(probability="no failure chances" if not result.failures_set else "no boundary")
    for i, (stem, label, unit, fmt) in enumerate(L.MODE_ROWS):
        r, c = lay.mode_cell(i, 0)
        cells.append(Cell(r, c0, label, style="label"))
        for j, col in enumerate(columns):   # a text wider than its column wraps in it
            v = col.get(stem)
            cells.append(Cell(r, c + j, v, "@" if isinstance(v, str) else L.cell_format(fmt, places),
                              wrap=_wraps(v, 1 + j)))
        if stem in L.COMBINED_ROWS:
            v = combined.get(stem)
            cells.append(Cell(r, c + len(columns), v, "@" if isinstance(v, str) else L.cell_format(fmt, places),
                              wrap=_wraps(v, 1 + len(columns))))
        cells.append(Cell(r, c + len(columns) + 1, unit or None, style="unit"))
    return cells


def _model_cells(lay: L.ResultsLayout, result: Result | None) -> list[Cell]:
    places = L.places_of(result)   # P(outside) cells' decimals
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
            name = risk.model.short + (" (the book's model)" if risk.configured else "")
        elif i == 0 and result:
            name = "no range boundary: nothing to compare"
        cells.append(Cell(r, c, name, "@", "label"))
        for j, (col, _, fmt) in enumerate(L.ERROR_MODEL_COLUMNS):
            v = None
            if risk:
                v = dict(p=risk.p, ci_low=risk.ci_low, ci_high=risk.ci_high, verdict=VERDICT_WORDS[risk.verdict],
                         driver="yes" if risk is decision.driver else "", points=risk.points)[col]
            cells.append(Cell(r, c + 1 + j, v, L.cell_format(fmt, places)))
    return cells


# ---------------------------------------------------------------------- output sheets
def _wind_sheet(result: Result) -> Sheet:
    """Plot 1: the F214 rows as read, the profile interpolated every 100 ft, and the charts of
    both against altitude over the flight's heights (:func:`~driftsheet.outputs.style.altitude_axis`):
    the profile from the ground to the axis's top, the wind held beyond the table's rows its
    own grey dashed series, named so, and the F214 rows inside the axis."""
    w, inp = result.wind, result.inputs
    y_lim = altitude_axis(inp.launch_alt_ft, inp.top_amsl_ft)
    h, spd, hdg, var = wind_table(w, y_lim[1])
    f214 = Table(1, L.WIND_F214_COL, ["Alt", "Alt", "Heading FROM", "Variable", "Speed", "Speed"],
                 ["k ft AMSL", "ft AMSL", "° true", "1 = VRB", "kt", "m/s"],
                 [w.alt_ft / 1000, w.alt_ft, w.heading_deg, w.variable.astype(int), w.speed_kt, w.speed_kt * KNOT],
                 ["0.0", "#,##0", "0", "0", "0.0", "0.00"])
    prof = Table(1, L.WIND_PROFILE_COL, ["Altitude", "Speed", "Speed", "Direction FROM", "Variable"],
                 ["ft AMSL", "kt", "m/s", "° true", "1 = VRB"],
                 [h, spd, spd * KNOT, hdg, var.astype(int)], ["#,##0", "0.00", "0.00", "0.0", "0"])
    charts = [
        Chart(L.WIND_SHEET, L.WIND_CHARTS[0], "Wind speed against altitude", "Speed (kt)", "Altitude (ft AMSL)",
              _profile_series(w, prof, f214, h, 1, 4, inp.launch_alt_ft, y_lim), y_lim=y_lim[:2], y_major=y_lim[2]),
        Chart(L.WIND_SHEET, L.WIND_CHARTS[1], "Wind direction (FROM) against altitude", "Direction (° true)",
              "Altitude (ft AMSL)", _profile_series(w, prof, f214, h, 3, 2, inp.launch_alt_ft, y_lim),
              x_lim=DIRECTION_LIMITS, y_lim=y_lim[:2], y_major=y_lim[2]),
    ]
    nf = len(w.alt_ft)
    note = "F214 rows as read (sorted); the profile is interpolated every 100 ft, direction along the shorter arc"
    borrowed = list(w.alt_ft[w.heading_vrb] / 1000.0)
    if borrowed:   # the heading column is charted: it holds the heading flown, and says whose it is
        note += (f". The heading of the {', '.join(f'{a:g}' for a in borrowed)} kft row"
                 f"{'s' if len(borrowed) > 1 else ''} was typed VRB: shown is the nearest row's, which the model flies")
    return Sheet(L.WIND_SHEET, [Cell(nf + 4, L.WIND_F214_COL, note, style="note")],
                 [f214, prof], charts, {c: 11.0 for c in range(1, 15)}, print_setup=L.PRINT[L.WIND_SHEET])


def _profile_series(w, prof: Table, f214: Table, h: np.ndarray, prof_col: int, f214_col: int, ground_ft: float,
                    y_lim: tuple[float, float, float]) -> list[Series]:
    """One wind chart's series (the profile's column ``prof_col`` and the F214 rows' column
    ``f214_col`` against altitude), each a run of rows inside ``y_lim``: the profile from the
    ground up, as data between the table's lowest row and its top, and as the wind held (the
    nearest row's, no data) below and above them, each held run meeting the data at its end
    row; the F214 rows inside the axis."""
    def rows(lo_i: int, hi_i: int, title: str, style: str, colour: str) -> list[Series]:
        if hi_i <= lo_i:
            return []
        return [Series(title, L.WIND_SHEET, prof.col + prof_col, prof.col, prof.first_data_row + lo_i,
                       prof.first_data_row + hi_i, style, colour)]
    ground = int(np.searchsorted(h, ground_ft, "left"))    # the first row at or above the ground
    top = int(np.searchsorted(h, y_lim[1], "right")) - 1
    first = int(np.searchsorted(h, w.bottom_ft, "left"))      # the data's rows: the table's lowest to its top
    last = int(np.searchsorted(h, w.top_ft, "right")) - 1
    out = rows(max(ground, first), min(top, last), "Interpolated (100 ft)", "line", COLOURS["profile"])
    out += rows(ground, min(first, top), f"Held below the lowest row ({w.bottom_ft:,.0f} ft): no data", "held",
                COLOURS["held"])
    out += rows(max(last, ground), top, f"Held above the table's top ({w.top_ft:,.0f} ft): no data", "held",
                COLOURS["held"])
    inside = np.flatnonzero((w.alt_ft >= y_lim[0]) & (w.alt_ft <= y_lim[1]))   # sorted: one run of rows
    if inside.size:
        out.append(Series("F214 rows", L.WIND_SHEET, f214.col + f214_col, f214.col + 1,
                          f214.first_data_row + int(inside[0]), f214.first_data_row + int(inside[-1]), "marker",
                          COLOURS["f214"]))
    return out


def _descent_sheet(result: Result) -> Sheet:
    p = result.mean_pass
    mid_agl = (p.top_agl_ft + p.bottom_agl_ft) / 2
    t = Table(1, L.DESCENT_TABLE_COL, ["Top", "Bottom", "Mid", "Mid", "Phase", "Density", "Wind speed", "Wind FROM", "Variable",
                     "Descent velocity", "Time in slice", "Time since apogee", "Drift east", "Drift north"],
              ["ft AGL", "ft AGL", "ft AGL", "ft AMSL", "0 falling, 1 drogue, 2 main", "kg/m³", "m/s", "° true", "1 = VRB",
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


def _points_sheet(result: Result, run: L.RunInfo) -> Sheet:
    rso = result.rso
    listed = run.listed_points
    rng_m, brg = range_bearing(result.east_m[:listed], result.north_m[:listed])
    pts = Table(1, L.POINTS_TABLE_COL, list(L.POINTS_TABLE_COLUMNS), ["", "m", "m", "m", "° true", "m", "m"],
                [np.arange(1, listed + 1), result.east_m[:listed], result.north_m[:listed], rng_m, brg,
                 rso.pad_east_m[:listed], rso.pad_north_m[:listed]],
                ["0", "0.0", "0.0", "0.0", "0.0", "0.0", "0.0"])
    first = L.PointsLayout(0).chart_col
    chart_tab, marks, chart = scatter_chart(result, run.chart_points, L.POINTS_SHEET, first, L.POINTS_SHEET,
                                            "A1", L.SCATTER_TITLE, False)
    place = L.PointsLayout(len(chart_tab.columns))   # the chart goes below the markers, whose column its data sets
    chart = replace(chart, anchor=place.chart_anchor)
    cells = [Cell(*place.note, run.chart_note, style="note")]
    widths = {c: float(L.POINTS_COLUMN_WIDTH) for c in range(1, place.note[1])}
    widths[place.marks_col] = float(max(map(len, L.POINTS_MARKS)) + 2)   # "Mean-pass touchdown" whole
    return Sheet(L.POINTS_SHEET, cells, [pts, chart_tab, marks], [chart], widths,
                 print_setup=place.print_setup(len(run.chart_note)))


