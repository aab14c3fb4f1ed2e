"""A rocket motor from a RASP ``.eng`` file, the ascent's other way in
(docs/MODEL.md "The ascent's data").

RASP's format, as the motor databases publish it: lines starting with ``;`` are comments; a
header line ``NAME DIAMETER_MM LENGTH_MM DELAYS PROPELLANT_KG TOTAL_KG MAKER``; then one
``TIME THRUST`` pair a line (s, N), the thrust at t = 0 taken as 0 where the file starts later,
and ending with a thrust of 0. Several motors may follow one another; the first is read, and
the others are named. Read as OpenRocket reads the files the databases publish: a time given
twice is a step in the thrust there (two points at 0 s, 0 N and then the first thrust, are "not
uncommon"), and a curve whose last point is above 0 N stops there (it is said).

With the book's mass at apogee (the burnt-out rocket, casing included) the rocket's mass is that
plus the propellant not yet burnt, which burns in proportion to the impulse given so far (as
OpenRocket and RocketPy take it). The drag is one Cd at every Mach number, on the frontal area of
the book's body diameter.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .ascent import AscentData, DragTable


@dataclass(frozen=True)
class Motor:
    """One motor of a RASP file: its thrust curve (s, N) and masses (kg)."""

    name: str
    diameter_mm: float
    length_mm: float
    delays: str
    propellant_kg: float
    total_kg: float
    maker: str
    time_s: np.ndarray
    thrust_n: np.ndarray
    others: tuple[str, ...] = ()

    @property
    def impulse_ns(self) -> np.ndarray:
        """The impulse given by each time of the curve (N s), by the trapezoidal rule."""
        return np.concatenate([[0.0], np.cumsum(np.diff(self.time_s) * 0.5 * (self.thrust_n[1:] + self.thrust_n[:-1]))])

    @property
    def total_impulse_ns(self) -> float:
        return float(self.impulse_ns[-1])

    @property
    def burn_s(self) -> float:
        return float(self.time_s[-1])

    def cut_off_words(self) -> str:
        """Where the curve ends above 0 N (a RASP file should end at 0 N): what is taken; else ""."""
        if self.thrust_n[-1] <= 0:
            return ""
        return (f"its curve ends at {self.thrust_n[-1]:,.1f} N at {self.burn_s:.3f} s, not at 0 N: the thrust is "
                f"taken to stop there, as OpenRocket and RocketPy read it")

    def propellant_left(self, t) -> np.ndarray:
        """Propellant not yet burnt at ``t`` (kg): it burns in proportion to the impulse."""
        cum = self.impulse_ns
        return self.propellant_kg * (1.0 - np.interp(t, self.time_s, cum) / cum[-1])


@dataclass
class _Header:
    """A motor's header line as read (on line ``line``), and the (line, s, N) points under it."""

    name: str
    diameter_mm: float
    length_mm: float
    delays: str
    propellant_kg: float
    total_kg: float
    maker: str
    line: int
    points: list[tuple[int, float, float]] = field(default_factory=list)


def _bad(line_no: int, what: str, expected: str) -> InputError:
    return InputError("motor", f"line {line_no}: {what}", expected)


def read_eng(text: str) -> Motor:
    """The first motor of RASP ``.eng`` text."""
    lines = [(i, ln.split(";", 1)[0].strip()) for i, ln in enumerate(text.splitlines(), start=1)]
    lines = [(i, ln) for i, ln in lines if ln]
    if not lines:
        raise InputError("motor", "holds no motor", "a RASP .eng file: a header line, then time and thrust pairs")
    motors: list[_Header] = []
    current: _Header | None = None
    for i, ln in lines:
        parts = ln.split()
        numeric = len(parts) == 2 and all(_is_number(p) for p in parts)
        if not numeric:
            if len(parts) < 7:
                raise _bad(i, f"reads {ln!r}", "a RASP header: name, diameter (mm), length (mm), delays, propellant "
                                                "mass (kg), total mass (kg), maker")
            try:
                dia, length, prop, total = float(parts[1]), float(parts[2]), float(parts[4]), float(parts[5])
            except ValueError:
                raise _bad(i, f"has a header {ln!r} whose diameter, length or masses are not numbers",
                           "a RASP header: name, diameter (mm), length (mm), delays, propellant mass (kg), total "
                           "mass (kg), maker") from None
            current = _Header(parts[0], dia, length, parts[3], prop, total, " ".join(parts[6:]), i)
            motors.append(current)
        else:
            if current is None:
                raise _bad(i, "gives a thrust point before any motor's header", "a header line first")
            current.points.append((i, float(parts[0]), float(parts[1])))
    first = motors[0]
    pts, line = first.points, first.line
    if len(pts) < 2:
        raise _bad(line, f"motor {first.name!r} has {len(pts)} thrust point(s)", "at least two time and thrust pairs")
    t = [p[1] for p in pts]
    f = [p[2] for p in pts]
    for (i, ti, _), prev in zip(pts[1:], t):
        if ti < prev:
            raise _bad(i, f"has time {ti:g} s after {prev:g} s", "times that increase down the file (a time "
                                                                "given twice is a step in the thrust)")
    for i, ti, fi in pts:
        if fi < 0 or not math.isfinite(fi) or ti < 0:
            raise _bad(i, f"has the point {ti:g} s, {fi:g} N", "times from 0 and thrusts of 0 N or more")
    if t[0] > 0:
        t, f = [0.0] + t, [0.0] + f
    if not 0 < first.propellant_kg < first.total_kg:
        raise _bad(line, f"gives propellant {first.propellant_kg:g} kg and total {first.total_kg:g} kg",
                   "a propellant mass above 0 and under the motor's total mass (kg)")
    return Motor(first.name, first.diameter_mm, first.length_mm, first.delays, first.propellant_kg, first.total_kg,
                 first.maker, time_s=np.array(t), thrust_n=np.array(f), others=tuple(m.name for m in motors[1:]))



def _is_number(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


def motor_ascent(motor: Motor, burnt_mass_kg: float, cd: float, area_m2: float, source: str = "") -> AscentData:
    """The ascent's tables of a rocket of ``burnt_mass_kg`` (at burnout, casing included) on
    ``motor``, with one ``cd`` on ``area_m2``."""
    t = motor.time_s
    return AscentData(t, motor.thrust_n, burnt_mass_kg + motor.propellant_left(t),
                      (DragTable(0.0, np.array([0.0, 10.0]), np.array([cd, cd]), area_m2),),
                      source or f"motor {motor.name} ({motor.maker})", (motor.burn_s,))
