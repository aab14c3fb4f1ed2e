"""The altitude-limits page of the report (matplotlib, ``driftsheet limits --report``): the
apogee limit by hour (or the one limit of the book's winds), P(outside) against apogee from
the trials with their intervals and the threshold, the map of the landings with the range
boundary, the launch area and the best pad (and the landings moved there), and the table of
hours."""
from __future__ import annotations

import textwrap

import numpy as np
from matplotlib.ticker import MaxNLocator

from .. import __version__
from ..model.limits import BOOK_WINDS, headline
from ..model.rso import TAIL
from ..model.window import JUDGED_LABELS
from ..model.wording import level_pct
from ..utc import parse_utc
from .figures import hour_ticks, p_outside_axis, plt
from .map_marks import place_marks
from .page_text import facts_footer, fit_text
from .table_pages import TextTable, continued_pages, draw_rows, page_mark
from .style import MIN_TYPE_PT, PLOT_MAX_POINTS, VERDICT_COLOURS, fit_limits, hex_colour as _c, pdf_metadata

A4 = (8.27, 11.69)
TABLE_ROWS = 13   # rows the table has room for at 7 pt (the last may say where the others went)
#: The x of each column of the table of hours (axes fractions).
COLUMN_XS = (0.0, 0.18, 0.31, 0.44, 0.6, 0.68)
BEST_PAD_LABEL = "best pad"


def _trials_axes(ax, lim, hour) -> None:
    trials = sorted(lim.trials, key=lambda t: t.apogee_ft)
    if not trials:
        ax.text(0.5, 0.5, "no trial: ruled out (" + (lim.stopped or "none run") + ")", ha="center", va="center",
                transform=ax.transAxes, fontsize=7)
        ax.set_axis_off()
        return
    a = np.array([t.apogee_ft for t in trials])
    p = np.array([t.p for t in trials])
    err = [p - np.array([t.ci_low for t in trials]), np.array([t.ci_high for t in trials]) - p]
    ax.errorbar(a, p, yerr=err, fmt="o-", color=_c("mean_pass"), ms=3, lw=0.8, capsize=2,
                label="P(outside), 95 % interval (each a direct run, the book's seed)")
    ax.axhline(lim.threshold, color="0.3", ls="--", lw=0.8, label=f"threshold {level_pct(lim.threshold)}")
    if lim.limit_ft is not None:
        ax.axvline(lim.limit_ft, color=_c("limit"), lw=1.2, label=f"limit {lim.limit_ft:,.0f} ft")
    p_outside_axis(ax, lim.threshold)
    ax.set_xlabel("apogee (ft AGL)" + (f", winds of {hour}" if hour else f", {BOOK_WINDS}"), fontsize=7.5)
    ax.legend(fontsize=MIN_TYPE_PT, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3, frameon=False)


def _hours_axes(ax, rows) -> None:
    times = [parse_utc(t) for t, _ in rows]
    ok = [(t, lim) for t, (_, lim) in zip(times, rows) if lim.limit_ft is not None]
    if ok:
        ax.plot([t for t, _ in ok], [lim.limit_ft for _, lim in ok], "o-", color=_c("points"), ms=3,
                label="apogee limit (highest GO)")
    und = [(t, lim.undecided[0]) for t, (_, lim) in zip(times, rows) if lim.undecided]
    if und:
        ax.plot([t for t, _ in und], [u for _, u in und], "s", color=_c("undecided"), ms=4, mfc="none",
                label="lowest undecided apogee")
    stopped = [t for t, (_, lim) in zip(times, rows) if not lim.trials]
    if stopped:
        ax.plot(stopped, [0.0] * len(stopped), "x", color=_c("mean_pass"), ms=6,
                label="NO-GO at any apogee (surface wind)")
    ax.set_ylim(bottom=0.0)
    ax.tick_params(labelsize=MIN_TYPE_PT)
    day = hour_ticks(ax, times)
    ax.set_ylabel("apogee (ft AGL)", fontsize=7.5)
    ax.set_xlabel("valid time (UTC)" + (f", {day}" if day else ""), fontsize=7.5)
    ax.legend(fontsize=MIN_TYPE_PT, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3, frameon=False)


def _map_axes(ax, result, best, area, hour) -> None:
    """The landings at the book's apogee round today's pad, the range boundary, and with a
    launch area (``area``, else None) the area, the best pad and the landings as they fall from it."""
    rso = result.rso
    n = min(result.points, PLOT_MAX_POINTS)
    e, nn = rso.pad_east_m[:n], rso.pad_north_m[:n]
    ax.scatter(e, nn, s=2, color=_c("points"), alpha=0.6, lw=0, label=f"landings from today's pad ({n:,} shown)")
    pts = [e, nn]
    if best is not None and (best.east_m or best.north_m):
        ax.scatter(e + best.east_m, nn + best.north_m, s=2, color=_c("moved"), alpha=0.6, lw=0,
                   label="landings from the best pad")
        pts = [np.concatenate([e, e + best.east_m]), np.concatenate([nn, nn + best.north_m])]
    be, bn = rso.boundary.outline()
    extra = [(0.0, 0.0)]
    if be.size:
        ax.plot(be, bn, color=_c("boundary"), lw=2.0, label=f"range boundary ({rso.boundary.describe()})")
        extra += list(zip(be, bn))
    if area is not None:
        ae, an = area.outline()
        ax.fill(ae, an, facecolor=_c("pad"), alpha=0.25, edgecolor=_c("pad"), lw=1.5,
                label=f"launch area ({area.describe()})")
        extra += list(zip(ae, an))
    ax.plot([0.0], [0.0], "^", color="black", ms=7, label="today's pad")
    if best is not None:
        ax.plot([best.east_m], [best.north_m], "*", color=_c("mean_pass"), ms=13, mec="black", mew=0.5,
                label=BEST_PAD_LABEL)
    (x0, x1), (y0, y1) = fit_limits(*pts, extra)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.tick_params(labelsize=MIN_TYPE_PT)
    ax.set_title(f"Landings at the book's apogee ({result.inputs.apogee_ft:,.0f} ft AGL)"
                 + (f", winds of {hour}" if hour else f", {BOOK_WINDS}"), fontsize=7.5)
    ax.set_xlabel("east of today's pad (m)", fontsize=7.5)
    ax.set_ylabel("north (m)", fontsize=7.5)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=MIN_TYPE_PT, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    place_marks(ax, np.column_stack([pts[0], pts[1]]))


