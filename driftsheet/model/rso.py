"""For the Range Safety Officer: the launch-site frame, the range boundary, the probability
of landing outside it, containment radii and landing energy.

The paper reports landings around the sub-apogee point. An RSO decides about the pad and
the range boundary, so here every landing is moved into the pad's frame by the apogee's
offset from the pad (weathercocking and ascent drift), and counted inside or outside the
boundary. The share outside gets a 95 % Wilson score interval, and the go/no-go line is
advice about this model, never a guarantee about the flight.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .inputs import Inputs
from .stats import Z95, ScatterStats, quantiles, range_bearing, summarize
from .wording import against, band_places, level_pct, pct, pct_interval

CONTAINMENT = (0.5, 0.95, 0.99, 0.997)


def apogee_offset_en(inp: Inputs) -> tuple[float, float]:
    """East and north (m) of the sub-apogee point from the pad."""
    b = math.radians(inp.apogee_offset_bearing_deg)
    return inp.apogee_offset_m * math.sin(b), inp.apogee_offset_m * math.cos(b)


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion k/n (two-sided, level set by z)."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else min(1.0, centre + half))


def proportion_interval(p: float, n: float, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a proportion ``p`` seen in ``n`` draws (n need not be
    whole: an effective number of independent draws)."""
    if n <= 0:
        return 0.0, 1.0
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(max(p * (1 - p), 0.0) / n + z * z / (4 * n * n)) / denom
    return (0.0 if p <= 0 else max(0.0, centre - half)), (1.0 if p >= 1 else min(1.0, centre + half))


def outside_share(outside: np.ndarray, picks: np.ndarray | None = None, members: int = 0,
                  seed: int = 0) -> tuple[float, float, float]:
    """P(outside) and its 95 % interval from which passes landed outside: the Wilson interval
    of independent passes, or where the passes' deep part is the fit of an ensemble of
    ``members`` (``picks``: their standard deep draws) the interval that also holds the members'
    own sampling uncertainty (:func:`.ensemble_fit.ensemble_interval`). One rule for a run, a
    moved pad and the limits' sweep."""
    k, n = int(np.count_nonzero(outside)), int(np.size(outside))
    if picks is not None:
        from .ensemble_fit import ensemble_interval
        return ensemble_interval(outside, picks, members, seed, wilson_interval(k, n))
    return (k / n, *wilson_interval(k, n))


