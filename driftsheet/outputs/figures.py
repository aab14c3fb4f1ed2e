"""Matplotlib figures of a result (no files: callers save them)."""
from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..model.simulate import Result, simulate
from ..model.wording import level_pct, pct
from .style import (DIRECTION_LIMITS, LINE_WIDTH_PT, MARKER_SIZE, MIN_TYPE_PT, P_LOG_FLOOR_SHARE, PLOT_MAX_POINTS,
                    fit_limits, hex_colour, profile_top_ft, scatter_limits)


#: Tick spacings (hours) a time axis may take: divisors of a day, so every day starts on a tick.
HOUR_STEPS = (1, 2, 3, 4, 6, 8, 12, 24)


def hour_ticks(ax, times) -> str:
    """Ticks of a time axis on whole hours (UTC), at most a dozen: never 07:12 or 15:30. They
    read 15:00; across days a midnight tick reads its day (17 Dec). Returns the day or days for
    the axis label ("16 Dec 2026", "16 Dec to 18 Dec 2026"). The caller sets the view."""
    import matplotlib.dates as mdates
    from matplotlib.ticker import FuncFormatter
    if not times:
        return ""
    lo, hi = min(times), max(times)
    span_h = (hi - lo).total_seconds() / 3600.0
    step = next((h for h in HOUR_STEPS if span_h / h <= 12), HOUR_STEPS[-1])
    ax.xaxis.set_major_locator(mdates.HourLocator(byhour=range(0, 24, step)))
    one_day = lo.date() == hi.date()

    def label(x, _pos):
        t = mdates.num2date(x)
        return t.strftime("%d %b") if t.hour == 0 and not one_day else t.strftime("%H:%M")
    ax.xaxis.set_major_formatter(FuncFormatter(label))
    if one_day:
        return lo.strftime("%d %b %Y")
    return f"{lo:%d %b} to {hi:%d %b %Y}" if lo.year == hi.year else f"{lo:%d %b %Y} to {hi:%d %b %Y}"


