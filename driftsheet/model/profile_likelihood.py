"""Maximum likelihood on bounded parameters, and profile-likelihood intervals that reach a
bound where the likelihood allows it (docs/MODEL.md "Calibration").

A parameter with a bound (a σ at 0, a share at 0 or 1) may have its maximum on the bound, and
its 95 % interval may run to it: the interval holds every value whose profile (the negative
log-likelihood minimised over the other parameters) lies within χ²₁(0.95)/2 = 1.92 of the
minimum. Each end is found where the profile crosses that level, or is the bound itself where
the profile there is still within it. Nothing is assumed about the curvature at the maximum,
so a ridge (two parameters trading against each other) shows as wide intervals rather than as
a spurious "±". The searches are SciPy's bounded SLSQP from several starts, the minimum kept
(L-BFGS-B finds the same minima here, ten times slower a call).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .stats import Z95

#: The rise of the negative log-likelihood that bounds a 95 % profile interval: χ²₁(0.95)/2.
RISE_95 = 0.5 * Z95 ** 2


@dataclass(frozen=True)
class Param:
    """One parameter of a fit: its name, its bounds (either may be infinite) and a start."""

    name: str
    lo: float
    hi: float
    start: float


@dataclass(frozen=True)
class Interval:
    """A profile-likelihood interval; ``at_lo``/``at_hi``: it runs to the parameter's bound."""

    lo: float
    hi: float
    at_lo: bool
    at_hi: bool

    def as_tuple(self) -> tuple[float, float]:
        return self.lo, self.hi


def minimise(nll: Callable[[np.ndarray], float], params: Sequence[Param],
             starts: Sequence[Sequence[float] | np.ndarray] = ()) -> tuple[np.ndarray, float]:
    """The minimum of ``nll`` within the parameters' bounds: SLSQP from each start (the
    parameters' own first), the best end kept."""
    from scipy.optimize import minimize
    bounds = [(p.lo if math.isfinite(p.lo) else None, p.hi if math.isfinite(p.hi) else None) for p in params]
    best_x, best_f = None, math.inf
    for x0 in [[p.start for p in params], *starts]:
        x0 = np.clip(np.asarray(x0, dtype=float), [p.lo for p in params], [p.hi for p in params])
        r = minimize(nll, x0, method="SLSQP", bounds=bounds, options=dict(ftol=1e-11, maxiter=500))
        f = float(r.fun)
        if f < best_f:
            best_x, best_f = np.asarray(r.x, dtype=float), f
    if best_x is None:
        raise ValueError("no start of the fit gave a finite negative log-likelihood")
    return best_x, best_f



def profile(nll, params: Sequence[Param], i: int, value: float, starts: Sequence[np.ndarray]) -> tuple[float, np.ndarray]:
    """The profile of parameter ``i`` at ``value``: ``nll`` minimised over the others, from
    each of ``starts`` (full parameter vectors; their ``i``-th entry is ignored) and from the
    others' own declared starts. The profile along a ridge can have two minima, one at each
    end: started only from the maximum's end (a share on its bound 0), the search stays there
    and puts the profile far too high where the other end fits (tests/model/test_eoss_calibration.py)."""
    others = [p for j, p in enumerate(params) if j != i]
    if not others:
        x = np.array([value], dtype=float)
        return float(nll(x)), x

    def at(v: np.ndarray) -> float:
        return nll(np.insert(np.asarray(v, dtype=float), i, value))

    inner = [np.delete(np.asarray(s, dtype=float), i) for s in starts]
    own = [p.start for p in others]
    v, f = minimise(at, [Param(p.name, p.lo, p.hi, float(inner[0][k])) for k, p in enumerate(others)], [*inner[1:], own])
    return f, np.insert(v, i, value)


def profile_interval(nll, params: Sequence[Param], x_hat: np.ndarray, f_hat: float, i: int,
                     rise: float = RISE_95, step: float | None = None) -> Interval:
    """The profile-likelihood interval of parameter ``i`` about the maximum ``x_hat`` (where
    ``nll`` is ``f_hat``): each end where the profile rises by ``rise``, or the bound where the
    profile there has not. An unbounded side searched out to 2^12 steps (``step``, by default a
    tenth of the estimate or 1) without the profile rising is infinite."""
    from scipy.optimize import brentq
    p = params[i]
    x_hat = np.asarray(x_hat, dtype=float)
    last = {"x": x_hat}

    def excess(t: float) -> float:
        f, x = profile(nll, params, i, t, [last["x"], x_hat])
        last["x"] = x
        return f - f_hat - rise

    ends, reached = [], []
    for sign, bound in ((-1.0, p.lo), (1.0, p.hi)):
        last["x"] = x_hat
        centre = float(x_hat[i])
        if math.isfinite(bound):
            if abs(bound - centre) <= 1e-12 or excess(bound) <= 0.0:
                ends.append(bound)
                reached.append(True)
                continue
            last["x"] = x_hat
            ends.append(brentq(excess, *sorted((centre, bound)), xtol=1e-6 * max(1.0, abs(bound - centre))))
            reached.append(False)
            continue
        d = step or max(0.1 * abs(centre), 1.0)
        inner, end = centre, None
        for _ in range(12):
            outer = inner + sign * d
            if excess(outer) > 0.0:
                end = brentq(excess, *sorted((inner, outer)), xtol=1e-6 * d)
                break
            inner, d = outer, 2.0 * d
        ends.append(end if end is not None else sign * math.inf)
        reached.append(False)
    return Interval(ends[0], ends[1], reached[0], reached[1])