def inside_polygon(x: np.ndarray, y: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd test of points (x, y) against a polygon (vertices as rows of x, y)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    inside = np.zeros(x.shape, dtype=bool)
    xs, ys = poly[:, 0], poly[:, 1]
    for i in range(len(poly)):
        x0, y0, x1, y1 = xs[i - 1], ys[i - 1], xs[i], ys[i]
        if y0 == y1:
            continue
        crosses = (y0 > y) != (y1 > y)
        x_at = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (x < x_at)
    return inside


@dataclass(frozen=True)
class Boundary:
    """The range boundary in the pad frame: a circle of ``radius_m`` or a polygon (m)."""

    kind: str                      # "radius", "polygon" or "none"
    radius_m: float | None = None
    polygon_m: np.ndarray | None = None   # vertices, east and north metres from the pad

    @property
    def circle_m(self) -> float:
        """The radius (m) of a boundary of kind "radius"."""
        if self.radius_m is None:
            raise ValueError(f"a boundary of kind {self.kind!r} has no radius")
        return self.radius_m

    @property
    def vertices_m(self) -> np.ndarray:
        """The vertices (m east and north of the pad, one a row) of a boundary of kind "polygon"."""
        if self.polygon_m is None:
            raise ValueError(f"a boundary of kind {self.kind!r} has no polygon")
        return self.polygon_m

    def inside(self, east: np.ndarray, north: np.ndarray) -> np.ndarray:
        if self.kind == "radius":   # squares, not np.hypot: a tenth of the time, and the limits' sweep's own test
            east, north = np.asarray(east, dtype=float), np.asarray(north, dtype=float)
            return east * east + north * north <= self.circle_m * self.circle_m
        if self.kind == "polygon":
            return inside_polygon(east, north, self.vertices_m)
        return np.ones(np.shape(east), dtype=bool)

    def holds(self, east: np.ndarray, north: np.ndarray, tol_m: float = 1e-6) -> np.ndarray:
        """Inside, or on the edge (within ``tol_m``): a vertex or an edge of an area belongs to
        it, as :meth:`inside` (an even-odd test) cannot promise of a point exactly on it."""
        if self.kind == "none":
            return np.ones(np.shape(east), dtype=bool)
        return self.clearance(east, north) >= -tol_m

    def bounds(self) -> tuple[float, float, float, float]:
        """The east and north (m) the boundary spans: (east low, north low, east high, north high)."""
        if self.kind == "radius":
            return -self.circle_m, -self.circle_m, self.circle_m, self.circle_m
        if self.kind == "polygon":
            (e0, n0), (e1, n1) = self.vertices_m.min(axis=0), self.vertices_m.max(axis=0)
            return float(e0), float(n0), float(e1), float(n1)
        return -math.inf, -math.inf, math.inf, math.inf

    def clearance(self, east: np.ndarray, north: np.ndarray) -> np.ndarray:
        """The signed distance (m) from each point to the boundary: positive inside, negative
        outside (a circle: its radius less the distance from the pad; a polygon: the distance
        to its nearest edge). Without a boundary, +inf."""
        east, north = np.asarray(east, dtype=float), np.asarray(north, dtype=float)
        if self.kind == "radius":
            return self.circle_m - np.hypot(east, north)
        if self.kind != "polygon":
            return np.full(np.shape(east), np.inf)
        a = self.vertices_m
        b = np.roll(a, -1, axis=0)
        d = b - a                                                    # each edge, from a to b
        px, py = east[..., None] - a[:, 0], north[..., None] - a[:, 1]
        t = np.clip((px * d[:, 0] + py * d[:, 1]) / np.maximum((d ** 2).sum(axis=1), 1e-300), 0.0, 1.0)
        dist = np.hypot(px - t * d[:, 0], py - t * d[:, 1]).min(axis=-1)
        return np.where(self.inside(east, north), dist, -dist)

    def outline(self, n: int = 181) -> tuple[np.ndarray, np.ndarray]:
        """East and north (m from the pad) round the boundary, closed."""
        if self.kind == "radius":
            t = np.linspace(0, 2 * math.pi, n)
            return self.circle_m * np.sin(t), self.circle_m * np.cos(t)
        if self.kind == "polygon":
            p = np.vstack([self.vertices_m, self.vertices_m[:1]])
            return p[:, 0], p[:, 1]
        return np.array([]), np.array([])

    def describe(self) -> str:
        if self.kind == "radius":
            return f"circle of {self.circle_m:,.0f} m radius around the pad"
        if self.kind == "polygon":
            return f"polygon of {len(self.vertices_m)} vertices"
        return "none given"


def pad_outside_note(boundary: Boundary) -> str | None:
    """A warning where the pad stands outside a polygon boundary (a corner's sign, or latitude
    and longitude typed the wrong way round, moves it off the field), with where the polygon
    lies, so the slip shows; else None. A circle is centred on the pad, which it holds."""
    if boundary.kind != "polygon" or bool(boundary.inside(np.array([0.0]), np.array([0.0]))[0]):
        return None
    (e0, n0), (e1, n1) = boundary.vertices_m.min(axis=0), boundary.vertices_m.max(axis=0)
    return (f"The pad lies outside the range boundary polygon (range_polygon), whose corners span {e0:,.0f} to {e1:,.0f} m east and "
            f"{n0:,.0f} to {n1:,.0f} m north of it: check its corners (metres east and north of the pad, or "
            f"latitude and longitude with east positive)")


def boundary_from_inputs(inp: Inputs, to_east_north=None) -> Boundary:
    """The range boundary of ``inp``; lat/lon vertices are converted with ``to_east_north``
    (``driftsheet.geo.to_east_north``)."""
    return region(inp, inp.range_radius_m, inp.range_polygon, to_east_north)


def launch_area_from_inputs(inp: Inputs, to_east_north=None) -> Boundary:
    """The launch area of ``inp`` (where a pad may stand), as :func:`boundary_from_inputs`."""
    return region(inp, inp.launch_area_radius_m, inp.launch_area_polygon, to_east_north)


def region(inp: Inputs, radius_m: float | None, polygon: tuple, to_east_north=None) -> Boundary:
    """A circle of ``radius_m`` round the pad, or the polygon (rows of east/north metres or
    lat/lon, the latter converted with ``to_east_north``), or none."""
    if radius_m is not None:
        return Boundary("radius", radius_m=radius_m)
    if polygon:
        pts = []
        for v in polygon:
            if v[0] is not None:
                pts.append((v[0], v[1]))
            else:
                e, n = to_east_north(inp.launch_lat_deg, inp.launch_lon_deg, v[2], v[3])
                pts.append((float(e[0]), float(n[0])))
        return Boundary("polygon", polygon_m=np.array(pts, dtype=float))
    return Boundary("none")


@dataclass(frozen=True)
class Outside:
    """The share of landings outside the boundary, with its 95 % interval and the advice."""

    outside: int
    points: int
    p: float
    ci_low: float
    ci_high: float
    threshold: float
    verdict: str       # "go", "no-go" or "undecided"
    advice: str

    def to_dict(self) -> dict:
        return dict(p=self.p, ci_low=self.ci_low, ci_high=self.ci_high, outside=self.outside, points=self.points,
                    threshold=self.threshold, verdict=self.verdict, advice=self.advice)


def verdict_of(lo: float, hi: float, threshold: float) -> str:
    """GO where the whole 95 % interval of P(outside) is below the threshold, NO-GO where it
    is all above, undecided where it holds the threshold."""
    return "go" if hi < threshold else "no-go" if lo > threshold else "undecided"


#: The one wording of what the advice is, wherever it is printed.
TAIL = ("This is advice from a model about its own scatter (its forecast error calibrated on recorded balloon "
        "descents), not a guarantee about the flight: the RSO decides.")


def advise(k: int, n: int, threshold: float, interval: tuple[float, float] | None = None) -> Outside:
    """P(outside) with its Wilson interval (or ``interval``, where the passes are not
    independent draws), and the go/no-go line worded as advice."""
    p = k / n
    lo, hi = interval if interval is not None else wilson_interval(k, n)
    tail = TAIL
    places = band_places(threshold, (lo, hi))
    band = f"{pct(p, places)} of landings fall outside the range (95 % interval {pct_interval(lo, hi, places)})"
    verdict = verdict_of(lo, hi, threshold)
    if verdict == "go":
        text = f"Advice: GO is supported. {band}, below the {level_pct(threshold)} threshold. {tail}"
    elif verdict == "no-go":
        text = f"Advice: NO-GO. {band}, above the {level_pct(threshold)} threshold. {tail}"
    else:
        text = (f"Advice: undecided. {band}; the interval includes the {level_pct(threshold)} threshold. Run more points "
                f"(now {n:,}) or treat it as NO-GO. {tail}")
    return Outside(k, n, p, lo, hi, threshold, verdict, text)


def containment_radii(east: np.ndarray, north: np.ndarray, probs=CONTAINMENT) -> dict[float, float]:
    """Radius (m) around the pad that holds each share of the landings."""
    return dict(zip(probs, quantiles(np.hypot(east, north), probs).tolist()))


#: The share of the landings inside the circle round the pad that people keep outside of
#: while a rocket above the energy threshold descends.
KEEP_CLEAR_LEVEL = 0.997


@dataclass(frozen=True)
class LandingEnergy:
    """The mean-pass landing energy ½ m v² (J) against the threshold (J)."""

    mean_pass_j: float
    threshold_j: float

    NOTE = ("every pass lands at the mean-pass velocity: the model varies the wind, not the descent rate, so the "
            "energy has no spread between passes")

    @property
    def above(self) -> bool:
        return self.mean_pass_j > self.threshold_j

    @property
    def text(self) -> str:
        """The energy in J, to the digits that tell it from the threshold (20.4 J beside 20 J
        reads '20.4', not '20', which would read as at the threshold while it is above)."""
        return against(self.mean_pass_j, self.threshold_j, places=0, grouped=True)

    @property
    def side(self) -> str:
        """'ABOVE', 'at' or 'below' the threshold."""
        return "ABOVE" if self.above else "at" if self.mean_pass_j == self.threshold_j else "below"

    @property
    def verdict(self) -> str:
        return f"{self.text} J at touchdown, {self.side} the {self.threshold_j:g} J threshold"

    def keep_clear(self, radius_m: float) -> str:
        """What a flier can act on: the energy beside the radius round the pad to keep people
        outside while it descends (:attr:`RsoResult.keep_clear_m`, the 99.7 % circle). A larger
        chute is no advice: 20 J at 15 kg needs 1.63 m/s, a 284 in main."""
        if not self.above:
            return f"{self.text} J, {self.side} the {self.threshold_j:g} J threshold"
        return (f"{self.text} J, above the {self.threshold_j:g} J threshold: keep people outside "
                f"{radius_m:,.0f} m of the pad (the {level_pct(KEEP_CLEAR_LEVEL)} circle) until it lands")

    def brief(self, radius_m: float | None) -> str:
        """:meth:`keep_clear` in a table's cell: '139 J > 20 J: keep 2,877 m clear', or where
        no landings were flown (a failure mode of no chance) no radius to keep, and said so;
        '12 J (below 20 J)'."""
        if not self.above:
            return f"{self.text} J ({self.side} {self.threshold_j:g} J)"
        keep = f"keep {radius_m:,.0f} m clear" if radius_m is not None else "no landings flown: no radius to keep"
        return f"{self.text} J > {self.threshold_j:g} J: {keep}"

    def to_dict(self) -> dict:
        e = self.mean_pass_j
        return dict(mean_pass=e, mean=e, min=e, max=e, threshold=self.threshold_j,
                    above_threshold_fraction=1.0 if self.above else 0.0, verdict=self.verdict, note=self.NOTE)


@dataclass(frozen=True)
class RsoResult:
    """Everything about the pad frame and the range for one run."""

    offset_e: float
    offset_n: float
    pad_east_m: np.ndarray
    pad_north_m: np.ndarray
    pad_stats: ScatterStats
    mean_pass_e: float
    mean_pass_n: float
    boundary: Boundary
    outside: Outside | None
    radii: dict[float, float]
    energy: LandingEnergy

    @property
    def keep_clear_m(self) -> float:
        """The radius round the pad (m) to keep people outside while it descends, where the
        landing energy is above the threshold: the circle holding :data:`KEEP_CLEAR_LEVEL` of
        the landings, the one "how far" figure the advice uses."""
        return self.radii[KEEP_CLEAR_LEVEL]

    @property
    def energy_advice(self) -> str:
        """The landing energy against its threshold, and above it the radius to keep clear."""
        return self.energy.keep_clear(self.keep_clear_m)

    @property
    def touchdown_range_m(self) -> float:
        """Range (m) of the mean-pass touchdown from the pad."""
        return float(range_bearing(self.mean_pass_e, self.mean_pass_n)[0])

    @property
    def touchdown_bearing_deg(self) -> float:
        """Bearing (deg true) of the mean-pass touchdown from the pad."""
        return float(range_bearing(self.mean_pass_e, self.mean_pass_n)[1])

    @property
    def advice(self) -> str:
        """The go/no-go advice, or the containment radii where there is no boundary."""
        if self.outside:
            return self.outside.advice
        r = self.radii
        return (f"No range boundary given: around the pad, 50 % of landings fall within {r[0.5]:,.0f} m, "
                f"95 % within {r[0.95]:,.0f} m, 99 % within {r[0.99]:,.0f} m and 99.7 % within "
                f"{r[0.997]:,.0f} m. Give the range's radius or polygon for a go/no-go line.")

    def to_dict(self, inp: Inputs) -> dict:
        pad = dict(apogee_offset_m=inp.apogee_offset_m, apogee_offset_bearing_deg=inp.apogee_offset_bearing_deg,
                   sub_apogee_east_m=self.offset_e, sub_apogee_north_m=self.offset_n,
                   launch_lat_deg=inp.launch_lat_deg, launch_lon_deg=inp.launch_lon_deg,
                   mean_pass=dict(east_m=self.mean_pass_e, north_m=self.mean_pass_n, range_m=self.touchdown_range_m,
                                  bearing_deg=self.touchdown_bearing_deg),
                   scatter=self.pad_stats.to_dict())
        bd = dict(kind=self.boundary.kind, description=self.boundary.describe(), radius_m=self.boundary.radius_m,
                  polygon_m=None if self.boundary.polygon_m is None else self.boundary.polygon_m.tolist())
        return dict(pad_frame=pad, boundary=bd, advice=self.advice,
                    probability_outside=self.outside.to_dict() if self.outside else None,
                    containment_radii_m={f"{p:g}": v for p, v in self.radii.items()},
                    landing_energy_j=self.energy.to_dict())


def rso_result(inp: Inputs, east: np.ndarray, north: np.ndarray, mean_pass_e: float, mean_pass_n: float,
               energy_j: float, to_east_north=None, dof: float = math.inf) -> RsoResult:
    """The pad frame's figures of the landings ``east``, ``north`` (sub-apogee frame, m), their
    ellipses scaled for the distribution they are drawn from (``dof``: :mod:`.tails`)."""
    oe, on = apogee_offset_en(inp)
    pe, pn = east + oe, north + on
    boundary = boundary_from_inputs(inp, to_east_north)
    outside = None
    if boundary.kind != "none":
        k = int(np.count_nonzero(~boundary.inside(pe, pn)))
        outside = advise(k, int(pe.size), inp.outside_threshold_pct / 100.0)
    return RsoResult(oe, on, pe, pn, summarize(pe, pn, dof), mean_pass_e + oe, mean_pass_n + on, boundary, outside,
                     containment_radii(pe, pn), LandingEnergy(energy_j, inp.energy_threshold_j))
