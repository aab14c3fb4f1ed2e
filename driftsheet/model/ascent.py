"""The ascent: a flight in three dimensions from the pad to apogee (docs/MODEL.md "The ascent").

On the rod the rocket moves along it (every force projected on the rod's axis; it does not
move until the thrust beats the weight along the rod). Off the rod, with r the position (east,
north, up, m from the pad), v the velocity over the ground, w(z) the wind (the air's velocity,
east and north), v_a = v - w(z) the airspeed and u = v_a / |v_a|:

    m dv/dt = T(t) b - D u + N - m g z^,   D = q Cd(M) A,   q = 1/2 rho(z) |v_a|²,

with b the body's axis. How b follows the airspeed is the weathercocking, flown one of two ways:

- **dynamic** (``AscentData.pitch`` given): the body turns as a rigid body in pitch about its
  CG, as OpenRocket's and RocketPy's six degrees of freedom turn it (no roll). The normal force
  N = -q A CNa(M) (u - (u.b) b) (magnitude q A CNa sin(alpha), pushing the rocket the way the
  air crosses it) acts at the centre of pressure, d = x_cp - x_cg behind the CG, so that

      I(t) dW/dt = q A CNa d (b x u) - 1/2 rho |v_a| A CNa d² W,   db/dt = W x b,

  W the pitch rate (a vector across b), I the longitudinal moment of inertia: a restoring
  moment toward the airspeed, and the damping the pitching adds to the airspeed at the CP.
- **instant**: b = u at every moment (zero angle of attack, N = 0): the rocket turns into the
  wind the moment it leaves the rod.

M = |v_a| / a(z), a the speed of sound sqrt(1.4 R T(z)) of the book's atmosphere (the density
law's own temperature T0 - L h, docs/MODEL.md "Density law"). The flight ends at apogee, where
the vertical velocity changes sign.

Everything is vectorised over passes: the same tables for every pass, each pass in its own
winds (``winds(z_agl_m, t) -> (east, north)`` m/s, arrays of the passes). The steps are common
to all passes (classical RK4): fine while the rocket is on the rod and while the motor burns,
coarser in the coast, cut at every event of the tables (ignition, burnout, a stage's
separation), so a jump in thrust never falls inside a step; and, flying the pitch, never more
than ``PITCH_STEP`` radians of the fastest pass's pitch oscillation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

#: The ratio of specific heats of dry air (speed of sound a = sqrt(gamma R T)).
GAMMA_AIR = 1.4
#: Time steps (s): on the rod, while the motor burns, in the coast (docs/MODEL.md "The ascent";
#: tests/model/test_ascent.py checks that halving them moves apogee by under 0.01 %).
DT_ROD_S, DT_BURN_S, DT_COAST_S = 0.01, 0.05, 0.1
#: No ascent of a rocket driftsheet flies lasts longer than this (s): a flight still climbing
#: then is refused (the tables are not a rocket's).
MAX_ASCENT_S = 600.0
#: Where in a step its first and last slopes are taken (a fraction of the step from its ends).
EDGE = 1e-9
#: Flying the pitch, a step covers at most this many radians of the fastest pass's pitch motion
#: (its natural frequency plus its damping rate; tests/model/test_ascent.py checks that halving it
#: moves apogee by under 0.1 %).
PITCH_STEP = 1.0
#: The angle of attack (deg) up to which the body's normal force is linear in it, as fitted to a
#: data branch's rows (under the fins' stall, 20° in OpenRocket): a rocket that leaves its rod at
#: more, in a cross wind too strong for its speed, flies the model's extrapolation, and is warned of.
AOA_FITTED_DEG = 15.0
#: The weathercocking flown: the body's own pitch dynamics, or along the airspeed at once.
DYNAMIC, INSTANT = "dynamic", "instant"


@dataclass(frozen=True)
class DragTable:
    """Cd against Mach (zero angle of attack) and the reference area (m²) it goes with, from
    ``start_s`` (s after ignition) until the next table's start: one table per configuration
    (a stage drops and the drag changes)."""

    start_s: float
    mach: np.ndarray
    cd: np.ndarray
    area_m2: float

    def cd_at(self, mach: np.ndarray) -> np.ndarray:
        """Cd at Mach numbers ``mach`` (linear between the table's points, its ends held)."""
        return np.interp(mach, self.mach, self.cd)


@dataclass(frozen=True)
class PitchTable:
    """One configuration's normal force, from ``start_s`` (s after ignition) until the next
    table's start: CN = CNa(M) sin(alpha) + CNb sin²(alpha) (on its drag table's reference
    area), the first part (the fins' and the nose's, per radian) at its centre of pressure
    ``cp_m`` against Mach, the second (the body's lift at an angle, Galejs's, as OpenRocket has
    it) at ``body_cp_m``; centres in m behind the nose."""

    start_s: float
    mach: np.ndarray
    cn_alpha: np.ndarray
    cp_m: np.ndarray
    body_cn: float = 0.0
    body_cp_m: float = 0.0


@dataclass(frozen=True)
class Pitch:
    """What the body's weathercocking needs: its CG (m behind the nose) and longitudinal moment
    of inertia about the CG (kg m²) against time (s after ignition), and its CNa and CP, one
    table a configuration. ``source`` says where they came from. ``damping`` scales the pitch
    damping 1/2 rho |v_a| A CNa d² (the normal force the pitching adds at the one CP): a body
    whose nose and fins each damp at their own distance from the CG damps by sum CNa_i d_i²,
    more than the lumped CNa d² (RocketPy flies that; docs/MODEL.md "The ascent")."""

    time_s: np.ndarray
    cg_m: np.ndarray
    inertia_kgm2: np.ndarray
    tables: tuple[PitchTable, ...]
    source: str = ""
    damping: float = 1.0

    def __post_init__(self):
        if not self.tables:
            raise ValueError("the pitch needs a table of CNa and CP")
        if not (math.isfinite(self.damping) and self.damping >= 0):
            raise ValueError("the pitch damping's scale must be a number of at least 0")
        inertia = np.asarray(self.inertia_kgm2, dtype=float)
        if inertia.size < 1 or np.any(~np.isfinite(inertia)) or np.any(inertia <= 0):
            raise ValueError("the moment of inertia must be a positive number at every time")

    def table_at(self, t: float) -> PitchTable:
        return in_force(self.tables, t)


@dataclass(frozen=True)
class AscentData:
    """What the ascent needs of the rocket: thrust (N) and mass (kg) against time (s after
    ignition), and its drag tables. ``source`` says where they came from."""

    time_s: np.ndarray
    thrust_n: np.ndarray
    mass_kg: np.ndarray
    drag: tuple[DragTable, ...]
    source: str = ""
    events_s: tuple[float, ...] = ()   # times where thrust, mass or the drag jump (burnout, separation)
    pitch: Pitch | None = None         # the body's weathercocking; None: along the airspeed at once

    def __post_init__(self):
        t = np.asarray(self.time_s, dtype=float)
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) < 0):
            raise ValueError("the ascent tables need at least two times, in order")
        if not self.drag:
            raise ValueError("the ascent needs a drag table")

    @property
    def burn_end_s(self) -> float:
        """The last time the thrust is above zero (s)."""
        on = np.nonzero(np.asarray(self.thrust_n) > 0)[0]
        return float(self.time_s[on[-1]]) if on.size else 0.0


    def mass_at(self, t: float) -> float:
        return float(np.interp(t, self.time_s, self.mass_kg))

    def drag_at(self, t: float) -> DragTable:
        return in_force(self.drag, t)


