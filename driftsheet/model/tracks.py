"""Recorded GPS tracks as flights: the descent to predict and, from the ascent, its winds.

A balloon moves with the air, so its ascent measures the wind profile; its descent under a
parachute after the burst is the landing a drift model should predict. From a track (UTC
seconds, latitude, longitude, altitude AMSL):

* fixes are sorted and those less than :data:`MERGE_S` apart merged into one (several
  receivers report one sonde; a logger writes several fixes a second with jittering
  timestamps); a fix that implies a jump no balloon makes (over :data:`MAX_HORIZONTAL_MS` or
  :data:`MAX_VERTICAL_MS` from both neighbours) is an outlier and dropped;
* a logger records before the launch and long after the landing (:func:`rest_ends`): the
  touchdown is the first fix at rest after the highest (its fixes within
  :data:`REST_HORIZONTAL_M` across and :data:`REST_VERTICAL_M` up or down over the next
  minute, each the median of those within :data:`SMOOTH_S`: a GPS's jitter), the launch the
  last at rest before it; the fixes before and after are named and dropped. The
  touchdown itself lies between the last fix falling and the first at rest: it is put where
  the last minute's rate of fall reaches the ground, never after that first fix at rest.
  A track that does not come to rest (a radiosonde out of reception) lands at its last fix,
  with the ground at its altitude;
* the descent starts where it first falls through ``top_m`` (by default 24,000 ft AMSL, the
  top of an F214: above it neither the F214 nor the density law describe the air), or
  through the highest level the ascent's winds reach where that is lower (said so), and ends
  at the touchdown;
* a parachute descent falls at its equilibrium speed, so its rate times sqrt(rho / rho0) is
  steady; where it spreads by more than :data:`STEADY_SPREAD` (5 to 95 % range over the
  median) the descent is not parachute-like and is refused, as is a gap over
  :data:`MAX_GAP_S` in it;
* the ascent's winds, every :data:`WIND_BIN_FT` of height (or as many as hold
  :data:`MIN_BIN_FIXES` fixes, where the fixes are sparse), are the least-squares velocity of
  the fixes in that layer, written as F214 rows;
* the drag is fitted: for a given mass, the main chute whose mean pass takes exactly the
  observed descent time.

Pure numpy on arrays; the files are read in :mod:`driftsheet.winds.tracks`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .descent import air_density, mean_pass
from ..errors import InputError
from .geo import to_east_north
from .inputs import Inputs
from .stats import quantiles
from .wording import counted, level_pct, pct
from ..units import FT, KNOT

MAX_HORIZONTAL_MS = 150.0   # no balloon or parachute moves faster across the ground (a jet stream is ~100 m/s)
MAX_VERTICAL_MS = 120.0     # nor falls faster, even in the thin air just after a burst
MAX_GAP_S = 120.0           # the longest gap between fixes a descent may have and be used
MERGE_S = 1.0               # fixes closer in time than this are one fix (a logger's several a second)
REST_HORIZONTAL_M = 50.0    # a track at rest: its fixes stay this close across (a GPS's scatter on the ground, weak signal)
REST_VERTICAL_M = 15.0      # and this close up or down (a parachute falls this far in 3-5 s)
REST_S = 60.0               # for at least this long
REST_END_S = 10.0           # a track may end its rest this soon (a descent falls 40 m or more in it)
SMOOTH_S = 5.0              # a fix at rest is judged by the median of the fixes this close in time (GPS jitter)
REST_PLACE_FIXES = 5        # a rest's place is the median of its first REST_END_S where it holds this many fixes
ON_GROUND_M = 5.0           # a fix this close above that median is on the ground (a logger's jitter; 1 s of fall)
BELOW_REST_M = 100.0        # a rest the track falls this far below afterwards is in the air (a stale fix repeated)
STEADY_SPREAD = 0.35        # (p95 - p5) / median of rate x sqrt(rho / rho0) that is still a steady descent
RATE_WINDOW_S = 60.0        # the descent rate is taken over this long
WIND_BIN_FT = 1000.0        # the ascent's winds, one F214 row per this much height
MIN_BIN_FIXES = 3
TOP_FT = 24_000.0           # the default top of the predicted descent, ft AMSL
FLIGHT_MASS_KG = 1.0        # the drift does not depend on the mass once the drag is fitted to the rate
FLIGHT_CD = 1.5


@dataclass(frozen=True)
class Track:
    """Fixes in time order: UTC seconds, latitude and longitude (deg), altitude (m AMSL)."""

    t_s: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    alt_m: np.ndarray
    merged: int = 0       # fixes merged into another of the same second
    outliers: int = 0     # fixes dropped as jumps


def _groups(t_sorted: np.ndarray) -> np.ndarray:
    """Group number of each sorted time: a group starts at a time :data:`MERGE_S` or more
    after its group's first (fixes repeated within a second are one fix)."""
    ids = np.empty(t_sorted.size, np.int64)
    g, start = -1, -math.inf
    for i, x in enumerate(t_sorted.tolist()):
        if x - start >= MERGE_S:
            g, start = g + 1, x
        ids[i] = g
    return ids


