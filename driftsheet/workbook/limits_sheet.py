"""The 'Limits' sheet of `driftsheet limits`: the apogee limit (by hour, with the window's
hours), the trials it rests on, and the best pad in the launch area, with native charts of
P(outside) against apogee and of the limit against the hour."""
from __future__ import annotations

import numpy as np

from ..model.decision import VERDICT_WORDS
from ..model.limits import bands_words, book_verdict
from ..model.window import UNCHECKED_GO_WORDS
from ..outputs.style import COLOURS
from . import layout as L
from ..xlsx import a1
from .cells import Cell, Chart, Sheet, Table, series_of
from .window_sheet import (P_AXIS_TITLE, axis_top, excel_time, fit_facts, hourly_axis, p_chart_series, p_chart_table,
                           p_log_axis, p_log_format, threshold_series, threshold_table)

TABLE_ROW = 26          # the hours' table header (the facts above it); the trials' table follows it
#: The columns the charts stand in, side by side below the tables, on a page of their own: the
#: sheet prints one landscape page wide at the tables' width (beside them it printed at 6 pt).
CHART_COLS = (1, 7)
#: The columns a fact's value is wrapped across (B to H: the tables' width).
FACT_SPAN = 7
HOUR_HEADER = ["Valid time (UTC)", "Apogee limit", "NO-GO from", "Undecided from", "Undecided to",
               "Book's apogee", "GO bands", "Note"]
HOUR_UNITS = ["", "ft AGL", "ft AGL", "ft AGL", "ft AGL", "verdict", "ft AGL", ""]
HOUR_FORMATS = ["yyyy-mm-dd hh:mm", "#,##0", "#,##0", "#,##0", "#,##0", "@", "@", "@"]
TRIAL_HEADER = ["Apogee", "P(outside)", "95 % low", "95 % high", "Verdict", "Passes", "Model"]
TRIAL_UNITS = ["ft AGL", "", "", "", "", "", ""]
TRIAL_FORMATS = ["#,##0", L.P_OUTSIDE, L.P_OUTSIDE, L.P_OUTSIDE, "@", "#,##0", "@"]


def _column(values, fmt):
    return (np.array(values, dtype=object) if fmt == "@"
            else np.array([np.nan if v is None else v for v in values], dtype=float))