def in_force(tables, t: float):
    """The configuration's table in force at ``t`` (s): the last to start by then (the first before any)."""
    table = tables[0]
    for d in tables[1:]:
        if t >= d.start_s:
            table = d
    return table


@dataclass(frozen=True)
class Rod:
    """The launch rod (or rail): its length (m), its tilt from vertical (deg) and the bearing
    its top leans toward (deg true)."""

    length_m: float
    tilt_deg: float = 0.0
    bearing_deg: float = 0.0

    @property
    def axis(self) -> np.ndarray:
        """The rod's unit vector (east, north, up)."""
        th, b = math.radians(self.tilt_deg), math.radians(self.bearing_deg)
        return np.array([math.sin(th) * math.sin(b), math.sin(th) * math.cos(b), math.cos(th)])


@dataclass(frozen=True)
class Atmosphere:
    """The book's density law and its temperature (docs/MODEL.md "Density law"): heights in
    m above the launch site, the site ``site_m`` above sea level."""

    rho0: float
    temp0_k: float
    lapse_k_per_m: float
    gas_constant: float
    gravity: float
    site_m: float = 0.0

    @classmethod
    def from_inputs(cls, inp) -> "Atmosphere":
        from ..units import FT
        return cls(inp.density0, inp.temp0_k, inp.lapse_k_per_km / 1000.0, inp.gas_constant, inp.gravity,
                   inp.launch_alt_ft * FT)

    def temperature(self, z_agl_m):
        return self.temp0_k - self.lapse_k_per_m * (np.asarray(z_agl_m) + self.site_m)

    def density(self, z_agl_m):
        h = np.asarray(z_agl_m) + self.site_m
        if self.lapse_k_per_m == 0.0:
            return self.rho0 * np.exp(-self.gravity * h / (self.gas_constant * self.temp0_k))
        ratio = np.maximum((self.temp0_k - self.lapse_k_per_m * h) / self.temp0_k, 1e-6)
        return self.rho0 * ratio ** (self.gravity / (self.lapse_k_per_m * self.gas_constant) - 1.0)

    def sound_speed(self, z_agl_m):
        return np.sqrt(GAMMA_AIR * self.gas_constant * np.maximum(self.temperature(z_agl_m), 1.0))