def limits_figure(outcome, about: list[tuple[str, object]], book: str = ""):
    """The page of ``outcome`` (a :class:`driftsheet.commands.limits.LimitsOutcome`)."""
    rows = outcome.rows
    fig = plt.figure(figsize=A4)
    fig.text(0.05, 0.975, "driftsheet — altitude limits", fontsize=15, fontweight="bold", va="top")
    fig.text(0.95, 0.975, book, fontsize=9, va="top", ha="right")
    verdict, head = headline(rows, outcome.apogee_ft)   # judged at the book's own apogee
    bg, fg = ("#" + c for c in VERDICT_COLOURS[verdict])
    fig.patches.append(plt.Rectangle((0.04, 0.86), 0.92, 0.09, transform=fig.transFigure, facecolor=bg,
                                     edgecolor=fg, lw=1.5))
    fit_text(fig, 0.055, 0.942, head, 0.89, 0.022, 12, 7.0, fontweight="bold", color=fg)   # two lines where long
    sub = (f"Best pad: {outcome.best.describe()}{outcome.best_limit.there()}" if outcome.best is not None else
           "No best pad: every hour is over the surface-wind limit, so no pad is GO at any apogee"
           if outcome.area is not None else
           "No launch area given: no best pad (set launch_area_radius_m or the launch area polygon, or --area-radius)")
    fit_text(fig, 0.055, 0.918, sub, 0.89, 0.918 - 0.86 - 0.003, 7.5, color=fg)

    hourly = len(rows) > 1 and all(t for t, _ in rows)
    when, lim0 = next(((t, lim) for t, lim in rows if lim.trials), (rows[0][0], rows[0][1]))   # the first hour flown
    _trials_axes(fig.add_axes((0.1, 0.705, 0.85, 0.11)), lim0, when)
    if hourly:
        _hours_axes(fig.add_axes((0.1, 0.545, 0.85, 0.10)), rows)
    if outcome.result is not None:
        _map_axes(fig.add_axes((0.08, 0.305, 0.45, 0.18) if hourly else (0.08, 0.33, 0.5, 0.3)),
                  outcome.result, outcome.best, outcome.area, outcome.result_hour)

    table = limits_table(rows)
    chunks = table.chunks(TABLE_ROWS)
    more = (f"... the other {len(table.rows) - len(chunks[0]):,} hours continue on page 2"
            if len(chunks) > 1 else "")
    draw_rows(fig.add_axes((0.05, 0.125, 0.9, 0.15)), table, chunks[0], 12, more)
    page_mark(fig, len(chunks))
    facts_footer(fig, 0.118, 0.11, MIN_TYPE_PT, about, ("Winds", "Error model", *JUDGED_LABELS, "Passes, seed", "Held as typed",
                                              "Forecast age"), f"driftsheet {__version__}. {TAIL}")
    return fig


def limits_table(rows) -> TextTable:
    """The table of every hour's limit (or the one of the book's winds): the limit, the
    lowest NO-GO, the undecided apogees, the trials, and why an hour stopped."""
    header = ["Valid time (UTC)", "Apogee limit", "NO-GO from", "Undecided", "Trials", "Note"]
    table = []
    for t, lim in rows:
        und = ("" if not lim.undecided else f"{lim.undecided[0]:,.0f} ft" if lim.undecided[0] == lim.undecided[1]
               else f"{lim.undecided[0]:,.0f}–{lim.undecided[1]:,.0f} ft")
        table.append([t or BOOK_WINDS, f"{lim.limit_ft:,.0f} ft" if lim.limit_ft is not None else "—",
                      f"{lim.nogo_ft:,.0f} ft" if lim.nogo_ft is not None else "—", und, f"{len(lim.trials)}",
                      textwrap.shorten(lim.brief or lim.stopped, 60) if lim.stopped else lim.unchecked_brief])
    return TextTable(header, list(COLUMN_XS), table)


def limits_figures(outcome, about, book: str = "") -> list:
    """The limits page, and where its table of hours does not fit on it, the pages that
    carry the table on."""
    table = limits_table(outcome.rows)
    return [limits_figure(outcome, about, book)] + continued_pages(
        table, table.chunks(TABLE_ROWS), "driftsheet — altitude limits", book, f"driftsheet {__version__}. {TAIL}",
        lambda a, b: f"hours {a} to {b} of {len(table.rows)}")


def save_limits_pdf(outcome, about, f, book: str = "", stamp: str = "") -> None:
    """Write the limits page (and its table's further pages) as PDF to the binary file ``f``
    (``stamp``: where it was written from, in its keywords)."""
    from matplotlib.backends.backend_pdf import PdfPages
    with PdfPages(f, metadata=pdf_metadata(stamp)) as pdf:
        for fig in limits_figures(outcome, about, book):
            pdf.savefig(fig)
            plt.close(fig)