def limits_sheet(rows: list[tuple[str | None, object]], about: list[tuple[str, object]], best=None) -> Sheet:
    """``rows``: (valid time or None for the book's own winds, Limit); the first flown hour's
    trials are tabled and charted (an hour the surface wind rules out has none: it says so).
    ``best``: a BestPad or None."""
    s = L.LIMITS_SHEET
    cells = [Cell(1, 1, "Altitude limits: the highest apogee whose P(outside) stays under the threshold", style="title")]
    info = list(about)
    if best is not None:   # the best pad's rows, then the limit there
        at = next((i for i, (k, _) in enumerate(info) if k == "Limit at the best pad"), len(info))
        info[at:at] = best_pad_rows(best)
    for i, (label, value) in enumerate(fit_facts(info, TABLE_ROW - 3), start=2):
        cells += [Cell(i, 1, label, style="label"),
                  Cell(i, 2, value, "@" if isinstance(value, str) else "General", wrap=FACT_SPAN)]
    hours = [[excel_time(t) if t else None, lim.limit_ft, lim.nogo_ft, *(lim.undecided or (None, None)),
              UNCHECKED_GO_WORDS if lim.unchecked_brief and book_verdict(lim) == "go" else
              VERDICT_WORDS.get(book_verdict(lim), "—"), bands_words(lim),
              f"ruled out: {lim.brief or lim.stopped}" if lim.stopped else
              "; ".join(w for w in (lim.unchecked_brief, "" if lim.limit_ft is not None else
                                    "not GO at the lowest apogee") if w)] for t, lim in rows]
    hour_cols = [_column([h[j] for h in hours], f) for j, f in enumerate(HOUR_FORMATS)]
    hour_table = Table(TABLE_ROW, 1, HOUR_HEADER, HOUR_UNITS, hour_cols, HOUR_FORMATS)
    # the trials of the first hour flown: an hour the surface wind rules out has none, and is said to be ruled out
    when, lim0 = next(((t, lim) for t, lim in rows if lim.trials), rows[0])
    trials = lim0.trials
    first = TABLE_ROW + 2 + len(hours) + 2
    how = "every apogee swept from the same draws" if lim0.swept else "each a direct run"
    title = ("Trials" + (f" of {when}" if when else "") + f" ({how}, the book's seed)" if trials else
             "No trial: " + ("every hour is ruled out by the surface-wind limit" if len(rows) > 1
                             else "the surface wind rules out any apogee"))
    cells.append(Cell(first - 1, 1, title, style="title"))
    tvals = [[t.apogee_ft, t.p, t.ci_low, t.ci_high, VERDICT_WORDS[t.verdict], t.points, t.model] for t in trials]
    trial_cols = [_column([v[j] for v in tvals], f) for j, f in enumerate(TRIAL_FORMATS)]
    trial_table = Table(first, 1, TRIAL_HEADER, TRIAL_UNITS, trial_cols,   # every bound true against the threshold
                        [L.cell_format(f, lim0.places) for f in TRIAL_FORMATS])
    tables = [hour_table, trial_table] if trials else [hour_table]
    p_chart = {}
    if trials:   # below the trials: the threshold line across the axis, and the points on the log axis
        x_lim = (0.0, axis_top([t.apogee_ft for t in trials]))
        foot, top = p_log_axis(lim0.threshold, [t.ci_high for t in trials])
        row = first + 2 + len(trials) + 1
        line = threshold_table(row, 1, x_lim, lim0.threshold, TRIAL_FORMATS[0], lim0.places)
        # beside the trials, row for row (below them they added as many rows again to the print)
        points = p_chart_table(first, trial_table.col + len(TRIAL_HEADER) + 1, trial_cols[1], trial_cols[3], foot,
                               lim0.places)
        tables += [line, points]
        p_chart = dict(series=p_chart_series(s, trial_table, 0, points, "marker") + [threshold_series(s, line,
                                                                                                        lim0.threshold)],
                       x_lim=x_lim, y_lim=(foot, top), y_log=True, y_format=p_log_format(foot))
    below = max(t.first_data_row + max(t.nrows, 1) for t in tables) + 2   # the charts' row, a page of their own
    at = [f"{a1.ref(below, c)}" for c in CHART_COLS]
    charts = [Chart(s, at[0], "P(outside) against apogee", "Apogee (ft AGL)", P_AXIS_TITLE, **p_chart)] if trials else []
    if len(rows) > 1 and all(t for t, _ in rows):
        x_lim, step, x_fmt = hourly_axis([t for t, _ in rows])
        limits = [lim.limit_ft for _, lim in rows if lim.limit_ft is not None]
        charts.append(Chart(s, at[1 if trials else 0], "Apogee limit by hour", "Valid time (UTC)", "Apogee limit (ft AGL)",
                            [series_of("Apogee limit", s, hour_table, 0, 1, len(rows), "marker", COLOURS["points"])],
                            x_lim=x_lim, y_lim=(0.0, axis_top(limits)) if limits else None, x_format=x_fmt,
                            x_major=step))
    # widened to the headings as written, and no wider: the tables print one page wide at a readable size
    # (column A to 'Limit at the best pad', which printed cut at 18)
    widths = {1: 19, 2: 12, 3: 11, 4: 15, 5: 12, 6: 13, 7: 18, 8: 22, 9: 12, 10: 12}
    return Sheet(s, cells, tables=tables, charts=charts, widths=widths, freeze_rows=0,
                 print_setup=L.PrintSetup(True, 1, 0, breaks_after=(below - 2,) if charts else ()))


def best_pad_rows(best) -> list[tuple[str, str]]:
    """The best pad as label and value rows, each its own cell (in one cell of 700 characters
    it printed cut, "... Limit at the best pad: GO up to 8"): where it is, where it stands,
    the flight it was judged by, and P(outside) there against today's pad."""
    from ..model.wording import latlon_words
    rows = [("Best pad", best.where())]
    if best.lat_deg is not None:
        rows.append(("  latitude, longitude", latlon_words(best.lat_deg, best.lon_deg)))
    if best.stays:
        rows.append(("  why today's pad", f"no pad in the launch area ({best.area}) inside the range boundary has a "
                                          f"lower P(outside), nor as low a one with its landings deeper inside the "
                                          f"range"))
    else:
        rows.append(("  stands", f"in the launch area ({best.area}) and inside the range boundary"))
    rows.append(("  judged by", best.flight().strip()))
    rows.append(("  P(outside)", best.figures()))
    away = [w for w, ok in (("outside the launch area", best.here_in_area),
                            ("outside the range boundary", best.here_in_range)) if not ok]
    if away and not best.stays:
        rows.append(("  today's pad", "stands " + " and ".join(away)))
    return rows