#: Winds along the flight: (z m above the site, t s) -> (east, north) m/s, one per pass.
Winds = Callable[[np.ndarray, float], tuple[np.ndarray, np.ndarray]]


def calm(z: np.ndarray, _t: float) -> tuple[np.ndarray, np.ndarray]:
    return np.zeros_like(z), np.zeros_like(z)


def constant_wind(speed_ms: float, from_deg: float) -> Winds:
    """A wind of ``speed_ms`` from ``from_deg`` (deg true) at every height."""
    e, n = -speed_ms * math.sin(math.radians(from_deg)), -speed_ms * math.cos(math.radians(from_deg))
    return lambda z, _t: (np.full_like(z, e), np.full_like(z, n))


@dataclass
class Apogee:
    """Where each pass's ascent ends: altitude (m above the site), east and north of the pad
    (m), the time (s after ignition), and the speed there (m/s over the ground); arrays of
    the passes. ``rod_exit_ms``: the speed leaving the rod."""

    altitude_m: np.ndarray
    east_m: np.ndarray
    north_m: np.ndarray
    time_s: np.ndarray
    speed_ms: np.ndarray
    rod_exit_ms: np.ndarray
    # with ``keep_track``, pass 0 at each step's end: t (s), z, e, n (m); flying the pitch, also
    # aoa_e, aoa_n, aoa_u: the body's axis less the airspeed's direction (at small angles the
    # angle of attack's east, north and up parts, rad)
    track: dict = field(default_factory=dict)
    # the angle (deg) between the rod and the airspeed as each pass leaves the rod: its angle of
    # attack there (the cross wind over the speed)
    rod_exit_aoa_deg: np.ndarray | None = None

    @property
    def offset_m(self) -> np.ndarray:
        return np.hypot(self.east_m, self.north_m)

    @property
    def bearing_deg(self) -> np.ndarray:
        return np.degrees(np.arctan2(self.east_m, self.north_m)) % 360.0


class AscentError(ValueError):
    """An ascent that cannot be flown (the rocket never leaves the pad, never reaches apogee)."""


