"""Monte-Carlo standard errors of the headline statistics, and how many points they need.

* mean landing point: sd / sqrt(n) on each axis;
* sigma of range: sd sqrt((kurtosis - 1) / (4 n)) (the delta method for a standard deviation);
* 99.7 % containment radius around the pad: the Maritz-Jarrett estimate, which weights the
  order statistics near the quantile by the Beta distribution of its rank and needs no
  assumption about the distribution (Wilcox, "Introduction to Robust Estimation", 3.5);
* P(outside): sqrt(p (1 - p) / n).
Every standard error falls as 1/sqrt(n), which is how ``points = auto`` sizes its batches.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

RADIUS_P = 0.997


def se_mean(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1) / math.sqrt(x.size)) if x.size > 1 else math.inf


def se_sd(x: np.ndarray) -> float:
    """Standard error of the sample standard deviation (delta method, any distribution)."""
    n = x.size
    if n < 4:
        return math.inf
    d = x - x.mean()
    m2 = float(np.mean(d * d))
    if not m2 > 1e-100:  # no spread to speak of (and m2² would underflow)
        return 0.0
    m4 = float(np.mean(d ** 4))
    kurt = m4 / (m2 * m2)
    return math.sqrt(m2) * math.sqrt(max(kurt - 1.0, 0.0) / (4 * n))


#: Below this m (n - m) / n, the Beta weights are the incomplete beta function's exactly.
EXACT_WEIGHTS_BELOW = 10.0


def beta_weights(m: int, n: int, i: np.ndarray) -> np.ndarray:
    """W_i = I_(i/n)(m-1, n-m) - I_((i-1)/n)(m-1, n-m): the chance that a Beta(m-1, n-m)
    variable falls in ((i-1)/n, i/n]. Where the Beta is wide enough (m (n - m) / n of 10 or
    more: 3,300 points or more for the 99.7 % quantile) by the midpoint rule on its density,
    through lgamma, with a relative error of about 1 / (24 m (n - m) / n), under 0.5 %; and
    no scipy on a run's way. Narrower, exactly (scipy's incomplete beta)."""
    if m * (n - m) / n < EXACT_WEIGHTS_BELOW:
        from scipy.special import betainc
        return betainc(m - 1, n - m, i / n) - betainc(m - 1, n - m, (i - 1) / n)
    a, b = m - 1.0, float(n - m)
    x = (i - 0.5) / n
    log_b = math.lgamma(a) + math.lgamma(b) - math.lgamma(a + b)
    return np.exp((a - 1) * np.log(x) + (b - 1) * np.log1p(-x) - log_b) / n


def se_quantile(x: np.ndarray, p: float = RADIUS_P) -> float:
    """Maritz-Jarrett standard error of the p-quantile: sqrt(C2 - C1²) with
    C_k = sum_i W_i x_(i)^k, W_i = I_(i/n)(m-1, n-m) - I_((i-1)/n)(m-1, n-m), m = round(n p)
    (:func:`beta_weights`)."""
    n = x.size
    m = int(math.floor(n * p + 0.5))
    if m < 2 or m > n - 1:
        return math.inf
    half = int(max(50, 8 * math.sqrt(n * p * (1 - p))))  # the weights vanish beyond this
    lo, hi = max(1, m - half), min(n, m + half)
    window = np.sort(np.partition(x, (lo - 1, hi - 1))[lo - 1:hi])
    i = np.arange(lo, hi + 1)
    w = beta_weights(m, n, i)
    c1 = float(np.sum(w * window))
    c2 = float(np.sum(w * window * window))
    return math.sqrt(max(c2 - c1 * c1, 0.0))


def se_proportion(k: int, n: int) -> float:
    p = k / n
    return math.sqrt(p * (1 - p) / n)


@dataclass(frozen=True)
class StandardErrors:
    """The Monte-Carlo standard error of each headline statistic (m, or a probability);
    None where too few points make it impossible to estimate, or where there is no boundary."""

    mean_east_m: float | None
    mean_north_m: float | None
    range_sd_m: float | None
    radius_997_m: float | None
    p_outside: float | None

    def to_dict(self) -> dict:
        return asdict(self)


def standard_errors(east, north, range_m, pad_distance, outside: int | None) -> StandardErrors:
    """The standard errors of the mean landing point, sigma of range, the 99.7 % radius
    around the pad and P(outside) (with ``outside`` landings outside the boundary)."""
    ses = dict(mean_east_m=se_mean(east), mean_north_m=se_mean(north), range_sd_m=se_sd(range_m),
               radius_997_m=se_quantile(pad_distance),
               p_outside=None if outside is None else se_proportion(outside, east.size))
    return StandardErrors(**{k: (v if v is not None and math.isfinite(v) else None) for k, v in ses.items()})


@dataclass(frozen=True)
class Convergence:
    """How many points ran and why: a fixed number, or ``points = auto`` and whether its
    tolerances (radius in m, P(outside) as a probability) were met."""

    auto: bool
    mode: str
    converged: bool | None
    points: int
    standard_errors: StandardErrors
    radius_tol_m: float | None = None
    p_tol: float | None = None

    def to_dict(self) -> dict:
        d = dict(auto=self.auto, mode=self.mode, converged=self.converged, points=self.points)
        if self.auto:
            d.update(radius_tol_m=self.radius_tol_m, p_tol=self.p_tol)
        d["standard_errors"] = self.standard_errors.to_dict()
        return d


def points_needed(n: int, se: float | None, tol: float) -> float:
    """Points for ``se`` (measured at n points) to fall to ``tol``: se ∝ 1/sqrt(n)."""
    if se is None:
        return math.inf
    if se <= tol:
        return n
    if not math.isfinite(se) or tol <= 0:
        return math.inf
    return n * (se / tol) ** 2
