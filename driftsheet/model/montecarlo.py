"""The randomised passes (docs/MODEL.md "Randomness and variability" and "The three error models").

In every pass each slice's wind is perturbed: speed' = s + sigma_s eps1, direction' =
theta + sigma_d eps2. The landing point is the sum over slices of t_i speed'_i u(direction'_i).

How it is computed, exactly but fast:

* Passes are processed in blocks of :data:`BLOCK` passes; memory is O(BLOCK x slices) for
  the work arrays plus O(points) for the landing points, never O(points x slices).
* Every block has its own generator, ``SeedSequence(seed, spawn_key=(block,))``, so the
  results depend only on the seed, not on the number of worker threads.
* Independent slices (lambda = 0, the paper): given the directions of a pass, the speed
  noise sum_i t_i sigma_i eps_i u_i is exactly a 2-D Gaussian with covariance
  sum_i t_i² sigma_i² u_i u_iᵀ. It is drawn as one 2-D normal per pass, which is the same
  distribution of landing points as drawing eps_i slice by slice, for half the draws.
* The trigonometry of the perturbed directions is evaluated in float32 (absolute error
  ~1e-7, i.e. millimetres over kilometres of drift); all sums are float64.
* Correlated errors (lambda > 0): eps follows an AR(1) process down the slices,
  eps_i = phi_i eps_(i-1) + sqrt(1 - phi_i²) eta_i, phi_i = exp(-|h_i - h_(i-1)| / lambda),
  separately for speed and direction; "profile" is one draw per pass for the whole column.
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .descent import DescentProfile
from .inputs import Inputs

BLOCK = 512  # passes per block: the work arrays (slices x BLOCK) stay in cache
BLOCK_ELEMENTS = BLOCK * 2048  # a block's work arrays hold at most this many slice-passes


def block_size(slices: int) -> int:
    """Passes per block: BLOCK, or fewer (a power of 2) for very many slices, so a block's
    memory stays bounded (about 8 MB an array) whatever the slicing."""
    if slices * BLOCK <= BLOCK_ELEMENTS:
        return BLOCK
    return max(8, 1 << max(0, (BLOCK_ELEMENTS // slices).bit_length() - 1))


@dataclass(frozen=True)
class SliceNoise:
    """Per-slice sigmas of the wind error: speed (m/s) and direction (rad)."""

    speed_ms: np.ndarray
    dir_rad: np.ndarray


def slice_sigmas(inp: Inputs, prof: DescentProfile, variability: bool = True) -> SliceNoise:
    """Randomness for ordinary slices, variability for VRB slices (which replaces it).

    Randomness: sigma_s = k_r x 1.33 m/s at or below the boundary (FL180), k_r x 2.0 m/s
    above; sigma_d = k_r x 15 deg. Variability: sigma_s = k_v x f x speed, sigma_d = k_v x
    60 deg. Every number is an input (Model tuning). Without ``variability`` (under an
    ensemble, whose members replace it: a model has no VRB) every slice has randomness.
    """
    low = prof.mid_amsl_ft <= inp.sigma_boundary_ft
    rand_s = inp.k_random * np.where(low, inp.sigma_speed_low_ms, inp.sigma_speed_high_ms)
    rand_d = np.full(prof.n, inp.k_random * inp.sigma_dir_deg)
    var_s = inp.k_variability * inp.var_speed_factor * prof.wind_speed_ms
    var_d = np.full(prof.n, inp.k_variability * inp.var_dir_deg)
    v = prof.variable if variability else np.zeros(prof.n, dtype=bool)
    return SliceNoise(np.where(v, var_s, rand_s), np.radians(np.where(v, var_d, rand_d)))


def correlation_phi(mid_amsl_ft: np.ndarray, correlation_ft: float | str) -> np.ndarray | None:
    """AR(1) coefficients phi_i between slice i-1 and i (phi_0 = 0); None for independent
    slices (lambda = 0); all ones for "profile"."""
    if correlation_ft == "profile":
        phi = np.ones(len(mid_amsl_ft))
    elif correlation_ft == 0:
        return None
    else:
        gaps = np.abs(np.diff(mid_amsl_ft))
        phi = np.concatenate([[0.0], np.exp(-gaps / float(correlation_ft))])
    phi[0] = 0.0
    return phi


def model_name(correlation_ft: float | str) -> str:
    """Which wind-error model ran, in words written with every result."""
    if correlation_ft == "profile":
        return "profile: one wind error per pass for the whole column (lambda = infinity)"
    if correlation_ft == 0:
        return "independent slices (the paper; lambda = 0)"
    return f"AR(1) correlated wind errors, lambda = {correlation_ft:g} ft"


def new_seed() -> int:
    """A fresh seed that fits in a spreadsheet cell exactly (< 2**31)."""
    return int(np.random.default_rng().integers(0, 2 ** 31 - 1))


def block_generator(seed: int, block: int, stream: int = 0) -> np.random.Generator:
    """The generator of one block. Stream 0 is a run's own (the nominal descent); a failure
    mode flies stream 1, 2 or 3, so its passes are independent of the nominal ones."""
    key = (block,) if stream == 0 else (block, stream)
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=key)))


@dataclass(frozen=True)
class Members:
    """The winds of ensemble members along the slices: speed (m/s) and direction FROM
    (deg true), one row a member (members x slices)."""

    speed_ms: np.ndarray
    from_deg: np.ndarray

    @property
    def count(self) -> int:
        return int(self.speed_ms.shape[0])


class _Kernel:
    """Per-slice constants for one simulation, and the work of one block of passes."""

    def __init__(self, prof: DescentProfile, noise: SliceNoise, phi: np.ndarray | None,
                 members: Members | None = None):
        col = lambda a, dt=np.float64: np.ascontiguousarray(a, dtype=dt)[:, None]
        self.n = prof.n
        self.members = members
        if members is not None:  # slices x members: a pass takes one column
            self.ts_m = np.ascontiguousarray((members.speed_ms * prof.time_s[None, :]).T)
            self.theta_m = np.ascontiguousarray(np.radians(members.from_deg).T, dtype=np.float32)
        self.ts = prof.time_s * prof.wind_speed_ms             # mean drift length per slice, m
        self.a = prof.time_s * noise.speed_ms                   # speed-noise drift scale, m
        self.w = self.a ** 2
        self.theta = col(np.radians(prof.wind_from_deg), np.float32)
        self.sig_d = col(noise.dir_rad)
        self.phi = phi
        if phi is not None:
            self.phi_c = col(phi)
            self.innov_c = col(np.sqrt(np.clip(1.0 - phi ** 2, 0.0, 1.0)))
        self.profile = phi is not None and bool(np.all(phi[1:] == 1.0))

    def _ar1(self, z: np.ndarray) -> np.ndarray:
        """Turn independent rows of standard normals into the AR(1) process, in place."""
        for i in range(1, self.n):
            z[i] *= self.innov_c[i]
            z[i] += self.phi_c[i] * z[i - 1]
        return z

    def run(self, rng: np.random.Generator, m: int, out_e: np.ndarray, out_n: np.ndarray,
            out_pick: np.ndarray | None = None) -> None:
        n = self.n
        pick = rng.integers(0, self.members.count, size=m) if self.members is not None else None
        if out_pick is not None and pick is not None:
            out_pick[:] = pick
        if self.profile:  # one direction error per pass, scaled by each slice's sigma
            zd = rng.standard_normal((1, m))
        else:
            zd = rng.standard_normal((n, m))
            if self.phi is not None:
                self._ar1(zd)
        ang = np.empty((n, m), dtype=np.float32)
        np.multiply(zd, self.sig_d, out=ang, casting="same_kind")
        ang += self.theta if pick is None else self.theta_m[:, pick]
        s = np.sin(ang)
        c = np.cos(ang, out=ang)
        # mean-speed drift with the perturbed directions (toward direction + 180 deg)
        if pick is None:
            east = -(self.ts @ s)
            north = -(self.ts @ c)
        else:  # each pass with its own member's winds
            ts = self.ts_m[:, pick]
            east = -np.einsum("ij,ij->j", ts, s)
            north = -np.einsum("ij,ij->j", ts, c)
        if self.phi is None:
            # speed noise: one exact 2-D Gaussian per pass, cov = sum w_i u_i u_iᵀ
            cos2 = c * c
            cos2 -= s * s
            s *= c  # sin(2x)/2
            total = self.w.sum()
            p = self.w @ cos2
            q = self.w @ s
            var_e = np.maximum(0.5 * (total - p), 0.0)
            var_n = np.maximum(0.5 * (total + p), 0.0)
            l11 = np.sqrt(var_e)
            l21 = np.divide(q, l11, out=np.zeros_like(q), where=l11 > 0)
            l22 = np.sqrt(np.maximum(var_n - l21 ** 2, 0.0))
            z = rng.standard_normal((2, m))
            east += l11 * z[0]
            north += l21 * z[0] + l22 * z[1]
        else:
            if self.profile:
                zs = rng.standard_normal(m)
                east -= zs * (self.a @ s)
                north -= zs * (self.a @ c)
            else:
                zs = self._ar1(rng.standard_normal((n, m)))
                zs *= self.a[:, None]
                east -= np.einsum("ij,ij->j", zs, s)
                north -= np.einsum("ij,ij->j", zs, c)
        out_e[:] = east
        out_n[:] = north


def landing_points(prof: DescentProfile, noise: SliceNoise, points: int, seed: int,
                   correlation_ft: float | str = 0.0, workers: int | None = None,
                   progress: Callable[[int, int], None] | None = None,
                   first_block: int = 0, members: Members | None = None,
                   stream: int = 0, picks: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """East and north (m) of ``points`` randomised landings, relative to the sub-apogee point.

    ``progress(done, total)`` is called as blocks finish. ``workers`` threads share the
    blocks (numpy releases the GIL); the result does not depend on it. ``first_block``
    continues an earlier call's stream (its points were ``first_block * block_size(slices)``).
    With ``members``, each pass first draws one ensemble member, uniformly, from its
    block's stream, and flies that member's winds with the configured randomness on top
    (docs/MODEL.md "Ensembles as the forecast error"). ``stream`` picks an independent set of
    blocks for the same seed (:func:`block_generator`). ``picks``, an int array of
    ``points``, receives the member each pass flew (with ``members``).
    """
    kernel = _Kernel(prof, noise, correlation_phi(prof.mid_amsl_ft, correlation_ft), members)
    east = np.empty(points)
    north = np.empty(points)
    size = block_size(prof.n)
    starts = range(0, points, size)

    def one(k: int) -> int:
        lo = starts[k]
        hi = min(lo + size, points)
        kernel.run(block_generator(seed, first_block + k, stream), hi - lo, east[lo:hi], north[lo:hi],
                   None if picks is None else picks[lo:hi])
        return hi - lo

    workers = workers or min(2, os.cpu_count() or 1)
    done = 0
    if workers <= 1 or len(starts) < 4:
        for k in range(len(starts)):
            done += one(k)
            if progress:
                progress(done, points)
    else:
        with ThreadPoolExecutor(workers) as pool:
            for m in pool.map(one, range(len(starts))):
                done += m
                if progress:
                    progress(done, points)
    return east, north
