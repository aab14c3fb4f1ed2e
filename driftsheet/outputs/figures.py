"""Matplotlib figures of a result (no files: callers save them)."""
from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..model.descent import wind_table  # noqa: E402
from ..model.simulate import Result, simulate  # noqa: E402
from ..model.wording import level_pct, pct  # noqa: E402
from .style import (DIRECTION_LIMITS, LINE_WIDTH_PT, MARKER_SIZE, PLOT_MAX_POINTS, fit_limits,  # noqa: E402
                    hex_colour, scatter_limits)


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
    ax.grid(alpha=0.3)
    ax.set_xlabel("east of the sub-apogee point (m)")
    ax.set_ylabel("north (m)")
    # below the axes, never over a landing
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=7, frameon=False)


def wind_axes(ax, result: Result, legend: dict | None = None) -> None:
    """Wind speed (kt, bottom axis) and direction FROM (deg true, top axis) against altitude;
    ``legend`` places the legend (matplotlib's keywords; default below the axes, clear of the
    lowest rows and the VRB shading)."""
    h, spd, hdg, var = wind_table(result.wind, result.inputs.top_amsl_ft)
    w = result.wind
    ax.plot(spd, h, color=hex_colour("profile"), label="speed (kt)")
    ax.plot(w.speed_kt, w.alt_ft, "o", color=hex_colour("profile"), ms=4)
    ax.set_xlabel("wind speed (kt)", color=hex_colour("profile"))
    ax.set_ylabel("altitude (ft AMSL)")
    ax2 = ax.twiny()
    ax2.plot(hdg, h, color=hex_colour("f214"), label="direction FROM (° true)")
    ax2.plot(w.heading_deg, w.alt_ft, "s", color=hex_colour("f214"), ms=4)
    ax2.set_xlim(*DIRECTION_LIMITS)
    ax2.set_xticks(range(0, 361, 90))
    ax2.set_xlabel("direction the wind blows FROM (° true)", color=hex_colour("f214"))
    if var.any():
        ax.fill_betweenx(h, 0, max(spd.max(), 1) * 1.05, where=var, color="0.85", label="VRB (variable)")
    top = result.inputs.top_amsl_ft
    ax.axhline(top, color="k", ls="--", lw=0.8)
    ax.text(0.02, top, " apogee", va="top", fontsize=7, transform=ax.get_yaxis_transform())
    ax.axhline(result.inputs.launch_alt_ft, color="0.4", ls=":", lw=0.8)
    ax.set_ylim(0, max(h.max(), top) * 1.02)
    ax.grid(alpha=0.3)
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1],
              **(legend or dict(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=7, frameon=False)))


def model_words(result: Result) -> str:
    """A run's error model in its first words, for a title: 'forecast error (RMS vector σ deep
    ...)' -> 'forecast error', 'ensemble: each pass one of ...' -> 'ensemble (11 members of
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
    each series' title, style ("markers", "marker" or "line") and colour."""
    w, h = chart.size_cm
    fig, ax = plt.subplots(figsize=(w / 2.54, h / 2.54), dpi=100)
    for s, x, y in series_values:
        colour = "#" + s.colour
        if s.style == "line":
            ax.plot(x, y, color=colour, lw=LINE_WIDTH_PT, label=s.title)
        elif s.style == "markers":
            ax.scatter(x, y, s=MARKER_SIZE["markers"], color=colour, lw=0, alpha=0.5, label=s.title)
        else:
            ax.plot(x, y, "D", color=colour, ms=MARKER_SIZE["marker"], label=s.title, ls="none")
    if chart.x_lim:
        ax.set_xlim(*chart.x_lim)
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
