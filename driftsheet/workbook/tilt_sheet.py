"""The Tilt sheet of `driftsheet tilt`: written, and read back so that a run's report can give
the tilt the search found (docs/MODEL.md "Which way to tilt the rod").

The sheet holds the answer's lines, then every rod tried, one row each; its Answer column marks
the rods the answer names (best, vertical, centred), which is what a run reads back, with the
inputs the search was flown with (the record's): a Tilt sheet of other inputs is said to be
stale, never given as today's answer.
"""
from __future__ import annotations

import numpy as np

from ..model.tilt import TiltAnswer, TiltSearch, TiltTrial
from ..model.wording import pct_band
from . import layout as L
from ..xlsx import a1
from .cells import Cell, Sheet, Table
from ..xlsx.package import Package

#: The inputs a tilt search does not depend on: it flies the ascent whatever ``ascent`` says, and
#: every rod up to the maximum whatever the book's rod is. Setting the rod to the tilt found does
#: not make the sheet stale.
FREE_INPUTS = ("ascent", "rod_tilt_deg", "rod_bearing_deg")
#: The Answer column's words, for the rods the answer names.
BEST, VERTICAL, CENTRED = "best", "vertical", "centred"
#: The table's columns: (header, unit, the trial's field, number format).
COLUMNS = (("Tilt", "° from vertical", "tilt_deg", "0.0"), ("Toward", "° true", "bearing_deg", "0"),
           ("Apogee", "ft AGL", "apogee_ft", "#,##0"), ("Apogee east", "m", "apogee_east_m", "#,##0"),
           ("Apogee north", "m", "apogee_north_m", "#,##0"), ("Mean pass east", "m from pad", "land_east_m", "#,##0"),
           ("Mean pass north", "m from pad", "land_north_m", "#,##0"),
           ("Inside the range by", "m", "margin_m", "#,##0"), ("From the centre", "m", "centre_miss_m", "#,##0"),
           ("P(outside)", "", "p", "0.00%"), ("95 % low", "", "ci_low", "0.00%"), ("95 % high", "", "ci_high", "0.00%"),
           ("Verdict", "", "verdict", "@"), ("Passes", "", "points", "#,##0"), ("Answer", "", None, "@"))
HEADER = tuple(c[0] for c in COLUMNS)


def trial_words(t: TiltTrial, places: int = 2) -> str:
    return (f"{t.words()}: P(outside) {pct_band(t.p, t.ci_low, t.ci_high, places)}, {t.verdict}; mean pass lands "
            f"{np.hypot(t.land_east_m, t.land_north_m):,.0f} m from the pad, apogee {t.apogee_ft:,.0f} ft")


def lines(found: TiltSearch) -> list[str]:
    """The search in words, for the terminal and the sheet."""
    v, b, c = found.vertical, found.best, found.centred
    out = [f"Rod tilts up to {found.max_deg:g}° from vertical, all round, under the {found.model} error model:",
           f"  best       {trial_words(b)}",
           f"  vertical   {trial_words(v)}",
           f"  centred    {c.words()}: its mean pass lands {c.centre_miss_m:,.0f} m from the range's centre "
           f"(the vertical rod's {v.centre_miss_m:,.0f} m)"
           + (f"; P(outside) {pct_band(c.p, c.ci_low, c.ci_high)}" if c.run else "")]
    if b is v:
        out.append("  no tilt does better than the vertical rod")
    return out


def answer_of(found: TiltSearch, t: TiltTrial) -> str:
    """The Answer column of the rod ``t``: which of the answer's rods it is ("best, vertical"), or ""."""
    return ", ".join(w for w, x in ((BEST, found.best), (VERTICAL, found.vertical), (CENTRED, found.centred)) if x is t)


def tilt_sheet(found: TiltSearch, book: str) -> Sheet:
    """The Tilt sheet: the answer's lines, then every rod tried (the ones run in full with their
    P(outside)), the answer's rods named in its Answer column."""
    cells = [Cell(1, 1, f"Which way to tilt the rod (driftsheet tilt {book})", style="title")]
    for i, text in enumerate(lines(found), start=2):
        cells.append(Cell(i, 1, text, "@", "label"))
    ts = found.trials
    cols = []
    for _header, _unit, field, fmt in COLUMNS:
        if field is None:
            cols.append(np.array([answer_of(found, t) for t in ts], dtype=object))
        elif fmt == "@":
            cols.append(np.array([getattr(t, field) or "" for t in ts], dtype=object))
        else:
            cols.append(np.array([np.nan if getattr(t, field) is None else getattr(t, field) for t in ts], dtype=float))
    table = Table(len(lines(found)) + 3, 1, list(HEADER), [c[1] for c in COLUMNS], cols, [c[3] for c in COLUMNS])
    return Sheet(L.TILT_SHEET, cells, [table], widths={1: 12}, freeze_rows=0, print_setup=L.PrintSetup(True, 1, 0))


def _trial(row: dict[int, object]) -> TiltTrial | None:
    """A rod of the table's row (column number -> value), or None where a number is missing."""
    values = {}
    for j, (_header, _unit, field, fmt) in enumerate(COLUMNS, start=1):
        if field is None:
            continue
        v = row.get(j)
        if fmt == "@":
            values[field] = str(v) if v else None
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            values[field] = int(v) if field == "points" else float(v)
        elif field in ("p", "ci_low", "ci_high", "points") and v is None:
            values[field] = None
        else:
            return None
    return TiltTrial(**values)


def read_tilt(pkg: Package, inp) -> TiltAnswer | None:
    """The answer of the book's Tilt sheet (driftsheet's own), or None where there is none. It
    is stale where its first line is marked so, where the inputs it was flown with differ from
    ``inp`` (but for :data:`FREE_INPUTS`), or where its rows are not whole."""
    from .ownership import owns_sheet
    from .record import read_record, sheet_values
    from .stale import STALE, changed_inputs
    part = pkg.sheet_part(L.TILT_SHEET)
    if part is None:
        return None
    record = read_record(pkg, a1.rc(L.RESULTS.anchor))
    if not owns_sheet(pkg, L.TILT_SHEET, record):
        return None
    values = sheet_values(pkg, part)
    rows: dict[int, dict[int, object]] = {}
    for (r, c), v in values.items():
        rows.setdefault(r, {})[c] = v
    head = next((r for r, row in sorted(rows.items()) if tuple(row.get(j) for j in range(1, len(HEADER) + 1))
                 == HEADER), None)
    found = {}
    if head is not None:
        for r in sorted(rows):
            if r > head + 1:
                for word in str(rows[r].get(len(HEADER)) or "").split(", "):
                    if word in (BEST, VERTICAL):
                        found[word] = _trial(rows[r])
    stale = ""
    flown = record.flown.get(L.TILT_SHEET)
    changed = [k for k in changed_inputs(flown, inp) if k not in FREE_INPUTS] if flown else []
    if str(values.get((1, 1)) or "").startswith(STALE):
        stale = "marked stale"
    elif changed:
        stale = f"of other inputs ({', '.join(changed[:3])}{' ...' if len(changed) > 3 else ''})"
    elif not (found.get(BEST) and found.get(VERTICAL) and found[BEST].run and found[VERTICAL].run):
        stale = "its answer's rows are not whole"
    return TiltAnswer(found.get(BEST), found.get(VERTICAL), stale)
