"""Recorded GPS tracks as flights: the descent to predict and, from the ascent, its winds.

A balloon moves with the air, so its ascent measures the wind profile; its descent under a
parachute after the burst is the landing a drift model should predict. From a track (UTC
seconds, latitude, longitude, altitude AMSL):

* fixes are sorted and those of the same second merged (several receivers report one
  sonde); a fix that implies a jump no balloon makes (over :data:`MAX_HORIZONTAL_MS` or
  :data:`MAX_VERTICAL_MS` from both neighbours) is an outlier and dropped;
* the descent starts where it first falls through ``top_m`` (by default 24,000 ft AMSL, the
  top of an F214: above it neither the F214 nor the density law describe the air) and ends
  at the last fix, taken as the landing with the ground at its altitude;
* a parachute descent falls at its equilibrium speed, so its rate times sqrt(rho / rho0) is
  steady; where it spreads by more than :data:`STEADY_SPREAD` (5 to 95 % range over the
  median) the descent is not parachute-like and is refused, as is a gap over
  :data:`MAX_GAP_S` in it;
* the ascent's winds, every :data:`WIND_BIN_FT` of height, are the least-squares velocity of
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


def clean_track(t_s, lat, lon, alt_m) -> Track:
    """Sorted, one fix a second (the mean of those reported for it), outliers dropped."""
    t = np.asarray(t_s, float)
    cols = [np.asarray(c, float) for c in (lat, lon, alt_m)]
    if t.size < 3:
        raise InputError("track", f"has {counted(t.size, 'fix', 'fixes')}", "a track of at least a few hundred fixes")
    ut, inv = np.unique(t, return_inverse=True)
    count = np.bincount(inv)
    merged = [np.bincount(inv, c) / count for c in cols]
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


def _rates(t: np.ndarray, alt: np.ndarray) -> np.ndarray:
    """Descent rate (m/s, positive down) over :data:`RATE_WINDOW_S` from each fix."""
    j = np.searchsorted(t, t + RATE_WINDOW_S)
    ok = j < t.size
    i = np.flatnonzero(ok)
    return (alt[i] - alt[j[ok]]) / (t[j[ok]] - t[i]), i


def ascent_winds(track: Track, top_index: int, up_to_m: float) -> list[list]:
    """F214 rows [alt kft AMSL, heading FROM deg, 0, speed kt] from the ascent's fixes below
    ``up_to_m``, one every :data:`WIND_BIN_FT`: each the least-squares velocity of the layer's
    fixes against time."""
    t, alt = track.t_s[:top_index + 1], track.alt_m[:top_index + 1]
    e, n = to_east_north(track.lat[0], track.lon[0], track.lat[:top_index + 1], track.lon[:top_index + 1])
    bin_m = WIND_BIN_FT * FT
    rows = []
    for lo in np.arange(math.floor(alt.min() / bin_m) * bin_m, up_to_m + bin_m, bin_m):
        m = (alt >= lo) & (alt < lo + bin_m)
        if m.sum() < MIN_BIN_FIXES or np.ptp(t[m]) < 10.0:
            continue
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


def recorded_flight(name: str, track: Track, top_ft: float = TOP_FT) -> RecordedFlight:
    """The flight of a cleaned track, or :class:`InputError` naming why it cannot be one."""
    top_index = int(np.argmax(track.alt_m))
    top_m = top_ft * FT
    if track.alt_m[top_index] < top_m:
        raise InputError("track", f"tops out at {track.alt_m[top_index]:,.0f} m, under the {top_m:,.0f} m "
                         f"({top_ft:,.0f} ft) where the predicted descent starts", "a lower --top-ft")
    after = np.arange(top_index, track.t_s.size)
    start = int(after[np.argmax(track.alt_m[after] <= top_m)])
    t, alt = track.t_s[start:], track.alt_m[start:]
    if t.size < 10:
        raise InputError("track", "has almost no fixes on the descent", "a track that follows the descent down")
    gaps = np.diff(t)
    if gaps.max() > MAX_GAP_S:
        k = int(np.argmax(gaps))
        raise InputError("track", f"has a gap of {gaps[k]:,.0f} s in its descent at {alt[k]:,.0f} m AMSL",
                         f"fixes at most {MAX_GAP_S:.0f} s apart (the descent is not guessed across a gap)")
    ground_m = float(alt[-1])
    base = Inputs.from_dict(dict(
        f214_input=[[0, 0, 0, 0]], apogee_ft=(float(alt[0]) - ground_m) / FT, main_ft=(float(alt[0]) - ground_m) / FT,
        mass_kg=FLIGHT_MASS_KG, body_diameter_in=0.1, body_length_in=0.1, fin_area_sqin=0.0, drogue_diameter_in=0.0,
        drogue_cd=FLIGHT_CD, main_diameter_in=36.0, main_cd=FLIGHT_CD, launch_alt_ft=ground_m / FT))
    rate, i = _rates(t, alt)
    eq = rate * np.sqrt(air_density(base, alt[i] / FT) / base.density0)
    p5, p50, p95 = (float(x) for x in quantiles(eq, [0.05, 0.5, 0.95]))
    if not p50 > 0 or (p95 - p5) / p50 > STEADY_SPREAD:
        raise InputError("track", f"is not a steady parachute descent: its rate × √(ρ/ρ0) runs from {p5:.1f} to "
                         f"{p95:.1f} m/s (5 to 95 %), a spread of {pct((p95 - p5) / p50, 0)} of its median",
                         f"a spread under {level_pct(STEADY_SPREAD)} (a parachute at its equilibrium speed)")
    descent_s = float(t[-1] - t[0])
    diameter = fit_main_diameter_in(base, descent_s)
    f214 = ascent_winds(track, top_index, float(alt[0]) + WIND_BIN_FT * FT)
    notes = []
    if not f214 or f214[-1][0] * 1000.0 * FT < alt[0] - WIND_BIN_FT * FT:
        raise InputError("track", "has no ascent winds up to the top of the descent",
                         "a track with its ascent (a balloon or radiosonde flight)")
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
