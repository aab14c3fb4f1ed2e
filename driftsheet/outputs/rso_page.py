"""The one-page RSO report as a page (matplotlib, ``--report``): the scatter over the range
boundary, the wind profile, and the facts of :mod:`driftsheet.outputs.report` (the key
inputs and results, P(outside) with its interval and the go/no-go advice, the failure-mode
and error-model tables, the warnings, the model, seed, date and version), which the
workbook's Report sheet shows as cells."""
from __future__ import annotations

import io
import math
import textwrap

import numpy as np

from .figures import plt, wind_axes
from .report import report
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


def report_figure(result, run_at: str, book: str = ""):
    """The one-page RSO report of ``result`` (run at ``run_at`` UTC, from ``book``): the facts
    of :func:`driftsheet.outputs.report.report`, with the scatter and the wind profile drawn."""
    facts = report(result, run_at, book)
    fig = plt.figure(figsize=A4)
    fig.text(0.05, 0.975, facts.title, fontsize=15, fontweight="bold", va="top")
    fig.text(0.95, 0.975, facts.book, fontsize=9, va="top", ha="right")
    for i, line in enumerate(facts.lines):
        fig.text(0.05, 0.953 - 0.012 * i, line, fontsize=8, va="top")
    bg, fg = ("#" + c for c in VERDICT_COLOURS[facts.verdict])
    fig.patches.append(plt.Rectangle((0.04, 0.843), 0.92, 0.083, transform=fig.transFigure, facecolor=bg,
                                     edgecolor=fg, lw=1.5))
    fig.text(0.055, 0.918, facts.headline, fontsize=12, fontweight="bold", color=fg, va="top")
    fig.text(0.055, 0.893, "\n".join(facts.advice_lines()), fontsize=7.2, color=fg, va="top")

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

    _rows(fig.add_axes((0.06, 0.275, 0.41, 0.175)), "Key inputs", [(f.label, f.text) for f in facts.inputs], 7)
    _rows(fig.add_axes((0.53, 0.275, 0.42, 0.175)), "Results (around the pad)",
          [(f.label, f.text) for f in facts.results], 7)
    for t, box in ((facts.modes, (0.06, 0.15, 0.585, 0.1)), (facts.models, (0.675, 0.15, 0.285, 0.1))):
        _table(fig.add_axes(box), t.title if t is facts.models else "Failure modes (the same winds and error model)",
               t.header, t.rows, t.widths, 6)
    if facts.same_note:
        fig.text(0.06, 0.142, facts.same_note, fontsize=5.5, color="0.3", va="top")
    warnings = facts.warnings or ["none"]
    text = "\n".join("• " + "\n  ".join(textwrap.wrap(w, 125)) for w in warnings[:4])
    fig.text(0.06, 0.125, "Warnings", fontsize=9, fontweight="bold", va="top")
    fig.text(0.06, 0.107, text, fontsize=6.5, va="top", color="#9C0006" if facts.warnings else "0.3")
    fig.text(0.06, 0.035, facts.footer[0], fontsize=7, color="0.3")
    fig.text(0.06, 0.02, facts.footer[1], fontsize=6.2, color="0.3")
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