def p_outside_axis(ax, threshold: float, size: float = MIN_TYPE_PT) -> None:
    """A P(outside) axis from 0 to 100 %: linear below a tenth of the threshold, logarithmic
    above it (0 %, 1.1 % and 1.3 % stay apart). Its ticks read as they are: 0 at the bottom
    (the linear part), then 0.1 %, 1 %, 10 %, 100 %, and its label says where the scale
    changes (a bottom tick of "0.0%" on a log axis read as a decade)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter
    lin = threshold * P_LOG_FLOOR_SHARE
    ax.set_yscale("symlog", linthresh=lin, linscale=0.5)
    ax.set_ylim(0.0, 1.0)
    decades = [10.0 ** k for k in range(int(np.floor(np.log10(lin))), 1) if 10.0 ** k >= lin * 0.999]
    ax.yaxis.set_major_locator(FixedLocator([0.0] + decades))
    ax.yaxis.set_minor_locator(FixedLocator([]))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda x, _pos: "0" if x == 0 else f"{100 * x:g} %"))
    ax.set_ylabel(f"P(outside)\nlog above {100 * lin:g} %", fontsize=size)
    ax.tick_params(labelsize=size)


def scatter_axes(ax, result: Result, halfwidth: float | None = None) -> None:
    """Landings, ellipses, sub-apogee point, mean-pass touchdown and scatter mean."""
    sc = result.scatter
    n = min(result.points, PLOT_MAX_POINTS)
    e, nn = result.east_m[:n], result.north_m[:n]
    ax.scatter(e, nn, s=2, alpha=0.35, color=hex_colour("points"), lw=0,
               label=f"landings ({n:,}{' of ' + format(result.points, ',') if n < result.points else ''})")
    for i, el in enumerate(sc.ellipses):
        oe, on = el.outline(sc.mean_east_m, sc.mean_north_m, 181)
        ax.plot(oe, on, color=hex_colour(f"ellipse{i + 1}"), lw=LINE_WIDTH_PT,
                label=f"{level_pct(el.probability)} ellipse ({pct(el.inside_fraction, 1)} inside)")
    mp = result.mean_pass
    ax.plot(0, 0, "k+", ms=12, mew=2, label="sub-apogee point")
    ax.plot(mp.landing_east_m, mp.landing_north_m, "D", color=hex_colour("mean_pass"), ms=MARKER_SIZE["marker"],
            label="mean-pass touchdown")
    ax.plot(sc.mean_east_m, sc.mean_north_m, "o", color=hex_colour("mean"), ms=MARKER_SIZE["marker"], mec="k",
            label="scatter mean")
    xl, yl = scatter_limits(e, nn, ((0.0, 0.0), (mp.landing_east_m, mp.landing_north_m)), halfwidth)
    ax.set_xlim(*xl)
    ax.set_ylim(*yl)
    ax.set_aspect("equal")
    from matplotlib.ticker import MaxNLocator
    ax.xaxis.set_major_locator(MaxNLocator(6))   # a wide scatter's labels never run into each other
    ax.yaxis.set_major_locator(MaxNLocator(6))
    ax.grid(alpha=0.3)
    ax.set_xlabel("east of the sub-apogee point (m)")
    ax.set_ylabel("north (m)")
    # below the axes, never over a landing
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=7, frameon=False)


def wind_axes(ax, result: Result, legend: dict | None = None, size: float = MIN_TYPE_PT) -> None:
    """Wind speed (kt, bottom axis) and direction FROM (deg true, top axis) against altitude,
    from the ground to a little above apogee (the flight's own heights, not the chart's
    24,000 ft); the wind held beyond the table's rows (above its top, below its lowest) drawn
    dashed and named so, not as data; the ground and apogee labelled beside their lines,
    clear of the winds (:func:`_label_clear`).
    ``legend`` places the legend (matplotlib's keywords; default below the axes)."""
    w, inp = result.wind, result.inputs
    ground, top = inp.launch_alt_ft, inp.top_amsl_ft
    span = max(top - ground, 100.0)
    lo, hi = ground - 0.08 * span, profile_top_ft(ground, top)   # room under the ground for its label
    h = np.linspace(ground, hi, 400)     # the winds the flight meets: from the ground up
    spd, hdg, var = w.speed_kt_at(h), w.heading_deg_at(h), w.variable_at(h)
    data = (h >= w.bottom_ft) & (h <= w.top_ft)
    held = ~data
    ax2 = ax.twiny()
    for axis, values, key, label in ((ax, spd, "profile", "speed (kt)"), (ax2, hdg, "f214", "direction FROM (° true)")):
        axis.plot(np.where(data, values, np.nan), h, color=hex_colour(key), label=label)
        if held.any():
            axis.plot(np.where(held, values, np.nan), h, color=hex_colour(key), ls=(0, (2, 2)), lw=1.0, alpha=0.8)
    rows = (w.alt_ft >= lo) & (w.alt_ft <= hi)
    ax.plot(w.speed_kt[rows], w.alt_ft[rows], "o", color=hex_colour("profile"), ms=4)
    ax2.plot(w.heading_deg[rows], w.alt_ft[rows], "s", color=hex_colour("f214"), ms=4)
    if held.any():
        where = [f"above the table's top, {w.top_ft:,.0f} ft" if hi > w.top_ft else "",
                 f"below its lowest row, {w.bottom_ft:,.0f} ft" if ground < w.bottom_ft else ""]
        ax.plot([], [], color="0.3", ls=(0, (2, 2)), lw=1.0,
                label=f"wind held {' and '.join(x for x in where if x)}: no data")
    ax.set_xlabel("wind speed (kt)", color=hex_colour("profile"), fontsize=size)
    ax.set_ylabel("altitude (ft AMSL)", fontsize=size)
    ax2.set_xlim(*DIRECTION_LIMITS)
    ax2.set_xticks(range(0, 361, 90))
    ax2.set_xlabel("direction the wind blows FROM (° true)", color=hex_colour("f214"), fontsize=size)
    smax = max(float(np.nanmax(spd)), 1.0) * 1.08
    ax.set_xlim(0.0, smax)
    if var.any():
        ax.fill_betweenx(h, 0, smax, where=var, color="0.85", label="VRB (variable)")
    from matplotlib.ticker import MaxNLocator
    ax.set_yticks([t for t in MaxNLocator(6).tick_values(lo, hi) if lo <= t <= hi and t >= 0])   # no height below MSL
    ax.set_ylim(lo, hi)
    ax.grid(alpha=0.3)
    ax.tick_params(labelsize=size)
    ax2.tick_params(labelsize=size)
    # each label beside its line and clear of the winds (the apogee's above it first, the
    # ground's below): where no place is clear, the legend names the line
    for y, what, colour, ls, up in ((top, "apogee", "k", "--", True), (ground, "ground", "0.35", ":", False)):
        ax.axhline(y, color=colour, ls=ls, lw=0.8)
        texts = (f"{what} {y:,.0f} ft AMSL", f"{what} {y:,.0f} ft")
        if not _label_clear(ax, (ax, ax2), y, texts, colour, up, size):
            ax.plot([], [], color=colour, ls=ls, lw=0.8, label=texts[0])
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1],
              **(legend or dict(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=size, frameon=False)))


