"""The one-page RSO report (matplotlib): the scatter over the range boundary, the wind
profile, the key inputs and results, P(outside) with its interval and the go/no-go
advice, the warnings, the model, seed, date and version. Saved as PDF (``--report``) and as
a PNG on the workbook's Report sheet."""
from __future__ import annotations

import io
import math
import textwrap

import numpy as np

from .. import __version__
from ..model.decision import VERDICT_WORDS
from ..model.failures import SPEC_OF
from .figures import plt, wind_axes
from .style import PLOT_MAX_POINTS, VERDICT_COLOURS, hex_colour as _c

A4 = (8.27, 11.69)


def _scatter_pad(ax, result) -> None:
    rso = result.rso
    n = min(result.points, PLOT_MAX_POINTS)
    e, nn = rso.pad_east_m[:n], rso.pad_north_m[:n]
    failed = [o for o in result.modes[1:] if o.flown]
    ax.scatter(e, nn, s=1.5, color=_c("points"), alpha=0.35, lw=0,
               label=f"{'nominal ' if failed else ''}landings ({n:,} shown)")
    extent_pts = [e, nn]
    for o in failed:  # each failure mode's landings in its own colour
        fe, fn = o.rso.pad_east_m[:n], o.rso.pad_north_m[:n]
        ax.scatter(fe, fn, s=1.5, color=_c(o.key), alpha=0.35, lw=0,
                   label=f"{o.mode.label.lower()}, {o.mode.chance}")
        extent_pts += [fe, fn]
    st = rso.pad_stats
    for i, el in enumerate(st.ellipses):
        oe, on = el.outline(st.mean_east_m, st.mean_north_m, 181)
        ax.plot(oe, on, color=_c(f"ellipse{i + 1}"), lw=1.1, label=f"{el.probability:.1%} ellipse")
    t = np.linspace(0, 2 * math.pi, 181)
    extent = [max(float(np.abs(a).max()) for a in extent_pts) if e.size else 1.0]
    for p, r in rso.radii.items():
        if p in (0.5, 0.997):
            ax.plot(r * np.sin(t), r * np.cos(t), ls="--", lw=0.8, color="0.45")
            top = p == 0.997  # labels at opposite ends, so close circles stay readable
            ax.annotate(f"{p:.1%}: {r:,.0f} m", (0, r if top else -r), fontsize=6, color="0.35", ha="center",
                        va="bottom" if top else "top")
            extent.append(r)
    be, bn = rso.boundary.outline()
    if be.size:
        ax.plot(be, bn, color=_c("boundary"), lw=2.0, label=f"range boundary ({rso.boundary.describe()})")
        extent.append(np.abs(np.concatenate([be, bn])).max())
    ax.plot(0, 0, "^", color=_c("pad"), mec="k", ms=10, label="pad", zorder=5)
    ax.plot(rso.offset_e, rso.offset_n, "k+", ms=10, mew=2, label="sub-apogee point", zorder=5)
    ax.plot(rso.mean_pass_e, rso.mean_pass_n, "D", color=_c("mean_pass"), ms=6, label="mean-pass touchdown", zorder=5)
    half = max(max(extent), abs(rso.offset_e), abs(rso.offset_n), 50.0) * 1.12
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("east of the pad (m)", fontsize=8)
    ax.set_ylabel("north of the pad (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, loc="upper left", framealpha=0.9)
    ax.set_title("Where it lands, around the pad (dashed: 50 % and 99.7 % circles)", fontsize=9)


def _rows(ax, title: str, rows: list[tuple[str, str]], size: float = 7.5) -> None:
    ax.axis("off")
    ax.set_title(title, fontsize=9, loc="left", fontweight="bold")
    y = 0.97
    step = 1.0 / (len(rows) + 1.5)
    for label, value in rows:
        ax.text(0.0, y, label, fontsize=size, va="top", transform=ax.transAxes)
        ax.text(1.0, y, value, fontsize=size, va="top", ha="right", transform=ax.transAxes, fontweight="bold")
        y -= step


def _table(ax, title: str, header: list[str], rows: list[list[str]], widths: list[float], size: float = 6.5) -> None:
    """A small table of text: the first column left-aligned, the others right-aligned."""
    ax.axis("off")
    ax.set_title(title, fontsize=9, loc="left", fontweight="bold")
    step = 1.0 / (len(rows) + 1.6)
    xs = np.cumsum([0.0] + widths[:-1])
    for i, row in enumerate([header] + rows):
        y = 0.97 - i * step
        for j, (x, text) in enumerate(zip(xs, row)):
            right = j > 0
            ax.text(x + (widths[j] if right else 0.0), y, text, fontsize=size, va="top", transform=ax.transAxes,
                    ha="right" if right else "left", fontweight="bold" if i == 0 else "normal")


def _pct(p) -> str:
    return f"{p:.2%}"


def mode_rows(result) -> list[list[str]]:
    """The failure-mode table of the report: one row a distinct descent."""
    rows = []
    for o in result.modes:
        po = o.outside
        risk = f"{_pct(po.p)} ({_pct(po.ci_low)}–{_pct(po.ci_high)})" if po else ("not flown" if not o.flown else "—")
        rows.append([o.mode.label + (" +" if o.mode.same_as else ""), f"{o.mode.probability:.1%}",
                     f"{o.pad_range_m:,.0f} m at {o.pad_bearing_deg:.0f}°", f"{o.touchdown.descent_time_s:,.0f} s",
                     f"{o.touchdown.landing_speed_ms:.1f} m/s", f"{o.energy.mean_pass_j:,.0f} J", risk])
    if result.combined:
        c = result.combined
        rows.append(["Combined", "100%", "", "", "", "", f"{_pct(c.p)} ({_pct(c.ci_low)}–{_pct(c.ci_high)})"])
    return rows


def model_rows(result) -> list[list[str]]:
    if not result.decision:
        return [["no range boundary: nothing to compare", "", ""]]
    d = result.decision
    return [[r.model.short + (" (configured)" if r.configured else ""),
             f"{_pct(r.p)} ({_pct(r.ci_low)}–{_pct(r.ci_high)})",
             VERDICT_WORDS[r.verdict] + (" ◀" if r is d.driver else "")]
            for r in d.risks]


def report_figure(result, run_at: str, book: str = ""):
    """The one-page RSO report of ``result`` (run at ``run_at`` UTC, from ``book``)."""
    inp = result.inputs
    rso, td = result.rso, result.touchdown
    po = rso.outside
    verdict = result.verdict
    fig = plt.figure(figsize=A4)
    fig.text(0.05, 0.975, "driftsheet — RSO report", fontsize=15, fontweight="bold", va="top")
    fig.text(0.95, 0.975, book, fontsize=9, va="top", ha="right")
    fig.text(0.05, 0.953, f"Descent from {inp.apogee_ft:,.0f} ft AGL; {result.points:,} randomised passes; "
                          f"{result.model}", fontsize=8, va="top")
    fig.text(0.05, 0.941, f"Winds: {result.wind_source.describe()}", fontsize=8, va="top")
    bg, fg = ("#" + c for c in VERDICT_COLOURS[verdict])
    headline = {"go": "GO is supported by the model", "no-go": "NO-GO advised by the model",
                "undecided": "Undecided: the model cannot separate P(outside) from the threshold",
                None: "No range boundary given"}[verdict]
    advice = "\n".join(textwrap.wrap(result.advice, 118))
    fig.patches.append(plt.Rectangle((0.04, 0.843), 0.92, 0.083, transform=fig.transFigure, facecolor=bg,
                                     edgecolor=fg, lw=1.5))
    fig.text(0.055, 0.918, headline, fontsize=12, fontweight="bold", color=fg, va="top")
    fig.text(0.055, 0.893, advice, fontsize=7.2, color=fg, va="top")

    ax1 = fig.add_axes((0.08, 0.49, 0.5, 0.325))
    _scatter_pad(ax1, result)
    ax2 = fig.add_axes((0.68, 0.52, 0.27, 0.27))
    wind_axes(ax2, result)
    ax2.tick_params(labelsize=6)
    for a in fig.axes[-1:]:
        a.tick_params(labelsize=6)
    for a in fig.axes[-2:]:  # the speed axis and its twin for direction
        a.xaxis.label.set_size(7)
        a.yaxis.label.set_size(7)
    fig.axes[-1].set_xlabel("direction FROM (° true)", fontsize=7, color=_c("f214"))
    fig.text(0.815, 0.825, "F214 wind profile", fontsize=9, ha="center")

    offset = (f"{inp.apogee_offset_m:,.0f} m at {inp.apogee_offset_bearing_deg:.0f}° true"
              if inp.apogee_offset_m else "none (apogee over the pad)")
    site = (f"{inp.launch_lat_deg:.5f}, {inp.launch_lon_deg:.5f}" if inp.has_site else "not given")
    inputs = [
        ("Apogee / main deployment", f"{inp.apogee_ft:,.0f} / {inp.main_ft:,.0f} ft AGL"),
        ("Launch site altitude", f"{inp.launch_alt_ft:,.0f} ft AMSL"),
        ("Launch site (lat, lon)", site),
        ("Apogee offset from pad", offset),
        ("Mass", f"{inp.mass_kg:g} kg"),
        ("Drogue", f"{inp.drogue_diameter_in:g} in, Cd {inp.drogue_cd:g}" if inp.drogue_diameter_in else "none"),
        ("Main", f"{inp.main_diameter_in:g} in, Cd {inp.main_cd:g}"),
        ("Deploy", td.deployment.replace("dual deploy: ", "")),
        ("Range boundary", rso.boundary.describe()),
        ("Thresholds", f"P(outside) {inp.outside_threshold_pct:g} %, energy {inp.energy_threshold_j:g} J"),
    ]
    radii = rso.radii
    el = result.scatter.ellipses[-1]
    pad_range = rso.pad_stats.range_m
    results = [
        ("P(landing outside), as configured", f"{po.p:.2%}  (95 %: {po.ci_low:.2%} – {po.ci_high:.2%})" if po else "—"),
        ("Surface wind at the site", (f"{result.surface_wind_mph:.1f} mph (limit {inp.surface_wind_limit_mph:g} mph)"
                                      if result.surface.known else "not known: limit not checked")),
        ("Mean-pass touchdown from pad", f"{rso.touchdown_range_m:,.0f} m at {rso.touchdown_bearing_deg:.0f}°"),
        ("Range from pad: mean ± 3σ", f"{pad_range.mean:,.0f} ± {3 * pad_range.sd:,.0f} m"),
        ("Radius holding 50 / 95 / 99.7 %", f"{radii[0.5]:,.0f} / {radii[0.95]:,.0f} / {radii[0.997]:,.0f} m"),
        ("99.7 % ellipse (semi-axes)", f"{el.semi_major_m:,.0f} × {el.semi_minor_m:,.0f} m, "
                                       f"{el.orientation_deg:.0f}°"),
        ("Descent time", f"{td.descent_time_s:,.0f} s"),
        ("Landing speed", f"{td.landing_speed_ms:.1f} m/s"),
        ("Landing energy", f"{rso.energy.mean_pass_j:,.0f} J ({'ABOVE' if rso.energy.above else 'below'} "
                           f"{rso.energy.threshold_j:g} J)"),
    ]
    _rows(fig.add_axes((0.06, 0.275, 0.41, 0.175)), "Key inputs", inputs, 7)
    _rows(fig.add_axes((0.53, 0.275, 0.42, 0.175)), "Results (around the pad)", results, 7)
    _table(fig.add_axes((0.06, 0.15, 0.585, 0.1)), "Failure modes (the same winds and error model)",
           ["Mode", "p", "From pad", "Descent", "Landing", "Energy", "P(outside), 95 %"], mode_rows(result),
           [0.15, 0.07, 0.2, 0.09, 0.11, 0.11, 0.27], 6)
    _table(fig.add_axes((0.675, 0.15, 0.285, 0.1)), "P(outside) by error model",
           ["Model", "P(outside), 95 %", "Verdict"], model_rows(result), [0.28, 0.52, 0.2] if result.decision else
           [1.0, 0.0, 0.0], 6)
    if any(o.mode.same_as for o in result.modes):
        same = "; ".join(f"{o.mode.label} + {', '.join(SPEC_OF[k].label.lower() for k in o.mode.same_as)}"
                         for o in result.modes if o.mode.same_as)
        fig.text(0.06, 0.142, f"+ the same descent for this rocket, probabilities added: {same}", fontsize=5.5,
                 color="0.3", va="top")

    warnings = result.warnings or ["none"]
    text = "\n".join("• " + "\n  ".join(textwrap.wrap(w, 125)) for w in warnings[:4])
    fig.text(0.06, 0.125, "Warnings", fontsize=9, fontweight="bold", va="top")
    fig.text(0.06, 0.107, text, fontsize=6.5, va="top", color="#9C0006" if result.warnings else "0.3")
    fig.text(0.06, 0.035, f"Model: {result.model}.  Seed {result.seed}.  Run {run_at} UTC.  "
                          f"driftsheet {__version__}.", fontsize=7, color="0.3")
    fig.text(0.06, 0.02, "The model is experimental and uncalibrated (the paper's words). It starts at apogee and moves "
                         "with the forecast wind; a failure mode flies without the failed chutes.",
             fontsize=6.2, color="0.3")
    return fig


def report_png(result, run_at: str, dpi: int = 90) -> bytes:
    """The one-page report as PNG bytes (the workbook's Report sheet)."""
    fig = report_figure(result, run_at)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def save_report_pdf(result, run_at: str, f, book: str = "") -> None:
    """Write the one-page report as PDF to the binary file ``f``."""
    fig = report_figure(result, run_at, book)
    fig.savefig(f, format="pdf")
    plt.close(fig)