def clean_track(t_s, lat, lon, alt_m) -> Track:
    """Sorted, one fix a second (the mean of those reported within it), outliers dropped."""
    t = np.asarray(t_s, float)
    cols = [np.asarray(c, float) for c in (lat, lon, alt_m)]
    if t.size < 3:
        raise InputError("track", f"has {counted(t.size, 'fix', 'fixes')}", "a track of at least a few hundred fixes")
    order = np.argsort(t, kind="stable")
    inv = _groups(t[order])
    count = np.bincount(inv)
    ut = np.bincount(inv, t[order]) / count
    merged = [np.bincount(inv, c[order]) / count for c in cols]
    lat_, lon_, alt_ = merged
    keep = np.ones(ut.size, bool)
    for _ in range(3):   # a jump is far from both neighbours; repeat for runs of bad fixes
        idx = np.flatnonzero(keep)
        if idx.size < 3:
            break
        e, n = to_east_north(lat_[idx[0]], lon_[idx[0]], lat_[idx], lon_[idx])
        dt = np.diff(ut[idx])
        h = np.hypot(np.diff(e), np.diff(n)) / dt
        v = np.abs(np.diff(alt_[idx])) / dt
        bad_step = (h > MAX_HORIZONTAL_MS) | (v > MAX_VERTICAL_MS)
        bad = np.zeros(idx.size, bool)
        bad[1:-1] = bad_step[:-1] & bad_step[1:]
        if not bad.any():
            break
        keep[idx[bad]] = False
    return Track(ut[keep], lat_[keep], lon_[keep], alt_[keep], int(t.size - ut.size), int((~keep).sum()))


def _still(e: np.ndarray, n: np.ndarray, alt: np.ndarray, i: int, lo: int, hi: int) -> bool:
    """Whether fixes ``lo..hi`` all lie within the rest bounds of fix ``i``."""
    return bool(np.hypot(e[lo:hi + 1] - e[i], n[lo:hi + 1] - n[i]).max() <= REST_HORIZONTAL_M
                and np.abs(alt[lo:hi + 1] - alt[i]).max() <= REST_VERTICAL_M)


def _median_filtered(t: np.ndarray, *columns: np.ndarray) -> list[np.ndarray]:
    """Each column as the median of the fixes within :data:`SMOOTH_S` of each fix: a GPS's
    fix-to-fix jitter at rest (metres, white) taken out, a fall or a walk kept (a median
    follows a steady trend). A sparse tracker's fixes, further apart, are their own."""
    lo = np.searchsorted(t, t - SMOOTH_S)
    hi = np.searchsorted(t, t + SMOOTH_S, side="right")
    width = int((hi - lo).max())
    if width == 1:
        return [np.asarray(c, float) for c in columns]
    idx = lo[:, None] + np.arange(width)          # each fix's window, padded past its end (merged fixes: a few)
    inside = idx < hi[:, None]
    idx = np.minimum(idx, t.size - 1)
    return [np.nanmedian(np.where(inside, np.asarray(c, float)[idx], np.nan), axis=1) for c in columns]