#: Where a label beside a line may go (axes fraction, alignment), in the order tried: at the
#: right, at the left, then centred between the winds.
LABEL_PLACES = ((0.98, "right"), (0.02, "left"), (0.5, "center"), (0.35, "center"), (0.65, "center"))


def _label_clear(ax, data_axes, y: float, texts: tuple[str, ...], colour, up: bool, size: float) -> bool:
    """Label the line at height ``y`` of ``ax`` where the text covers none of the lines and
    markers of ``data_axes`` (in pixels, each line a point a pixel along it, padded by its
    half width or a marker's radius): the first of ``texts`` (a shorter one next) that fits
    on the line's ``up`` side first, then the other, at each of :data:`LABEL_PLACES` in turn.
    False where none fits (nothing is drawn)."""
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    px = fig.dpi / 72.0
    box = ax.bbox
    points = []
    for a in data_axes:
        for line in a.get_lines():
            xy = np.asarray(line.get_xydata(), dtype=float)
            if len(xy) == 0:
                continue
            d = a.transData.transform(xy)
            ok = np.isfinite(d).all(axis=1)
            if line.get_marker() not in (None, "None", "", " "):
                points.append(np.column_stack([d[ok], np.full(ok.sum(), line.get_markersize() / 2 * px)]))
            if line.get_linestyle() not in ("None", "", " ") and len(d) > 1:
                seg = ok[:-1] & ok[1:]
                for (x0, y0), (x1, y1) in zip(d[:-1][seg], d[1:][seg]):
                    k = np.linspace(0.0, 1.0, int(max(abs(x1 - x0), abs(y1 - y0))) + 2)
                    points.append(np.column_stack([x0 + (x1 - x0) * k, y0 + (y1 - y0) * k,
                                                   np.full(k.size, line.get_linewidth() / 2 * px)]))
    pts = np.concatenate(points) if points else np.zeros((0, 3))
    pts = pts[(pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)]
    for text in texts:
        for side in (up, not up):
            for x, ha in LABEL_PLACES:
                t = ax.annotate(text, (x, y), xycoords=("axes fraction", "data"), xytext=(0, 2 if side else -2),
                                textcoords="offset points", ha=ha, va="bottom" if side else "top", fontsize=size,
                                color=colour, zorder=4)
                b = t.get_window_extent(renderer)
                pad = pts[:, 2] + px   # a point's clearance from the text
                inside_axes = box.y0 <= b.y0 and b.y1 <= box.y1
                if inside_axes and not np.any((pts[:, 0] > b.x0 - pad) & (pts[:, 0] < b.x1 + pad)
                                              & (pts[:, 1] > b.y0 - pad) & (pts[:, 1] < b.y1 + pad)):
                    return True
                t.remove()
    return False


def model_words(result: Result) -> str:
    """A run's error model in its first words, for a title: 'forecast error (RMS vector σ deep
    ...)' -> 'forecast error', 'ensemble: the 11 members ...' -> 'ensemble (11 members of
    ecmwf_ifs025)'."""
    ws = result.wind_source
    words = re.split(r"[:(]", result.model, maxsplit=1)[0].strip()
    return words + (f" ({ws.members} members of {ws.ensemble_model or 'the ensemble'})"
                    if words == "ensemble" and ws.members else "")


def winds_words(ws) -> str:
    """Where a run's winds came from and the hour they are valid, for a title (the Results
    area gives the fetch time too)."""
    return ws.name + (f", valid {ws.valid_time}" if ws.valid_time else "")


