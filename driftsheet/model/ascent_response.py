"""The ascent in the book's winds, and how its apogee answers the wind's errors (docs/MODEL.md
"The ascent in the Monte-Carlo passes").

The winds of an ascent are the F214's, interpolated as the descent interpolates them (speed and
direction separately, linearly in altitude AMSL), plus, in a randomised pass, the error of the
descent slice that holds the rocket's altitude (the same error that slice's descent flies).

A pass's landing, from the mean pass's apogee, is its descent's drift sum_i t_i e_i (exactly
linear in the slices' errors e_i, east and north) plus the shift of its own apogee, and the drift
of the height it gains or loses at the top slice's descent (its wind over its rate). Under the
forecast error e = S z for standard normals z (the deep part's one and the local AR(1)'s one a
slice, :func:`error_root`). The apogee's answer to z is measured on ascents flown nonlinearly one
standard deviation either way along every column of S (the unscented transform's sigma points,
Julier and Uhlmann 1997): their central differences give its gradient, their second differences
the second-order shift of its mean. The landings are then drawn from the Gaussian with that mean
and covariance, two normals a pass, as the forecast model draws its passes.
tests/model/test_ascent_response.py checks them against passes whose ascents are flown
nonlinearly, slice by slice, in each pass's own perturbed winds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..units import FT, KNOT
from .ascent import Apogee, AscentData, Atmosphere, Rod, fly
from .descent import DescentProfile
from .montecarlo import correlation_phi
from .wind import WindProfile, unwrap_deg

class ProfileWinds:
    """Winds along an ascent: each pass's F214 profile (one shared, or one a pass), interpolated
    at the rocket's altitude AMSL, plus each pass's error in the slice holding it."""

    def __init__(self, profiles: list[WindProfile], site_ft: float, bottoms_m: np.ndarray | None = None,
                 err_e: np.ndarray | None = None, err_n: np.ndarray | None = None):
        self.profiles, self.site_ft = profiles, site_ft
        self.bottoms_m = bottoms_m           # slice bottoms (m AGL), from the top slice down
        self.err_e, self.err_n = err_e, err_n   # slices x passes
        # each profile's rows as the interpolation takes them (m/s, the headings unwrapped, rad), once
        self.tables = [(p.alt_ft, p.speed_kt * KNOT, np.radians(unwrap_deg(p.heading_deg))) for p in profiles]

    def __call__(self, z: np.ndarray, _t: float) -> tuple[np.ndarray, np.ndarray]:
        h = self.site_ft + z / FT
        if len(self.tables) == 1:
            e, n = _air(self.tables[0], h)
        else:
            pairs = [_air(table, h[k:k + 1]) for k, table in enumerate(self.tables)]
            e, n = np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])
        if self.err_e is not None and self.err_n is not None and self.bottoms_m is not None:   # given together
            i = slice_of(self.bottoms_m, z)
            cols = np.arange(z.size)
            e = e + self.err_e[i, cols]
            n = n + self.err_n[i, cols]
        return e, n


def _air(table, h_ft: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The air's velocity east and north (m/s) at ``h_ft`` ft AMSL, from a profile's rows as
    ProfileWinds keeps them (speed and heading interpolated separately, as WindProfile does):
    the wind blows FROM its heading, so the air moves toward heading + 180°."""
    alt, speed, heading = table
    s, th = np.interp(h_ft, alt, speed), np.interp(h_ft, alt, heading)
    return -s * np.sin(th), -s * np.cos(th)