def rest_place(track: Track, i: int) -> tuple[float, float, float]:
    """(latitude, longitude, altitude m) of fix ``i`` at rest: the median of the fixes in the
    first :data:`REST_END_S` from it where a logger gives :data:`REST_PLACE_FIXES` or more
    there (its scatter at rest); a sparse tracker's fix as it is."""
    end = int(np.searchsorted(track.t_s, track.t_s[i] + REST_END_S, side="right"))
    cols = (track.lat, track.lon, track.alt_m)
    if end - i < REST_PLACE_FIXES:
        return tuple(float(c[i]) for c in cols)                                    # type: ignore[return-value]
    return tuple(float(np.median(c[i:end])) for c in cols)                         # type: ignore[return-value]


def rest_ends(track: Track) -> tuple[int, int, bool]:
    """(launch, touchdown, moved): the index of the last fix at rest before the track's highest fix
    and of the first at rest after it. A fix is at rest where the fixes over the minute
    before it (the launch) or after it (the touchdown; to the last fix, if the track ends at
    least :data:`REST_END_S` into its rest) all lie within :data:`REST_HORIZONTAL_M` across and
    :data:`REST_VERTICAL_M` up or down of it, each fix taken as the median of those within
    :data:`SMOOTH_S` of it (a GPS's jitter at rest). A rest the track later falls more than
    :data:`BELOW_REST_M` below (or, before the launch, rose from) is a tracker repeating a stale
    fix in the air, not the ground. Where there is no such rest, the track's first and last
    fix. What follows the touchdown (an hour on the ground, a walk to the car) is not descent;
    ``moved`` says the track leaves its rest after it."""
    t = track.t_s
    e, n = to_east_north(track.lat[0], track.lon[0], track.lat, track.lon)
    e, n, alt = _median_filtered(t, e, n, track.alt_m)
    last = t.size - 1
    top = int(np.argmax(track.alt_m))
    ahead = np.minimum(np.searchsorted(t, t + REST_S), last)      # the first fix a minute on (or the last)
    behind = np.maximum(np.searchsorted(t, t - REST_S, side="right") - 1, 0)   # the last a minute before
    lowest_after = np.minimum.accumulate(alt[::-1])[::-1]
    lowest_before = np.minimum.accumulate(alt)
    # a fix can be at rest only where it is as near the fix a minute on (or before): the few to look at
    near_ahead = (np.abs(alt[ahead] - alt) <= REST_VERTICAL_M) & (np.hypot(e[ahead] - e, n[ahead] - n) <= REST_HORIZONTAL_M)
    near_behind = (np.abs(alt[behind] - alt) <= REST_VERTICAL_M) & (np.hypot(e[behind] - e, n[behind] - n) <= REST_HORIZONTAL_M)
    down = last
    for i in np.flatnonzero(near_ahead[top:last]).tolist():
        i += top
        if t[last] - t[i] < REST_END_S:
            break
        if (_still(e, n, alt, i, i, int(ahead[i])) and lowest_after[i] >= alt[i] - BELOW_REST_M
                and (t[ahead[i]] - t[i] >= REST_S or ahead[i] == last)):
            ground = rest_place(track, i)[2]   # judged on the medians, which round the corner: the first fix on it
            down = next((j for j in range(i, int(ahead[i]) + 1) if track.alt_m[j] <= ground + ON_GROUND_M), i)
            break
    up = 0
    for i in np.flatnonzero(near_behind[1:top])[::-1].tolist():
        i += 1
        if t[i] - t[0] < REST_S:
            break
        if _still(e, n, alt, i, int(behind[i]), i) and lowest_before[i] >= alt[i] - BELOW_REST_M:
            up = i
            break
    moved = down < last and not _still(e, n, alt, down, down, last)
    return up, down, moved


@dataclass(frozen=True)
class RecordedFlight:
    """A recorded descent ready to fly: its inputs, the observed landing and how it was read."""

    name: str
    record: dict                 # the Flights sheet's columns
    f214: list[list]             # its F214 rows from the ascent [alt kft, from deg, 0, kt]
    descent_s: float
    top_time_s: float
    steadiness: tuple[float, float, float]   # rate x sqrt(rho/rho0) at 5, 50, 95 %, m/s
    drift_m: float               # from the top of the descent to the landing, over the ground
    notes: list[str] = field(default_factory=list)


