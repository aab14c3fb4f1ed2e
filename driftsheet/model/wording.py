"""How a probability (and a position) is written in driftsheet's words: one style for the
console, the Results area's texts, the sheets and the pages.

A per cent to two decimals with a space before the sign ("15.57 %", as in "95 % interval"):
a typed 0.04 % shows as typed, not as 0.0 %. A threshold, or the level of an ellipse or a
radius, is written in its fewest digits ("1 %", "99.7 %").
Excel's own number format ("0.00%") stays on the cells that hold a probability as a number.
"""
from __future__ import annotations

import math


def sentence(text: str) -> str:
    """``text`` as a sentence's start: its first letter capitalised when it is a Latin one. A
    symbol stays as it is: 'σ m: the RMS' must not become 'Σ m' (a sum)."""
    return text[:1].upper() + text[1:] if text[:1].isascii() else text


def pct(p: float, places: int = 2) -> str:
    """The probability ``p`` (0 to 1) as a per cent to ``places`` decimals: 0.1557 -> '15.57 %'."""
    return f"{100 * p:.{places}f} %"


def pct_interval(lo: float, hi: float, places: int = 2) -> str:
    """An interval of probabilities: '14.87 % to 16.29 %'."""
    return f"{pct(lo, places)} to {pct(hi, places)}"


def pct_band(p: float, lo: float, hi: float, places: int = 2) -> str:
    """A probability and its 95 % interval: '15.57 % (14.87 % to 16.29 %)'."""
    return f"{pct(p, places)} ({pct_interval(lo, hi, places)})"


def pct_band_short(p: float, lo: float, hi: float, places: int = 2) -> str:
    """The same in a table's cell, under a heading that says it is the 95 % interval:
    '15.57 % (14.87–16.29 %)'."""
    return f"{pct(p, places)} ({100 * lo:.{places}f}–{pct(hi, places)})"


#: P(outside) is shown to this many decimals of a per cent, and to as many more as it takes
#: (up to the most) for no bound of its interval to read as the threshold it is not.
P_PLACES, P_MOST_PLACES = 2, 4


def band_places(threshold: float, bounds, places: int = P_PLACES, most: int = P_MOST_PLACES) -> int:
    """The decimals of a per cent that show every one of ``bounds`` (probabilities) true
    against ``threshold``: the verdict compares the interval's bounds with it, so a bound of
    0.996 % beside a 1 % threshold reads '0.996 %', never '1.00 %' (which would read as at the
    threshold while the advice says GO)."""
    for b in bounds:   # each bound as it reads beside the threshold (against), the most decimals any takes
        places = max(places, len(against(100.0 * float(b), 100.0 * threshold, places, most).partition(".")[2]))
    return places


def percent_format(places: int) -> str:
    """Excel's number format for a per cent to ``places`` decimals: 2 -> '0.00%'."""
    return "0." + "0" * places + "%" if places else "0%"


def level_pct(p: float) -> str:
    """A threshold or a probability level (0 to 1) in its fewest digits, as typed: 0.01 ->
    '1 %', 0.005 -> '0.5 %', 0.682 -> '68.2 %' (the 68.2 % ellipse)."""
    return f"{100 * p:g} %"


def latlon_words(lat_deg: float, lon_deg: float) -> str:
    """A WGS84 position as a reader takes it down: "52.99623° N, 1.00402° W" (five decimals,
    about a metre)."""
    return (f"{abs(lat_deg):.5f}° {'N' if lat_deg >= 0 else 'S'}, "
            f"{abs(lon_deg):.5f}° {'E' if lon_deg >= 0 else 'W'}")


def counted(n: int, noun: str, plural: str | None = None) -> str:
    """A count and its noun, in the singular only for one: '1 hour', '6 hours', '12,000 levels'
    (``plural`` where adding an s would not do: 'flight'/'flights' is the default rule)."""
    return f"{n:,} {noun if n == 1 else (plural or noun + 's')}"


def were(n: int) -> str:
    """The verb for a count of ``n`` things: '1 level was', '3 levels were'."""
    return "was" if n == 1 else "were"


def passes_words(points: int | str, flown: list[int] | tuple[int, ...] = ()) -> str:
    """A run's passes as set: '20,000 passes', or 'auto passes (as many as the tolerances need)',
    with the passes ``flown`` under auto where several runs flew their own: '10,240 to 11,776 flown'."""
    if isinstance(points, int):
        return f"{points:,} passes"
    done = ""
    if flown:
        lo, hi = min(flown), max(flown)
        done = f": {lo:,} flown" if lo == hi else f": {lo:,} to {hi:,} flown"
    return f"{points} passes (as many as the tolerances need{done})"


def against(value: float, limit: float, places: int = 1, most: int = 6, grouped: bool = False) -> str:
    """``value`` to ``places`` decimals, or to as many more (up to ``most``) as it takes to
    differ from ``limit`` when they differ: 20.02 mph beside a 20 mph limit is '20.02', not
    '20.0', which would read as at the limit while the advice says over it. ``grouped``: with
    thousands separators (4,780 J)."""
    for d in range(places, most + 1):
        text = f"{value:,.{d}f}" if grouped else f"{value:.{d}f}"
        if _same(value, limit) or not _same(float(text.replace(",", "")), limit):
            return text
    return text


def _same(a: float, b: float) -> bool:
    """Equal but for float rounding: 100 × 0.003 is 0.30000000000000004, and is 0.3 % typed."""
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)