def _time_grid(data: AscentData, rod_time_s: float, t_end: float):
    """The step times: fine on the rod and while the motor burns, coarse in the coast, with
    every table time during the burn and every event a step boundary."""
    burn = data.burn_end_s
    times = np.asarray(data.time_s, dtype=float)
    after = times[times > burn]
    last = float(after[0]) if after.size else burn   # the thrust's last piece ends here
    cuts = sorted({0.0, rod_time_s, burn, last, *[e for e in data.events_s if 0 < e < t_end],
                   *[d.start_s for d in data.drag if 0 < d.start_s < t_end],
                   *[float(t) for t in times if 0 < t <= last]})
    grid = [0.0]
    for a, b in zip(cuts, cuts[1:] + [t_end]):
        if b <= a:
            continue
        dt = DT_ROD_S if b <= rod_time_s + 1e-12 else (DT_BURN_S if b <= last + 1e-12 else DT_COAST_S)
        k = max(1, math.ceil((b - a) / dt - 1e-9))
        grid += list(a + (b - a) * np.arange(1, k + 1) / k)
    return np.array(grid)


def _cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> np.ndarray:
    """a x b of 3 x passes arrays, into ``out``."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


def fly(data: AscentData, rod: "Rod | list[Rod]", atmosphere: Atmosphere, winds: Winds = calm, passes: int = 1,
        keep_track: bool = False) -> Apogee:
    """Fly ``passes`` ascents from the pad to apogee, each in its own ``winds`` (and, given a
    list of rods, each off its own rod): the body's pitch dynamics where ``data.pitch`` is
    given, along the airspeed at once where it is None."""
    if isinstance(rod, Rod):
        axis = rod.axis[:, None]                                          # 3 x 1: every pass the same
        length: float | np.ndarray = rod.length_m

    else:
        if len(rod) != passes:
            raise ValueError("one rod a pass")
        axis = np.stack([r.axis for r in rod], axis=1)                     # 3 x passes
        length = np.array([r.length_m for r in rod])
        rod = max(rod, key=lambda r: r.length_m / r.axis[2])              # the slowest up its rod: the fine steps cover it
    g = atmosphere.gravity
    pitch = data.pitch
    on_rod = np.ones(passes, dtype=bool)
    done = np.zeros(passes, dtype=bool)
    out = {k: np.full(passes, np.nan) for k in ("z", "e", "n", "t", "v", "rod", "aoa")}
    thrust_max = float(np.max(data.thrust_n))
    if thrust_max <= data.mass_at(0.0) * g * float(axis[2].min()):
        raise AscentError(f"the thrust (at most {thrust_max:,.1f} N) never lifts the rocket's "
                          f"{data.mass_at(0.0) * g:,.1f} N off the rod")
    # the state, one row a component: position, velocity; flying the pitch, the body's axis and
    # its pitch rate too
    state = np.zeros((12 if pitch is not None else 6, passes))
    if pitch is not None:
        state[6:9] = axis
    spare = np.empty((3, passes))

    def slopes(t, st, rod_mask, table, ptable, want_rate=False):
        """The state's time derivative, and (``want_rate``) the fastest rate of the pitch motion
        (rad/s) of the passes still climbing."""
        p, v = st[0:3], st[3:6]
        T = np.interp(t, data.time_s, data.thrust_n, left=0.0, right=0.0)
        m = np.interp(t, data.time_s, data.mass_kg)
        z = p[2]
        we, wn = winds(z, t if np.ndim(t) == 0 else float(np.min(t)))
        va = v.copy()
        va[0] -= we
        va[1] -= wn
        speed = np.sqrt(va[0] * va[0] + va[1] * va[1] + va[2] * va[2])
        mach = speed / atmosphere.sound_speed(z)
        qa = 0.5 * atmosphere.density(z) * speed * table.area_m2        # q A / |v_a|, N s/m
        drag = qa * table.cd_at(mach)                                    # D / |v_a|
        moving = speed > 1e-9
        safe = np.where(moving, speed, 1.0)
        out_ = np.empty_like(st)
        out_[0:3] = v
        fast = 0.0
        if pitch is None:   # along the airspeed (along the rod where the air is still)
            out_[3:6] = (T * np.where(moving, va / safe, axis) - drag * va) / m
        else:
            b, w = st[6:9], st[9:12]
            u = va / safe                                                 # 0 where the air is still: no moment
            cn = np.interp(mach, ptable.mach, ptable.cn_alpha)
            cg = np.interp(t, pitch.time_s, pitch.cg_m)
            d = np.interp(mach, ptable.mach, ptable.cp_m) - cg
            inertia = np.interp(t, pitch.time_s, pitch.inertia_kgm2)
            turn = _cross(b, u, spare)                                    # |b x u| = sin(alpha)
            sin_a = np.sqrt(turn[0] * turn[0] + turn[1] * turn[1] + turn[2] * turn[2])
            across = va - (va[0] * b[0] + va[1] * b[1] + va[2] * b[2]) * b   # |v_a| (u - (u.b) b)
            body = ptable.body_cn * sin_a                                 # CNb sin(alpha): the body's lift, per sin
            out_[3:6] = (T * b - drag * va - qa * (cn + body) * across) / m
            stiff = qa * speed * cn * d                                   # q A CNa d, N m/rad
            damp = pitch.damping * qa * cn * d * d                        # 1/2 rho |v_a| A CNa d², N m s
            moment = stiff + qa * speed * body * (ptable.body_cp_m - cg)
            out_[9:12] = (moment * turn - damp * w) / inertia
            _cross(w, b, out_[6:9])
            if want_rate and not done.all():
                rate = np.sqrt(np.abs(stiff) / inertia) + damp / (2.0 * inertia)
                fast = float(np.max(rate[~done]))
            if rod_mask.any():
                out_[6:12, rod_mask] = 0.0
        out_[5] -= g
        if rod_mask.any():   # on the rod: thrust along it, every force projected on its axis
            a_rod = (T * axis - drag * va) / m
            a_rod[2] -= g
            along = (axis * a_rod).sum(0)
            s_dot = (axis * v).sum(0)
            along = np.where((along < 0) & (s_dot <= 0), 0.0, along)   # held on the pad until the thrust lifts it
            out_[3:6] = np.where(rod_mask, axis * along, out_[3:6])
        return out_, fast

    def rk4(t0, h, st, rod_mask, table, ptable):
        """One classical Runge-Kutta step of ``h`` (s, a number or one a pass). Its ends are
        taken just inside it: a table's jump on a step boundary (burnout) belongs to one side.
        The body's axis is kept a unit vector and its pitch rate across it."""
        k1, fast1 = slopes(t0 + EDGE * h, st, rod_mask, table, ptable, True)
        k2, _ = slopes(t0 + h / 2, st + h / 2 * k1, rod_mask, table, ptable)
        k3, _ = slopes(t0 + h / 2, st + h / 2 * k2, rod_mask, table, ptable)
        k4, fast4 = slopes(t0 + h - EDGE * h, st + h * k3, rod_mask, table, ptable, True)
        new = st + h / 6 * (k1 + 2 * (k2 + k3) + k4)
        if pitch is not None:
            b, w = new[6:9], new[9:12]
            b /= np.sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2])
            w -= (w[0] * b[0] + w[1] * b[1] + w[2] * b[2]) * b
        return new, max(fast1, fast4)

    # a first guess of the time on the rod, from the mean thrust: the fine steps cover it
    grid = _time_grid(data, _rod_time_guess(data, rod, g), MAX_ASCENT_S)
    track = {"t": [0.0], "z": [0.0], "e": [0.0], "n": [0.0]} if keep_track else {}
    if keep_track and pitch is not None:
        track.update(aoa_e=[0.0], aoa_n=[0.0], aoa_u=[0.0])

    def keep(t1):
        """Pass 0's point at ``t1`` on the track."""
        for key, i in (("z", 2), ("e", 0), ("n", 1)):
            track[key].append(float(state[i, 0]))
        track["t"].append(t1)
        if pitch is not None:
            we, wn = winds(state[2], t1)    # every pass's (a pass's winds may be its own), pass 0's taken
            va = state[3:6, 0] - np.array([float(we[0]), float(wn[0]), 0.0])
            speed = float(np.sqrt(va @ va))
            off = state[6:9, 0] - (va / speed if speed > 1e-9 else state[6:9, 0])
            for key, x in zip(("aoa_e", "aoa_n", "aoa_u"), off):
                track[key].append(float(x))
    fast, t0 = 0.0, 0.0
    for t_cut in grid[1:]:
        while t0 < t_cut:
            # equal steps to the next cut, each within PITCH_STEP of the fastest pitch motion
            k = max(1, math.ceil((t_cut - t0) * fast / PITCH_STEP - 1e-9))
            t1 = t_cut if k == 1 else t0 + (t_cut - t0) / k
            h = t1 - t0
            table = data.drag_at(t0 + EDGE * h)
            ptable = pitch.table_at(t0 + EDGE * h) if pitch is not None else None
            new, fast = rk4(t0, h, state, on_rod, table, ptable)
            pos, vel = state[0:3], state[3:6]
            along_rod = (axis * new[0:3]).sum(0)
            leaving = on_rod & (along_rod >= length)
            if leaving.any():   # off the rod inside the step: on it to the rod's end, then free for the rest
                s0 = (axis * pos).sum(0)
                f = np.clip((length - s0) / np.where(along_rod > s0, along_rod - s0, 1.0), 0.0, 1.0)
                f = np.where(leaving, f, 1.0)
                exit_state = state.copy()
                exit_state[0:6] += f * (new[0:6] - state[0:6])      # the body still along the rod
                out["rod"][leaving] = np.sqrt((exit_state[3:6, leaving] ** 2).sum(0))
                we, wn = winds(exit_state[2], t0 + float(np.min(f[leaving])) * h)
                va = exit_state[3:6] - np.stack([we, wn, np.zeros(passes)])
                along = (axis * va).sum(0) / np.maximum(np.sqrt((va * va).sum(0)), 1e-12)
                out["aoa"][leaving] = np.degrees(np.arccos(np.clip(along, -1.0, 1.0)))[leaving]
                # every pass steps (the others by nothing), so that the winds see each pass as itself
                free, fast_free = rk4(t0 + f * h, (1.0 - f) * h, exit_state, np.zeros(passes, dtype=bool), table,
                                      ptable)
                new = np.where(leaving, free, new)
                fast = max(fast, fast_free)
                on_rod &= ~leaving
            new_vel = new[3:6]
            # apogee: the vertical velocity turns negative (off the rod, after lift-off)
            crossing = ~done & ~on_rod & (vel[2] > 0) & (new_vel[2] <= 0)
            if crossing.any():
                frac = vel[2, crossing] / (vel[2, crossing] - new_vel[2, crossing])   # vz linear in the step
                tau = frac * h
                # the height of the vertical motion's apex (vz linear: a parabola), the rest linear
                out["z"][crossing] = pos[2, crossing] + 0.5 * vel[2, crossing] * tau
                for key, i in (("e", 0), ("n", 1)):
                    out[key][crossing] = pos[i, crossing] + frac * (new[i, crossing] - pos[i, crossing])
                out["t"][crossing] = t0 + tau
                vh = vel[:2, crossing] + frac * (new_vel[:2, crossing] - vel[:2, crossing])
                out["v"][crossing] = np.hypot(vh[0], vh[1])
                done |= crossing
            state, t0 = new, t1
            if keep_track:
                keep(t1)
            if done.all():
                return Apogee(out["z"], out["e"], out["n"], out["t"], out["v"], out["rod"],
                              {k: np.array(v) for k, v in track.items()}, out["aoa"])
            if on_rod.any() and t1 > max(float(data.time_s[-1]), data.burn_end_s) + 1.0:
                raise AscentError("the rocket never leaves the rod")
    raise AscentError(f"no apogee within {MAX_ASCENT_S:.0f} s of ignition")


def _rod_time_guess(data: AscentData, rod: Rod, g: float) -> float:
    """About how long the rocket takes up the rod (s), from the thrust table with no drag: the
    fine steps of the grid cover it (they are a matter of accuracy, not of the result's
    definition)."""
    t = np.linspace(0.0, max(data.burn_end_s, float(data.time_s[-1])), 2001)
    thrust = np.interp(t, data.time_s, data.thrust_n, left=0.0, right=0.0)
    mass = np.interp(t, data.time_s, data.mass_kg)
    a = np.maximum(thrust / mass - g * rod.axis[2], 0.0)
    dt = t[1] - t[0]
    v = np.cumsum(a) * dt
    s = np.cumsum(v) * dt
    i = int(np.searchsorted(s, rod.length_m))
    return float(t[min(i, t.size - 1)]) * 1.5 + 0.01