def _rates(t: np.ndarray, alt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Descent rate (m/s, positive down) over :data:`RATE_WINDOW_S` from each fix that has a
    fix that long after it, and those fixes' indices."""

    j = np.searchsorted(t, t + RATE_WINDOW_S)
    ok = j < t.size
    i = np.flatnonzero(ok)
    return (alt[i] - alt[j[ok]]) / (t[j[ok]] - t[i]), i


def ascent_winds(track: Track, top_index: int, up_to_m: float, first: int = 0) -> list[list]:
    """F214 rows [alt kft AMSL, heading FROM deg, 0, speed kt] from the ascent's fixes
    ``first..top_index`` below ``up_to_m``, one every :data:`WIND_BIN_FT`: each the
    least-squares velocity of the layer's fixes against time. A layer with fewer than
    :data:`MIN_BIN_FIXES` fixes (or spanning under 10 s) joins the next one up where that one
    is short too (a sparse tracker: deeper layers); next to a full layer or a height without
    a fix it is left out (a reception starting within it, a pad's last fix below it)."""
    sl = slice(first, top_index + 1)
    t, alt = track.t_s[sl], track.alt_m[sl]
    e, n = to_east_north(track.lat[first], track.lon[first], track.lat[sl], track.lon[sl])
    bin_m = WIND_BIN_FT * FT
    def full(m):
        return m.sum() >= MIN_BIN_FIXES and np.ptp(t[m]) >= 10.0
    layers, pending = [], np.zeros(t.size, bool)
    for lo in np.arange(math.floor(alt.min() / bin_m) * bin_m, up_to_m + bin_m, bin_m):
        in_bin = (alt >= lo) & (alt < lo + bin_m)
        if full(in_bin) or not in_bin.any():
            pending = np.zeros(t.size, bool)   # short next to a full layer or an empty one: left out
            if in_bin.any():
                layers.append(in_bin)
            continue
        pending |= in_bin
        if full(pending):
            layers.append(pending)
            pending = np.zeros(t.size, bool)
    rows = []
    for m in layers:
        tt = t[m] - t[m].mean()
        ve = float(tt @ (e[m] - e[m].mean()) / (tt @ tt))
        vn = float(tt @ (n[m] - n[m].mean()) / (tt @ tt))
        mid_ft = float(alt[m].mean()) / FT
        heading = (math.degrees(math.atan2(ve, vn)) + 180.0) % 360.0
        rows.append([round(mid_ft / 1000.0, 3), round(heading, 1), 0, round(math.hypot(ve, vn) / KNOT, 2)])
    return rows


def fit_main_diameter_in(inp: Inputs, descent_s: float) -> float:
    """The main chute diameter (in, at the inputs' Cd and mass) whose mean pass takes
    ``descent_s`` from apogee to the ground."""
    from scipy.optimize import brentq

    def excess(d_in: float) -> float:
        return mean_pass(inp.replace(main_diameter_in=d_in)).descent_time_s - descent_s

    lo, hi = 0.5, 5000.0
    if excess(lo) > 0 or excess(hi) < 0:
        raise InputError("track", f"descends in {descent_s:,.0f} s, which no parachute of the model gives",
                         "a parachute descent (a few m/s near the ground)")
    return float(brentq(excess, lo, hi, xtol=1e-4))


def _clock(t_s: float) -> str:
    import datetime as _dt
    return _dt.datetime.fromtimestamp(t_s, _dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def _minutes(s: float) -> str:
    return f"{s / 60:,.0f} min" if s >= 90 else f"{s:,.0f} s"


def _landed_in_last_gap(t: np.ndarray, alt: np.ndarray) -> bool:
    """Whether a track's last fix, after a gap over :data:`MAX_GAP_S`, is on the ground: it lies
    so little below the fix before that the last minute's rate of fall would have covered it in
    under half the gap (EOSS-312: 57 m in 450 s after falling 5 m/s). One fix cannot show a
    rest, but a parachute cannot fall that slowly: the rest of the gap was on the ground."""
    if t.size < 3 or t[-1] - t[-2] <= MAX_GAP_S:
        return False
    j = int(np.searchsorted(t, t[-2] - RATE_WINDOW_S))
    if t[-2] <= t[j]:
        return False
    rate = (alt[j] - alt[-2]) / (t[-2] - t[j])
    fell = alt[-2] - alt[-1]
    return bool(rate > 0 and 0 <= fell < rate * (t[-1] - t[-2]) / 2)


def recorded_flight(name: str, track: Track, top_ft: float = TOP_FT) -> RecordedFlight:
    """The flight of a cleaned track, or :class:`InputError` naming why it cannot be one."""
    notes = []
    launch, touchdown, moved = rest_ends(track)
    rested = touchdown < track.t_s.size - 1
    after_rest = (track.t_s.size - 1 - touchdown, track.t_s[-1] - track.t_s[touchdown])
    if rested:   # the ground's place: its first seconds at rest, not one fix of a logger's scatter
        lat, lon, alt = (c.copy() for c in (track.lat, track.lon, track.alt_m))
        lat[touchdown], lon[touchdown], alt[touchdown] = rest_place(track, touchdown)
        track = Track(track.t_s, lat, lon, alt, track.merged, track.outliers)
    if launch > 0:
        notes.append(f"the track starts at rest: the {counted(launch, 'fix', 'fixes')} before the launch at "
                     f"{_clock(track.t_s[launch])} ({_minutes(track.t_s[launch] - track.t_s[0])} on the pad) "
                     f"{'is' if launch == 1 else 'are'} dropped")
    sl = slice(launch, touchdown + 1)
    track = Track(track.t_s[sl], track.lat[sl], track.lon[sl], track.alt_m[sl], track.merged, track.outliers)
    top_index = int(np.argmax(track.alt_m))
    top_m = top_ft * FT
    burst_m = float(track.alt_m[top_index])
    reach_m = float(track.alt_m[:top_index + 1].max())    # the ascent's highest fix
    start_m = min(top_m, burst_m, reach_m)
    if start_m < top_m:
        notes.append(f"the track tops out at {start_m:,.0f} m ({start_m / FT:,.0f} ft AMSL), under the "
                     f"{top_m:,.0f} m ({top_ft:,.0f} ft) of --top-ft: the descent starts at the highest level its "
                     f"ascent's winds and its descent share")
    after = np.arange(top_index, track.t_s.size)
    start = int(after[np.argmax(track.alt_m[after] <= start_m)])
    f214 = ascent_winds(track, top_index, float(track.alt_m[start]) + WIND_BIN_FT * FT)
    if not f214:
        raise InputError("track", f"has no ascent winds ({counted(top_index + 1, 'fix', 'fixes')} from the first to the "
                         f"highest, too few to give one layer's wind)",
                         "a track with its ascent (a balloon or radiosonde flight)")
    t, alt = track.t_s[start:], track.alt_m[start:]
    if t.size < 10:
        raise InputError("track", "has almost no fixes on the descent", "a track that follows the descent down")
    landed_in_gap = not rested and _landed_in_last_gap(t, alt)
    rested = rested or landed_in_gap
    falling = slice(0, t.size - 1 if rested else t.size)   # the fix at rest is not falling
    gaps = np.diff(t[falling])
    if gaps.size and gaps.max() > MAX_GAP_S:
        k = int(np.argmax(gaps))
        raise InputError("track", f"has a gap of {gaps[k]:,.0f} s in its descent at {alt[k]:,.0f} m AMSL, "
                         f"{alt[k] - alt[-1]:,.0f} m above where it lands"
                         + (" (at its last fix, which is not shown at rest)" if k == gaps.size - 1 and not rested
                            else ""),
                         f"fixes at most {MAX_GAP_S:.0f} s apart (the descent is not guessed across a gap)")
    ground_m = float(alt[-1])
    base = Inputs.from_dict(dict(
        f214_input=[[0, 0, 0, 0]], apogee_ft=(float(alt[0]) - ground_m) / FT, main_ft=(float(alt[0]) - ground_m) / FT,
        mass_kg=FLIGHT_MASS_KG, body_diameter_in=0.1, body_length_in=0.1, fin_area_sqin=0.0, drogue_diameter_in=0.0,
        drogue_cd=FLIGHT_CD, main_diameter_in=36.0, main_cd=FLIGHT_CD, launch_alt_ft=ground_m / FT))
    rate, i = _rates(t[falling], alt[falling])
    if rate.size == 0:
        raise InputError("track", f"descends for only {t[-1] - t[0]:,.0f} s", "a descent of a minute or more")
    eq = rate * np.sqrt(air_density(base, alt[i] / FT) / base.density0)
    p5, p50, p95 = (float(x) for x in quantiles(eq, [0.05, 0.5, 0.95]))
    if not p50 > 0 or (p95 - p5) / p50 > STEADY_SPREAD:
        raise InputError("track", f"is not a steady parachute descent: its rate × √(ρ/ρ0) runs from {p5:.1f} to "
                         f"{p95:.1f} m/s (5 to 95 %), a spread of {pct((p95 - p5) / p50, 0)} of its median",
                         f"a spread under {level_pct(STEADY_SPREAD)} (a parachute at its equilibrium speed)")
    touchdown_s = float(t[-1])
    if rested:
        fell = float(alt[-2] - ground_m)
        touchdown_s = min(touchdown_s, float(t[-2]) + fell / rate[-1]) if rate[-1] > 0 else touchdown_s
        if t[-1] - t[-2] > MAX_GAP_S and touchdown_s - t[-2] > RATE_WINDOW_S:
            raise InputError("track", f"lands in a gap of {t[-1] - t[-2]:,.0f} s: its last fix falling is {fell:,.0f} m "
                             f"above the ground it comes to rest on, more than a minute's fall at its last rate of "
                             f"{rate[-1]:.1f} m/s", "a track that follows the descent to the last minute above the "
                             "ground (the touchdown is not guessed across a gap)")
        notes.append(f"the track comes to rest at {ground_m:,.0f} m AMSL, its first fix at rest at {_clock(t[-1])}; "
                     + (f"that last fix comes {t[-1] - t[-2]:,.0f} s after the one before and only {fell:,.0f} m "
                        f"below it, where the fall would have taken {fell / rate[-1]:,.0f} s: it is on the ground"
                        if landed_in_gap else
                        f"the {counted(after_rest[0], 'fix', 'fixes')} after it ({_minutes(after_rest[1])}"
                        f"{': at rest, then moving' if moved else ' at rest'}) "
                        f"{'is' if after_rest[0] == 1 else 'are'} dropped")
                     + (f"; the touchdown is taken at {_clock(touchdown_s)}, where the last minute's fall of "
                        f"{rate[-1]:.1f} m/s reaches the ground from the last fix falling ({_clock(t[-2])}, "
                        f"{fell:,.0f} m up)" if t[-1] - touchdown_s >= 1.0 else ""))
    descent_s = touchdown_s - float(t[0])
    diameter = fit_main_diameter_in(base, descent_s)
    lowest_ft = f214[0][0] * 1000.0
    if lowest_ft - ground_m / FT > 2 * WIND_BIN_FT:
        notes.append(f"the ascent's winds start at {lowest_ft:,.0f} ft AMSL, {lowest_ft - ground_m / FT:,.0f} ft above "
                     f"the landing's ground: the lowest wind is held below it (reception started late)")
    record = dict(flight=name, apogee_ft=base.apogee_ft, main_ft=base.apogee_ft,
                  mass_kg=FLIGHT_MASS_KG, body_diameter_in=0.1, body_length_in=0.1, fin_area_sqin=0.0,
                  drogue_diameter_in=0.0, drogue_cd=FLIGHT_CD, main_diameter_in=diameter, main_cd=FLIGHT_CD,
                  launch_alt_ft=base.launch_alt_ft, apogee_offset_m=0.0, apogee_offset_bearing_deg=0.0,
                  launch_lat_deg=float(track.lat[start]), launch_lon_deg=float(track.lon[start]),
                  forecast_age_h=round((t[0] - track.t_s[0]) / 3600.0, 3),
                  landed_lat_deg=float(track.lat[-1]), landed_lon_deg=float(track.lon[-1]))
    e, n = to_east_north(track.lat[start], track.lon[start], track.lat[-1:], track.lon[-1:])
    return RecordedFlight(name, record, f214, descent_s, float(t[0]), (p5, p50, p95), float(np.hypot(e[0], n[0])),
                          notes)
