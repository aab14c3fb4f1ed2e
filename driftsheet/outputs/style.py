"""The look of every chart and figure, in one place for all three renderers: the native
Excel charts written into the workbook, the charts drawn through Excel's object model
(xlwings) and the matplotlib figures (the picture, the one-page report).

Colours are RGB hex without '#'; sizes are in points.
"""
from __future__ import annotations

import math

import numpy as np

COLOURS = {"points": "4472C4", "origin": "000000", "mean_pass": "C00000", "mean": "00B050",
           # the containment ellipses in greys, darker as they hold more: no failure mode's
           # landings share their colour, so a ring is never read as a cluster's
           "ellipse1": "8C8C8C", "ellipse2": "4D4D4D", "ellipse3": "000000", "profile": "4472C4",
           "f214": "C00000", "boundary": "7030A0", "pad": "FFC000",
           # each failure mode's landings (docs/MODEL.md "Failure modes")
           "main_fails": "C55A11", "drogue_fails": "00B0F0", "nothing_opens": "A50021",
           # the limits' and the window's lines: the limit, an undecided trial, the landings from
           # the best pad, a 95 % upper bound, the 99.7 % radius
           "limit": "70AD47", "undecided": "ED7D31", "moved": "70AD47", "upper": "ED7D31", "radius": "C00000",
           "threshold": "595959",
           # the wind held beyond the F214 table's rows (no data there): a grey dashed line
           "held": "808080"}
#: Each error model's line on the verification chart, in the order verify lists them
#: (forecast, paper, AR(1), profile), then the ideal line.
MODEL_COLOURS = ("C00000", "4472C4", "7030A0", "00B050")
IDEAL_COLOUR = "000000"
#: Background and text colours of the advice box, by verdict.
VERDICT_COLOURS = {"go": ("E2F0D9", "375623"), "no-go": ("FBE5E5", "9C0006"),
                   "undecided": ("FFF2CC", "7F6000"), None: ("EDEDED", "262626")}


def pdf_metadata(stamp: str = "") -> dict[str, str]:
    """A PDF's document information: its keywords carry ``stamp``, where it was written
    from (so that a later run of the same book may replace it, and nothing else)."""
    return {"Keywords": stamp} if stamp else {}


#: Marker sizes (pt) of a series' style: "markers" are the many small landing dots, a
#: "marker" is one big symbol (the pad, the mean-pass touchdown, an F214 row).
MARKER_SIZE = {"markers": 2, "marker": 8}
LINE_WIDTH_PT = 1.5
#: The smallest type on any page driftsheet draws (pt): an RSO reads it at arm's length in a
#: field. A table that does not fit moves to another page, never to smaller type.
MIN_TYPE_PT = 7.0
#: matplotlib figures draw at most this many landings (a denser cloud adds nothing).
PLOT_MAX_POINTS = 20_000
#: The direction axis of the wind charts (deg true).
DIRECTION_LIMITS = (0.0, 360.0)
#: A P(outside) axis is logarithmic above this share of the threshold (a tenth: 0.1 % for a
#: 1 % threshold), where the threshold's line and the hours round it read apart: the report
#: draws what is under it linearly, down to 0, and a sheet's chart at its foot.
P_LOG_FLOOR_SHARE = 0.1
#: A wind profile shows the flight's heights: the ground to apogee and this share of the
#: flight's height above it (the report's profile and the workbook's Plot 1 charts).
PROFILE_HEADROOM = 0.1
#: The tick spacings an altitude axis may take (times a power of ten), and its fewest and
#: most steps.
NICE_STEPS = (1.0, 2.0, 2.5, 5.0)
ALTITUDE_STEPS = (4, 12)


def profile_top_ft(ground_ft: float, apogee_amsl_ft: float) -> float:
    """The top of a wind profile (ft AMSL): apogee and :data:`PROFILE_HEADROOM` of the
    flight's height (at least 100 ft) above it."""
    return apogee_amsl_ft + PROFILE_HEADROOM * max(apogee_amsl_ft - ground_ft, 100.0)


def altitude_axis(ground_ft: float, apogee_amsl_ft: float) -> tuple[float, float, float]:
    """A native chart's altitude axis for a flight (ft AMSL): (bottom, top, tick step), the
    bottom the ground rounded down to a tick, the top :func:`profile_top_ft` rounded up to
    one, the step 1, 2, 2.5 or 5 times a power of ten: of those that give :data:`ALTITUDE_STEPS`
    steps, the one whose axis is shortest (the coarser where two are as short), so the axis
    reads in round heights and holds the flight with little to spare."""
    top = profile_top_ft(ground_ft, apogee_amsl_ft)
    few, most = ALTITUDE_STEPS
    best = None
    for k in range(int(math.floor(math.log10(top - ground_ft))) - 2, int(math.log10(top - ground_ft)) + 2):
        for m in NICE_STEPS:
            step = m * 10.0 ** k
            lo, hi = math.floor(ground_ft / step) * step, math.ceil(top / step) * step
            if few <= round((hi - lo) / step) <= most and (best is None or hi - lo <= best[1] - best[0]):
                best = (lo, hi, step)
    assert best is not None   # consecutive steps differ by at most 2.5 times: some give 4 to 12
    return best


def hex_colour(key: str) -> str:
    """The colour of ``key`` as matplotlib takes it ('#4472C4')."""
    return "#" + COLOURS[key]


def fit_limits(east: np.ndarray, north: np.ndarray, extra=((0.0, 0.0),)) -> tuple[tuple, tuple]:
    """Equal-span axis limits around the data and the extra points, with a 10 % margin,
    rounded to a half power of ten."""
    es = np.concatenate([east, [p[0] for p in extra]])
    ns = np.concatenate([north, [p[1] for p in extra]])
    ce, cn = (es.min() + es.max()) / 2, (ns.min() + ns.max()) / 2
    half = max(es.max() - es.min(), ns.max() - ns.min(), 1.0) / 2 * 1.1
    step = 10 ** math.floor(math.log10(half)) / 2
    half = math.ceil(half / step) * step
    ce, cn = round(ce / step) * step, round(cn / step) * step
    # rounding the centre may take the margin away on one side: widen until every point
    # (a marker at the sub-apogee point too) is inside by 4 % of the half-width
    while max(ce - es.min(), es.max() - ce, cn - ns.min(), ns.max() - cn) > 0.96 * half:
        half += step
    return (ce - half, ce + half), (cn - half, cn + half)


def scatter_limits(east: np.ndarray, north: np.ndarray, extra, halfwidth: float | None) -> tuple[tuple, tuple]:
    """Axis limits of a landing scatter: the user's half-width (m) around the sub-apogee
    point, or, where it is blank, limits fitted to the data and the ``extra`` points."""
    if halfwidth:
        return (-halfwidth, halfwidth), (-halfwidth, halfwidth)
    return fit_limits(east, north, extra)