def overview_figure(result: Result, title: str = ""):
    """Scatter and wind profile side by side (the README picture)."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5.6), gridspec_kw=dict(width_ratios=[1.25, 1]))
    scatter_axes(a1, result)  # fitted to the data: the workbook chart keeps the user's half-width
    a1.set_title("Landing scatter (sub-apogee frame)", fontsize=10)
    wind_axes(a2, result)
    a2.set_title("F214 wind profile", fontsize=10, pad=28)
    mp = result.mean_pass
    fig.suptitle(title or f"{result.points:,} passes, seed {result.seed}: mean-pass touchdown "
                 f"{np.hypot(mp.landing_east_m, mp.landing_north_m):,.0f} m from the sub-apogee point, descent "
                 f"{mp.descent_time_s:.0f} s, landing {mp.landing_speed_ms:.1f} m/s ({mp.landing_energy_j:.0f} J)\n"
                 f"error model: {model_words(result)}; winds: {winds_words(result.wind_source)}", fontsize=11)
    fig.tight_layout()
    return fig


def chart_figure(chart, series_values):
    """A chart drawn with matplotlib, for backends without native charts. ``chart`` has a
    title, axis titles, limits and a size (cm); ``series_values`` are (series, x, y) with
    each series' title, style ("markers", "marker", "line" or "held", a dashed line) and colour."""
    w, h = chart.size_cm
    fig, ax = plt.subplots(figsize=(w / 2.54, h / 2.54), dpi=100)
    hidden = set(getattr(chart, "hidden_legend", ()))
    n = len(series_values)
    for i, (s, x, y) in enumerate(series_values):   # drawn first on top, as LibreOffice draws a native chart
        colour, z, label = "#" + s.colour, 2 + n - i, "_nolegend_" if i in hidden else s.title
        if s.style in ("line", "held"):
            ax.plot(x, y, color=colour, lw=LINE_WIDTH_PT, label=label, zorder=z, ls="--" if s.style == "held" else "-")
        elif s.style == "markers":
            ax.scatter(x, y, s=MARKER_SIZE["markers"], color=colour, lw=0, alpha=0.5, label=label, zorder=z)
        else:
            ax.plot(x, y, "D", color=colour, ms=MARKER_SIZE["marker"], label=label, ls="none", zorder=z)
    if chart.x_lim:
        ax.set_xlim(*chart.x_lim)
    if chart.y_log:
        ax.set_yscale("log")
    if chart.y_lim:
        ax.set_ylim(*chart.y_lim)
    ax.set_title(chart.title, fontsize=10)
    ax.set_xlabel(chart.x_title)
    ax.set_ylabel(chart.y_title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig


def error_models_figure(inputs, points: int = 20_000, seed: int = 1, correlation_ft: float = 3000.0):
    """The same flight's scatter under the forecast error model and the paper's three
    variants, on shared axes."""
    models = [(dict(error_model="forecast"), "forecast error (the default)"),
              (dict(error_model="paper", correlation_ft=0.0), "the paper: independent slices"),
              (dict(error_model="paper", correlation_ft=correlation_ft), f"paper, AR(1), λ = {correlation_ft:,.0f} ft"),
              (dict(error_model="paper", correlation_ft="profile"), "paper, profile (one error per column)")]
    results = [simulate(inputs, points=points, seed=seed, **kw) for kw, _ in models]
    allx = np.concatenate([r.east_m for r in results] + [[0.0]])
    ally = np.concatenate([r.north_m for r in results] + [[0.0]])
    xl, yl = fit_limits(allx, ally)
    fig, axes = plt.subplots(1, 4, figsize=(19, 5.4), sharex=True, sharey=True)
    for ax, r, (_, title) in zip(axes, results, models):
        scatter_axes(ax, r)
        ax.set_xlim(*xl)
        ax.set_ylim(*yl)
        el = r.scatter.ellipses[-1]
        ax.set_title(f"{title}\n99.7 % ellipse {el.semi_major_m:,.0f} × {el.semi_minor_m:,.0f} m", fontsize=10)
    for ax in axes[1:]:
        ax.get_legend().remove()
    fig.suptitle("The paper's flight under four wind-error models (same seed, same axes)", fontsize=12)
    fig.tight_layout()
    return fig
