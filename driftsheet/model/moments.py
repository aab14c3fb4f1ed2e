"""The exact mean and covariance of the randomised landings, in closed form.

A pass lands at sum_i D_i, D_i = -(ts_i + a_i eps_i) u(theta_i + delta_i), with u(x) =
(sin x, cos x), ts_i the slice's mean drift length (m), a_i its speed-noise drift scale (m),
eps_i and delta_i / sigma_i standard normals, independent of each other, each correlated
between slices as rho_ij (0 off the diagonal for independent slices, exp(-|h_i - h_j| /
lambda) for AR(1), 1 for "profile"). For a normal delta, E cos(delta) = exp(-sigma²/2), so

    E D_i = -ts_i exp(-sigma_i²/2) u(theta_i)
    E D_i D_jᵀ = (ts_i ts_j + a_i a_j rho_ij) E u(theta_i + delta_i) u(theta_j + delta_j)ᵀ

and the products of sines and cosines are sums of cos and sin of theta_i ± theta_j, damped
by exp(-var(delta_i ± delta_j) / 2). The landings are not Gaussian (the directions wrap), but
their first two moments are these exactly: the calibration's likelihood uses them, with no
sampling noise and no passes.

With correlated slices, var(delta_i ± delta_j) = sigma_i² + sigma_j² ± 2 rho_ij sigma_i sigma_j,
so each damping is d_i d_j g_ij^(±1), d_i = exp(-sigma_i²/2), g_ij = exp(rho_ij sigma_i sigma_j);
and cos(theta_i ∓ theta_j), sin(theta_i ± theta_j) expand into products of the slices' own
sines and cosines. The sums over i, j are then quadratic forms of the damped sines and cosines
d_i sin theta_i, d_i cos theta_i in the matrices K∘g and K∘/g (K_ij = ts_i ts_j + a_i a_j rho_ij):
two exponentials of an n x n array, no trigonometry of one (a third of the time). The
sin(theta_i - theta_j) term, odd in i, j against even matrices, sums to zero and is not formed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .descent import DescentProfile
from .montecarlo import SliceNoise, correlation_phi

ROWS = 256  # slices of the n x n correlation taken at once: memory O(ROWS x n)


@dataclass(frozen=True)
class LandingMoments:
    """Mean (east, north, m) and 2 x 2 covariance (m²) of the landings, relative to the
    sub-apogee point."""

    mean: np.ndarray
    cov: np.ndarray


def _rho_rows(s: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """Rows lo..hi of the slice correlation rho_ij = prod of phi between i and j = exp(-|s_i - s_j|)."""
    return np.exp(-np.abs(s[lo:hi, None] - s[None, :]))


def landing_moments(prof: DescentProfile, noise: SliceNoise, correlation_ft: float | str = 0.0) -> LandingMoments:
    """The exact first two moments of :func:`.montecarlo.landing_points` (no ensemble)."""
    theta = np.radians(prof.wind_from_deg)
    ts = prof.time_s * prof.wind_speed_ms
    a = prof.time_s * noise.speed_ms
    sig = noise.dir_rad
    damp = np.exp(-0.5 * sig ** 2)
    mean = -np.array([ts * damp @ np.sin(theta), ts * damp @ np.cos(theta)])
    n = prof.n
    if correlation_phi(prof.mid_amsl_ft, correlation_ft) is None:   # independent slices: only i = j matters
        k = ts ** 2 + a ** 2
        ep = np.exp(-2.0 * sig ** 2)
        c2, s2 = np.cos(2 * theta), np.sin(2 * theta)
        see = 0.5 * k @ (1 - c2 * ep)
        snn = 0.5 * k @ (1 + c2 * ep)
        sen = 0.5 * k @ (s2 * ep)
        # the cross terms i != j are products of the means: add them all back, less the diagonal's
        me, mn = ts * damp * np.sin(theta), ts * damp * np.cos(theta)
        see += mean[0] ** 2 - me @ me
        snn += mean[1] ** 2 - mn @ mn
        sen += mean[0] * mean[1] - me @ mn
    else:
        # rho_ij = exp(-|s_i - s_j|), s the height travelled down the slices in units of lambda
        dist = np.zeros(n) if correlation_ft == "profile" else np.concatenate(
            [[0.0], np.cumsum(np.abs(np.diff(prof.mid_amsl_ft)))]) / float(correlation_ft)
        ds, dc = damp * np.sin(theta), damp * np.cos(theta)    # the damped sines and cosines
        see = snn = sen = 0.0
        for lo in range(0, n, ROWS):
            hi = min(lo + ROWS, n)
            rho = _rho_rows(dist, lo, hi)
            g = np.exp(rho * (sig[lo:hi, None] * sig[None, :]))
            k = ts[lo:hi, None] * ts[None, :] + a[lo:hi, None] * a[None, :] * rho
            kg, k_g = k * g, k / g       # K∘g damps cos(theta_i - theta_j), K∘/g cos and sin(theta_i + theta_j)
            plus, minus = kg + k_g, kg - k_g
            # sin A sin B = (cos(A - B) - cos(A + B)) / 2, cos A cos B = (cos(A - B) + cos(A + B)) / 2
            see += 0.5 * (dc[lo:hi] @ minus @ dc + ds[lo:hi] @ plus @ ds)
            snn += 0.5 * (dc[lo:hi] @ plus @ dc + ds[lo:hi] @ minus @ ds)
            sen += ds[lo:hi] @ k_g @ dc
    cov = np.array([[see, sen], [sen, snn]]) - np.outer(mean, mean)
    return LandingMoments(mean, cov)
