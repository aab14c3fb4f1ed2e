"""The 'Verification' sheet of `driftsheet verify`: coverage by error model, with a native
chart of the share of real landings inside each ellipse against the ellipse's level, and
the miss of every flight under every model."""
from __future__ import annotations

from pathlib import Path

from ..model.verify import LEVELS, Verification
from ..model.wording import level_pct, pct_interval, sentence
from ..outputs.style import IDEAL_COLOUR, MODEL_COLOURS
from . import layout as L
from ..xlsx import a1
from .cells import Cell, Chart, Series, Sheet
from .flights import save_flights_sheet

COVERAGE_ROW = 3        # the coverage table's header
#: An ellipse's area in km²: to a tenth, and under 1 km² to a thousandth (the paper's model's
#: ellipses on radiosonde descents are hundredths of a km², which a tenth shows as 0.0).
AREA_FORMAT = "[<1]0.000;#,##0.0"


def area_text(km2: float) -> str:
    """An area in km² as the sheet's :data:`AREA_FORMAT` shows it."""
    return f"{km2:.3f}" if km2 < 1 else f"{km2:,.1f}"


#: The columns of the sheet's widest table (the coverage of each model).
COLUMNS = 14


def verification_sheet(res: Verification) -> Sheet:
    cells = [Cell(1, 1, "Verification on recorded descents: the share of real landings inside each model's ellipses "
                        "(right for a model whose spread is right: 50 %, 95 %, 99.7 %)", style="title", wrap=COLUMNS)]
    heads = ["Error model", "Flights", *(f"Inside {level_pct(p)}" for p in LEVELS),
             *(f"Share in {level_pct(p)}" for p in LEVELS), *(f"Binomial p, {level_pct(p)}" for p in LEVELS),
             "95 % interval of the 95 % share", "Median 95 % ellipse km²", "Model"]
    r = COVERAGE_ROW
    cells += [Cell(r, j, h, style="header", wrap=1) for j, h in enumerate(heads, start=1)]
    for c in res.coverage:
        r += 1
        lo, hi = c.intervals[0.95]
        row = [c.model, c.flights, *(c.inside[p] for p in LEVELS), *(c.share(p) for p in LEVELS),
               *(c.binomial_p(p) for p in LEVELS), pct_interval(lo, hi, 0), c.median_ellipse95_km2, c.name]
        fmts = ["General", "0", "0", "0", "0", "0.0%", "0.0%", "0.0%", "0.000", "0.000", "0.000", "General",
                AREA_FORMAT, "General"]
        cells += [Cell(r, j, v, f, "label", wrap=1 if j == len(row) else 0)   # the model's words wrap
                  for j, (v, f) in enumerate(zip(row, fmts), start=1)]
    # the chart's data: nominal level against each model's share, and the ideal line
    r += 2
    cells.append(Cell(r, 1, "Nominal level", style="header"))
    cells += [Cell(r, 2 + i, c.model, style="header") for i, c in enumerate(res.coverage)]
    ideal_col = 2 + len(res.coverage)
    cells.append(Cell(r, ideal_col, "ideal", style="header"))
    for k, p in enumerate(LEVELS, start=1):
        cells.append(Cell(r + k, 1, p, "0.0%", "label"))
        cells += [Cell(r + k, 2 + i, c.share(p), "0.0%", "label") for i, c in enumerate(res.coverage)]
        cells.append(Cell(r + k, ideal_col, p, "0.0%", "label"))
    first, last = r + 1, r + len(LEVELS)
    series = [Series(c.model, L.VERIFICATION_SHEET, 1, 2 + i, first, last, "line", MODEL_COLOURS[i % len(MODEL_COLOURS)])
              for i, c in enumerate(res.coverage)]
    series.append(Series("ideal", L.VERIFICATION_SHEET, 1, ideal_col, first, last, "line", IDEAL_COLOUR))
    r = last + 2
    cells.append(Cell(r, 1, "Every flight under every model, each model's exact mean and covariance (Gaussian, or "
                            f"Student-t where the model has tails). {sentence(VERDICT_COLUMNS)}", style="title",
                            wrap=COLUMNS))
    r += 1
    heads = ("Flight", "Error model", "Predicted drift m", "Miss m", "Miss % of drift", "Along m", "Cross m", "z",
             "95 % ellipse km²")
    cells += [Cell(r, j, h, style="header", wrap=1) for j, h in enumerate(heads, start=1)]
    for v in res.verdicts:
        r += 1
        row = (v.flight, v.model, v.drift_m, v.miss_m, v.miss_pct / 100.0, v.along_m, v.cross_m, v.z, v.ellipse95_km2)
        fmts = ("General", "General", "#,##0", "#,##0", "0.0%", "#,##0", "#,##0", "0.00", AREA_FORMAT)
        cells += [Cell(r, j, x, f, "label", wrap=1 if j == 2 else 0)   # a model's name wraps in its column
                  for j, (x, f) in enumerate(zip(row, fmts), start=1)]
    # the chart below the tables, on a page of its own (across a page break it printed in halves)
    chart_row = r + 3
    chart = Chart(L.VERIFICATION_SHEET, a1.ref(chart_row, 1), "Real landings inside each ellipse", "Ellipse level",
                  "Share of real landings", series, (0.0, 1.0), (0.0, 1.0), x_format="0%", y_format="0%")
    # the headings wrapped in their columns, the models' words in the last: the sheet prints one
    # landscape page wide at 8 pt or more (at 15 characters a column and the words run on, 6 pt)
    widths = {1: 18, **{j: 10 for j in range(2, 12)}, 12: 14, 13: 12, 14: 40}
    return Sheet(L.VERIFICATION_SHEET, cells, charts=[chart], widths=widths, freeze_rows=0,
                 print_setup=L.PrintSetup(True, 1, 0, breaks_after=(chart_row - 1,)))


def save_verification(res: Verification, source: Path | None, target: Path, flights: list,
                      origin: Path | None = None) -> list[str]:
    """The Verification sheet into the flights book (:func:`~driftsheet.workbook.flights.save_flights_sheet`)."""
    return save_flights_sheet(verification_sheet(res), source, target, flights, origin)


#: What the per-flight columns are, in the console and on the sheet.
VERDICT_COLUMNS = ("miss: from the mean pass's touchdown; along: the miss along the predicted drift, + where the "
                   "real landing went further; cross: across it, + to its right; z: the real landing's Mahalanobis "
                   "distance from the model's mean and covariance, inside its p region where z² ≤ −2 ln(1 − p) "
                   "(Gaussian) or z² ≤ (ν − 2)((1 − p)^(−2/ν) − 1) (Student-t tails of ν)")