def slice_of(bottoms_m: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The index of the descent slice holding each altitude ``z`` (m AGL): slice i lies on
    (bottom_i, bottom_(i-1)], slice 0 the top one (held above it), the last at the ground."""
    n = bottoms_m.size
    return np.clip(n - 1 - np.searchsorted(bottoms_m[::-1], z, side="left") + 1, 0, n - 1) if n > 1 else \
        np.zeros(z.shape, dtype=int)


def book_ascent(data: AscentData, rod: Rod, atmosphere: Atmosphere, wind: WindProfile, site_ft: float) -> Apogee:
    """The mean pass's ascent: the book's winds, no error."""
    return fly(data, rod, atmosphere, ProfileWinds([wind], site_ft))


def error_root(prof: DescentProfile, sigma_deep_ms: float, sigma_local_ms: float, length_ft: float) -> np.ndarray:
    """S (slices x (1 + slices)): one component of the forecast error along the slices is
    e = S z for standard normals z, the deep part's (sigma_deep / sqrt 2, every slice alike) and
    then the local AR(1)'s, l_i = phi_i l_(i-1) + sqrt(1 - phi_i²) (sigma_local / sqrt 2) eta_i."""
    n = prof.n
    root = np.zeros((n, n + 1))
    root[:, 0] = sigma_deep_ms / math.sqrt(2.0)
    if sigma_local_ms > 0:
        phi = correlation_phi(prof.mid_amsl_ft, length_ft)
        if phi is None:   # a length of 0: the slices' local errors are independent
            phi = np.zeros(n)
        innov = np.sqrt(np.clip(1.0 - phi ** 2, 0.0, 1.0))
        innov[0] = 1.0
        local = root[:, 1:]
        for i in range(n):
            if i:
                local[i, :i] = phi[i] * local[i - 1, :i]
            local[i, i] = innov[i]
        local *= sigma_local_ms / math.sqrt(2.0)
    return root


@dataclass(frozen=True)
class AscentResponse:
    """The mean ascent, and how its apogee (east, north, height) answers the forecast error's
    standard normals z (e = S z, :func:`error_root`, each of east and north): ``grad`` (3 x 2K,
    the east components' K first, then the north's) and ``bias``, the second-order shift of its
    mean, half the sum of the second differences (the unscented transform's)."""

    apogee: Apogee
    root: np.ndarray
    grad: np.ndarray
    bias: np.ndarray

    def moments(self, prof: DescentProfile) -> tuple[np.ndarray, np.ndarray]:
        """The landings' mean shift (east, north m, from the mean pass's landing) and 2 x 2
        covariance (m²): the descent's drift (exactly linear in the errors) and the apogee's."""
        k = self.root.shape[1]
        u0 = np.array(_top_drift(prof))
        drift = prof.time_s @ self.root                                 # the descent: sum t_i e_i
        g = self.grad[:2] + u0[:, None] * self.grad[2][None, :]         # 2 x 2K
        g = g.copy()
        g[0, :k] += drift
        g[1, k:] += drift
        return self.bias[:2] + u0 * self.bias[2], g @ g.T


def _top_drift(prof: DescentProfile) -> tuple[float, float]:
    """The drift (m east, north) a metre more of descent at the top slice adds: its wind over
    its descent rate."""
    th = math.radians(float(prof.wind_from_deg[0]))
    s = float(prof.wind_speed_ms[0]) / float(prof.velocity_ms[0])
    return -s * math.sin(th), -s * math.cos(th)


#: At most this many slices with the ascent on: its answer flies 4 ascents a slice.
MAX_ASCENT_SLICES = 1000


def ascent_response(data: AscentData, rod: Rod, atmosphere: Atmosphere, wind: WindProfile, site_ft: float,
                    prof: DescentProfile, sigma_deep_ms: float, sigma_local_ms: float,
                    length_ft: float) -> AscentResponse:
    """The mean ascent and its apogee's answer to the forecast error along ``prof``'s slices:
    ascents flown with each column of the error's root, one standard deviation either way,
    east and north (4 (slices + 1) + 1 ascents, flown together)."""
    root = error_root(prof, sigma_deep_ms, sigma_local_ms, length_ft)
    n, k = root.shape
    passes = 4 * k + 1
    err_e, err_n = np.zeros((n, passes)), np.zeros((n, passes))
    for j, (arr, sign) in enumerate(((err_e, 1.0), (err_e, -1.0), (err_n, 1.0), (err_n, -1.0))):
        arr[:, 1 + j * k: 1 + (j + 1) * k] = sign * root
    ap = fly(data, rod, atmosphere, ProfileWinds([wind], site_ft, prof.bottom_agl_ft * FT, err_e, err_n), passes)
    out = np.stack([ap.east_m, ap.north_m, ap.altitude_m])          # 3 x passes
    d = lambda j: out[:, 1 + j * k: 1 + (j + 1) * k]                 # 3 x K
    f0 = out[:, :1]
    grad = np.concatenate([(d(0) - d(1)) / 2.0, (d(2) - d(3)) / 2.0], axis=1)
    bias = 0.5 * ((d(0) + d(1) - 2 * f0).sum(1) + (d(2) + d(3) - 2 * f0).sum(1))
    first = lambda x: np.asarray(x[:1])   # the mean pass's: pass 0
    mean = Apogee(first(ap.altitude_m), first(ap.east_m), first(ap.north_m), first(ap.time_s), first(ap.speed_ms),
                  first(ap.rod_exit_ms), rod_exit_aoa_deg=first(ap.rod_exit_aoa_deg))

    return AscentResponse(mean, root, grad, bias)


def member_shifts(data: AscentData, rod: Rod, atmosphere: Atmosphere, members: list[WindProfile], site_ft: float,
                  mean: Apogee, prof: DescentProfile) -> tuple[np.ndarray, np.ndarray]:
    """Each ensemble member's apogee shift from the mean pass's (east, north m, with the top
    slice's drift of its change in height): the members fly their ascents nonlinearly."""
    ap = fly(data, rod, atmosphere, ProfileWinds(members, site_ft), len(members))
    u0 = _top_drift(prof)
    dz = ap.altitude_m - mean.altitude_m[0]
    return ap.east_m - mean.east_m[0] + u0[0] * dz, ap.north_m - mean.north_m[0] + u0[1] * dz
