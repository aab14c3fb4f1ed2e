"""The landing scatter as a native chart and the tables it reads, for the Landing Points chart
(around the sub-apogee point, the paper's frame) and the Report sheet's (around the pad)."""
from __future__ import annotations

import numpy as np

from ..model.simulate import Result
from ..model.wording import level_pct
from ..outputs.style import COLOURS, scatter_limits
from . import layout as L
from .cells import Chart, Series, Table, series_of


def scatter_chart(result: Result, shown: int, sheet: str, chart_col: int, chart_sheet: str, anchor: str, title: str,
                  pad_frame: bool, size_cm=L.CHART_SIZE_CM, legend: str = "b") -> tuple[Table, Table, Chart]:
    """The landing scatter as a native chart, and the two tables on ``sheet`` it reads: the
    plotted landings of every mode flown, the ellipses and the range boundary from
    ``chart_col``, and the markers one column after them. In the sub-apogee frame (the
    paper's) or, with ``pad_frame``, around the pad (the RSO's): every point moved by the
    apogee's offset from the pad."""
    rso = result.rso
    de, dn = (rso.offset_e, rso.offset_n) if pad_frame else (0.0, 0.0)
    me, mn = result.scatter.mean_east_m + de, result.scatter.mean_north_m + dn
    outlines = []
    for el in result.scatter.ellipses:
        outlines += list(el.outline(me, mn))
    be, bn = rso.boundary.outline()
    be, bn = be - rso.offset_e + de, bn - rso.offset_n + dn
    heads = ["Plotted east", "Plotted north"] + sum(
        ([f"{level_pct(e.probability)} east", f"{level_pct(e.probability)} north"] for e in result.scatter.ellipses), [])
    cols = [result.east_m[:shown] + de, result.north_m[:shown] + dn] + outlines
    if be.size:
        heads += ["Boundary east", "Boundary north"]
        cols += [be, bn]
    failed = [o for o in result.modes[1:] if o.flown]
    mode_at = {}
    for o in failed:  # each failure mode's own landings
        mode_at[o.key] = len(cols)
        heads += [f"{o.mode.label} east", f"{o.mode.label} north"]
        cols += [o.east_m[:shown] + de, o.north_m[:shown] + dn]
    chart_tab = Table(1, chart_col, heads, ["m"] * len(heads), cols, ["0.0"] * len(heads))
    td = result.touchdown
    marks = Table(1, L.beside(chart_col, len(cols)), list(L.POINTS_MARKS_COLUMNS), ["", "m", "m"],
                  [np.array(list(L.POINTS_MARKS), dtype=object),
                   np.array([de, td.east_m + de, me, -rso.offset_e + de]),
                   np.array([dn, td.north_m + dn, mn, -rso.offset_n + dn])], ["@", "0.0", "0.0"])
    label = f"Landings ({shown:,})" if not failed else f"Nominal landings ({shown:,})"
    series = [series_of(label, sheet, chart_tab, 0, 1, shown, "markers", COLOURS["points"])]
    for i, e in enumerate(result.scatter.ellipses):
        series.append(series_of(f"{level_pct(e.probability)} ellipse" + (" of the nominal landings" if failed else ""),
                                sheet, chart_tab, 2 + 2 * i, 3 + 2 * i,
                                len(outlines[2 * i]), "line", COLOURS[f"ellipse{i + 1}"]))
    if be.size:
        series.append(series_of("Range boundary", sheet, chart_tab, 8, 9, be.size, "line", COLOURS["boundary"]))
    for o in failed:
        at = mode_at[o.key]
        series.append(series_of(f"{o.mode.label}, {o.mode.chance}", sheet, chart_tab, at, at + 1, shown,
                                "markers", COLOURS[o.key]))
    for i, key in enumerate(("origin", "mean_pass", "mean", "pad")):
        r = marks.first_data_row + i
        series.append(Series(str(marks.columns[0][i]), sheet, marks.col + 1, marks.col + 2, r, r, "marker",
                             COLOURS[key]))
    extra = [(de, dn), (td.east_m + de, td.north_m + dn), (-rso.offset_e + de, -rso.offset_n + dn)]
    extra += list(zip(be, bn))
    all_e = np.concatenate([result.east_m[:shown]] + [o.east_m[:shown] for o in failed]) + de
    all_n = np.concatenate([result.north_m[:shown]] + [o.north_m[:shown] for o in failed]) + dn
    xl, yl = scatter_limits(all_e, all_n, extra, None if pad_frame else result.inputs.plot_halfwidth_m)
    frame = "the pad" if pad_frame else "the sub-apogee point"
    chart = Chart(chart_sheet, anchor, title, f"East of {frame} (m)", f"North of {frame} (m)", series, xl, yl,
                  size_cm, legend=legend, square=True)
    return chart_tab, marks, chart
