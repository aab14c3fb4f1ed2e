"""Which way, and how far, to tilt the rod (docs/MODEL.md "Which way to tilt the rod").

Rod tilts from vertical up to the safety code's maximum (``tilt_max_deg``) and bearings all round
are flown: first every one's mean ascent, in one vectorised batch (each pass off its own rod), and
its mean-pass descent from that apogee, which gives where its landings' mean falls; then the
tilts whose mean lands furthest inside the range, and the vertical rod, are run in full (every
pass, the book's error model, the book's seed: common random numbers, so that they differ by the
tilt alone), and the one with the lowest upper bound of P(outside) (then P itself, then the
smallest tilt, then the mean landing deepest inside the range) is the best.
The tilt whose mean pass lands nearest the range's centre is found from the first stage.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..units import FT
from .ascent import Rod, fly
from .ascent_response import ProfileWinds
from .ascent_source import AscentSource, ascent_data, atmosphere_of
from .descent import mean_pass
from .inputs import Inputs
from .wind import WindProfile

if TYPE_CHECKING:
    from .decision import ModelRisk

#: The search's grid: tilts in this many equal steps from vertical to the maximum, bearings every
#: so many degrees; then this many of the best are run in full.
TILT_STEPS, BEARING_STEP_DEG, FULL_RUNS = 8, 15.0, 6


@dataclass
class TiltTrial:
    """One rod: its tilt (° from vertical) and the bearing its top leans toward (° true); its
    apogee (ft above the site, m east and north of the pad); its mean-pass landing (m from the
    pad) and how far inside the range that lies (m, negative outside); where run in full, its
    P(outside) with the 95 % interval and verdict of the book's error model."""

    tilt_deg: float
    bearing_deg: float
    apogee_ft: float
    apogee_east_m: float
    apogee_north_m: float
    land_east_m: float
    land_north_m: float
    margin_m: float
    centre_miss_m: float
    p: float | None = None
    ci_low: float | None = None
    ci_high: float | None = None
    verdict: str | None = None
    points: int | None = None

    @property
    def run(self) -> bool:
        return self.p is not None

    def words(self) -> str:
        return "vertical" if self.tilt_deg == 0 else f"{self.tilt_deg:g}° toward {self.bearing_deg:03.0f}°"

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("tilt_deg", "bearing_deg", "apogee_ft", "apogee_east_m", "apogee_north_m",
                                              "land_east_m", "land_north_m", "margin_m", "centre_miss_m", "p",
                                              "ci_low", "ci_high", "verdict", "points")}


@dataclass
class TiltSearch:
    """The search's answer: the vertical rod, the best tilt for P(outside), the tilt that centres
    the landings' mean, and every rod tried."""

    max_deg: float
    vertical: TiltTrial
    best: TiltTrial
    centred: TiltTrial
    trials: list[TiltTrial] = field(default_factory=list)
    model: str = ""

    def to_dict(self) -> dict:
        return dict(max_deg=self.max_deg, model=self.model, vertical=self.vertical.to_dict(),
                    best=self.best.to_dict(), centred=self.centred.to_dict(),
                    trials=[t.to_dict() for t in self.trials])


@dataclass(frozen=True)
class TiltAnswer:
    """What a book's Tilt sheet found, as a run's report gives it: the best rod and the vertical
    one (each with its P(outside)); ``stale`` says why it is not of this run's inputs ("" where
    it is)."""

    best: TiltTrial | None
    vertical: TiltTrial | None
    stale: str = ""

    def to_dict(self) -> dict:
        return dict(best=self.best.to_dict() if self.best else None,
                    vertical=self.vertical.to_dict() if self.vertical else None, stale=self.stale or None)


def candidates(max_deg: float) -> list[tuple[float, float]]:
    """(tilt, bearing) of every rod tried: vertical, then each tilt up to the maximum at every bearing."""
    out = [(0.0, 0.0)]
    if max_deg <= 0:
        return out
    for k in range(1, TILT_STEPS + 1):
        tilt = max_deg * k / TILT_STEPS
        out += [(tilt, b) for b in np.arange(0.0, 360.0, BEARING_STEP_DEG)]
    return out


def range_centre(boundary) -> tuple[float, float]:
    """The range's centre (m from the pad): the circle's, or the polygon's centroid of area."""
    if boundary.kind != "polygon":
        return 0.0, 0.0
    x, y = boundary.polygon_m[:, 0], boundary.polygon_m[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = cross.sum() / 2.0
    if abs(area) < 1e-9:
        return float(x.mean()), float(y.mean())
    return float(((x + np.roll(x, -1)) * cross).sum() / (6 * area)), float(((y + np.roll(y, -1)) * cross).sum() / (6 * area))


def mean_trials(inp: Inputs, source: AscentSource, wind: WindProfile, boundary, rods: list[tuple[float, float]]):
    """Every rod's mean ascent (one batch) and mean-pass descent: where its landings' mean falls."""
    data = ascent_data(source, inp)
    ap = fly(data, [Rod(inp.rod_length_m, t, b) for t, b in rods], atmosphere_of(inp),
             ProfileWinds([wind], inp.launch_alt_ft), len(rods))
    cx, cy = range_centre(boundary)
    out = []
    for i, (t, b) in enumerate(rods):
        z_ft = float(ap.altitude_m[i]) / FT
        flown = inp.replace(apogee_ft=z_ft, main_ft=z_ft if inp.motor_ejection else inp.main_ft)
        prof = mean_pass(flown, wind)
        e = float(ap.east_m[i]) + prof.landing_east_m
        n = float(ap.north_m[i]) + prof.landing_north_m
        margin = float(boundary.clearance(np.array([e]), np.array([n]))[0]) if boundary.kind != "none" else math.nan
        out.append(TiltTrial(t, b, z_ft, float(ap.east_m[i]), float(ap.north_m[i]), e, n, margin,
                             math.hypot(e - cx, n - cy)))
    return out


def search(inp: Inputs, source: AscentSource, wind: WindProfile, boundary,
           run: Callable[[Inputs], ModelRisk]) -> TiltSearch:

    """The tilt search. ``run(inputs)`` runs the model in full (every pass) and returns its
    P(outside) risk under the book's error model (``p``, ``ci_low``, ``ci_high``, ``verdict``,
    ``points``), the ascent on."""
    trials = mean_trials(inp, source, wind, boundary, candidates(inp.tilt_max_deg))
    vertical = trials[0]
    centred = min(trials, key=lambda t: (t.centre_miss_m, t.tilt_deg))
    order = sorted(trials[1:], key=lambda t: (-t.margin_m, t.tilt_deg))
    for t in [vertical] + order[:FULL_RUNS] + ([centred] if centred not in order[:FULL_RUNS] else []):
        if not t.run:
            r = run(inp.replace(rod_tilt_deg=t.tilt_deg, rod_bearing_deg=t.bearing_deg))
            t.p, t.ci_low, t.ci_high, t.verdict, t.points = r.p, r.ci_low, r.ci_high, r.verdict, r.points
    ran = [t for t in trials if t.run]
    best = min(ran, key=lambda t: (t.ci_high, t.p, t.tilt_deg, -t.margin_m))   # a tie: the deepest mean landing
    return TiltSearch(inp.tilt_max_deg, vertical, best, centred, trials)
