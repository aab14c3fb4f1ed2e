"""The ascent's tables from an OpenRocket simulation's data branch
(docs/MODEL.md "The ascent's data").

A simulation's ``<flightdata><databranch types="Time,Altitude,...">`` holds one row a time
step, in SI (OpenRocket's file format): what the ascent needs is read by column name, only up to
the APOGEE event, from the first branch (the sustainer's, which carries the whole stack until a
stage separates). The conditions the simulation flew in are read too: its rod's length, angle
from vertical and direction (degrees in the file, the direction 0 = north), its average wind
(m/s, and its direction in radians: the bearing the wind blows from, OpenRocket's east wind
being pi/2, which is also its default where the file gives none), and the launch altitude.
OpenRocket's own apogee (Altitude and Position East/North of launch at APOGEE) is kept to
compare with.

From the columns, :func:`ascent_data` makes what the ascent flies: the drag coefficient of the
drag OpenRocket flew (its Drag force over q A, not its Drag coefficient column, which on some
designs is not the drag it applied), the thrust between rows that lie far apart fitted to the
impulse the rows' velocities show the motor gave, and the body's pitch (CNa and CP against
Mach, CG and moment of inertia against time).

Nothing is guessed: a branch without the columns the ascent needs is named and refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from .ascent import AOA_FITTED_DEG, AscentData, DragTable, Pitch, PitchTable

#: The columns the ascent reads: the table's field, OpenRocket's English name (SI in its files).
COLUMNS = (("time_s", "Time"), ("thrust_n", "Thrust"), ("mass_kg", "Mass"), ("mach", "Mach number"),
           ("cd", "Drag coefficient"), ("area_m2", "Reference area"), ("aoa_rad", "Angle of attack"),
           ("drag_n", "Drag force"), ("density_kgm3", "Air density"), ("pressure_pa", "Air pressure"),
           ("temperature_k", "Air temperature"), ("sound_ms", "Speed of sound"), ("speed_ms", "Total velocity"),
           ("vz_ms", "Vertical velocity"), ("cn", "Normal force coefficient"), ("cp_m", "CP location"),
           ("cg_m", "CG location"), ("inertia_kgm2", "Longitudinal moment of inertia"),
           ("wind_ms", "Wind velocity"), ("wind_from_rad", "Wind direction"), ("roll_rate", "Roll rate"))
REQUIRED = ("time_s", "thrust_n", "mass_kg", "mach", "cd", "area_m2")
#: The events that cut the drag into configurations, or jump the thrust.
CUT_EVENTS = ("stageseparation",)
JUMP_EVENTS = ("ignition", "burnout", "stageseparation", "launchrod")
#: Points at an angle of attack above this (rad) are left out of Cd(Mach): the ascent flies at
#: zero angle of attack, and OpenRocket's Cd at a high one (on the pad in a cross wind, near
#: apogee) is not its Cd there.
AOA_MAX_RAD = math.radians(5.0)
#: OpenRocket's average wind direction where the file gives none (PinkNoiseWindModel: an east wind).
OR_DEFAULT_WIND_FROM_DEG = 90.0
#: OpenRocket's gas constant of air (AtmosphericConditions.R, J/(kg K)): its density is p / (R T).
OR_GAS_CONSTANT = 287.053
#: Rows further apart than this in the burn (s; OpenRocket 1.x writes one a step of at most 0.05 s,
#: its formats 1.0 to 1.4 one every 0.2 to 0.25 s) have the thrust between them fitted to the
#: impulse the rows show; nearer rows are interpolated linearly.
COARSE_ROWS_S = 0.1
#: Each coarse row's thrust is refined into this many pieces.
COARSE_PIECES = 10
#: The normal force is fitted to rows at an angle of attack between these (rad): above the lower,
#: it is written with digits enough to fit; the upper is under the fins' stall (OpenRocket's 20°).
CNA_AOA_RAD = (0.003, math.radians(AOA_FITTED_DEG))
#: The body's lift (sin² of the angle) is fitted where at least three rows lie above this angle (rad).
BODY_LIFT_AOA_RAD = math.radians(5.0)
#: CNa and CP are taken in groups of this many rows, in order of Mach.
CNA_GROUP = 8


@dataclass(frozen=True)
class AscentTable:
    """The data branch's columns the ascent needs, up to apogee (rows of the simulation's time
    steps, SI), the events that cut them, and where they came from."""

    time_s: np.ndarray
    thrust_n: np.ndarray
    mass_kg: np.ndarray
    mach: np.ndarray
    cd: np.ndarray
    area_m2: np.ndarray
    aoa_rad: np.ndarray | None
    events: tuple[tuple[str, float], ...]
    source: str
    columns: tuple[str, ...]
    # the drag OpenRocket flew, and the air it flew it in
    drag_n: np.ndarray | None = None
    density_kgm3: np.ndarray | None = None
    pressure_pa: np.ndarray | None = None
    temperature_k: np.ndarray | None = None
    sound_ms: np.ndarray | None = None
    # the velocities (m/s) the coarse rows' impulses are read from
    speed_ms: np.ndarray | None = None
    vz_ms: np.ndarray | None = None
    # the body's pitch: normal-force coefficient, CP and CG (m behind the nose), moment of inertia
    cn: np.ndarray | None = None
    cp_m: np.ndarray | None = None
    cg_m: np.ndarray | None = None
    inertia_kgm2: np.ndarray | None = None
    # the wind the simulation flew (m/s, and the bearing it blew from, rad), its turbulence in it
    wind_ms: np.ndarray | None = None
    wind_from_rad: np.ndarray | None = None
    roll_rate: np.ndarray | None = None     # rad/s: driftsheet flies no roll, and says so where the rocket rolls

    def column(self, name: str) -> np.ndarray | None:
        """A column the table holds with at least one number, or None."""
        x = getattr(self, name)
        return x if x is not None and np.any(np.isfinite(x)) else None


@dataclass(frozen=True)
class FlownConditions:
    """The conditions an OpenRocket simulation flew in (SI, degrees), and its apogee: altitude
    (m above the launch site) and position (m east and north of the pad; or None where an old
    file gives it only along and across its wind)."""

    rod_length_m: float
    rod_angle_deg: float
    rod_direction_deg: float
    wind_ms: float
    wind_from_deg: float
    launch_alt_m: float
    apogee_m: float
    east_m: float | None
    north_m: float | None
    lateral_m: float | None
    turbulence: float | None = None
    wind_model: str = "average"
    notes: tuple[str, ...] = ()
    extensions: int = 0    # simulation extensions it ran (air brakes, roll control ...), which driftsheet does not fly
    length_m: float | None = None   # the rocket's length at launch (every stage's body), for a moment of inertia


def _float(el, tag, default=None):
    x = el.find(tag) if el is not None else None
    if x is None or x.text is None or not x.text.strip():
        return default
    try:
        return float(x.text.strip())
    except ValueError:
        return default


def branch_rows(sim) -> tuple[list[str], np.ndarray, list[tuple[str, float]]] | None:
    """(column names, rows, events) of a simulation's first data branch, or None. The rows are
    read once for each element (every reader of the branch shares them)."""
    key = id(sim)
    hit = _BRANCHES.get(key)
    if hit is not None and hit[0] is sim:
        return hit[1]
    branch = sim.find("flightdata/databranch")
    if branch is None or not branch.findall("datapoint"):
        got = None
    else:
        types = [t.strip() for t in (branch.get("types") or "").split(",")]
        texts = [p.text or "" for p in branch.findall("datapoint")]
        widths = {t.count(",") + 1 for t in texts}
        if widths == {len(types)}:   # every row full: one conversion for the whole branch
            rows = np.array(",".join(texts).split(","), dtype=float).reshape(len(texts), len(types))
        else:
            rows = np.full((len(texts), len(types)), np.nan)
            for i, t in enumerate(texts):
                vals = [float(v) if v.strip() else math.nan for v in t.split(",")][:len(types)]
                rows[i, :len(vals)] = vals
        events = [(e.get("type") or "", float(e.get("time"))) for e in branch.findall("event") if e.get("time")]
        got = (types, rows, events)
    if len(_BRANCHES) > 64:
        _BRANCHES.clear()
    _BRANCHES[key] = (sim, got)
    return got


#: The branches read lately, by their element (kept with it, so that an id is never taken for another's).
_BRANCHES: dict[int, tuple] = {}


def has_thrust(sim) -> bool:
    """Does the simulation hold a data branch with a thrust column and an apogee?"""
    got = branch_rows(sim)
    return got is not None and "Thrust" in got[0] and any(k == "apogee" for k, _ in got[2])


def _rows(sim) -> tuple[list[str], np.ndarray, list[tuple[str, float]]]:
    """:func:`branch_rows` of a simulation that must have them."""
    got = branch_rows(sim)
    if got is None:
        name = sim.findtext("name") or "simulation"
        raise InputError("design", f"simulation {name!r} holds no data branch (it was not run, or not saved with "
                         "its data)", "a simulation run and saved in OpenRocket, whose data give the ascent")
    return got


def ascent_table(sim, design_name: str = "") -> AscentTable:

    """The ascent's columns of simulation ``sim`` (its XML element), up to apogee."""
    name = sim.findtext("name") or "simulation"
    types, rows, events = _rows(sim)
    col = {t: i for i, t in enumerate(types)}
    missing = [label for key, label in COLUMNS if key in REQUIRED and label not in col]
    if missing:
        raise InputError("design", f"simulation {name!r}'s data have no column " + ", ".join(repr(m) for m in missing),
                         "a data branch with OpenRocket's English columns Time, Thrust, Mass, Mach number, Drag "
                         "coefficient and Reference area (saved in English, with all its data)")
    apogee = next((t for k, t in events if k == "apogee"), None)
    if apogee is None:
        raise InputError("design", f"simulation {name!r}'s data have no APOGEE event", "a simulation flown to apogee")
    t = rows[:, col["Time"]]
    keep = t <= apogee + 1e-9
    get = lambda label: rows[keep, col[label]] if label in col else None
    table: dict[str, Any] = {key: get(label) for key, label in COLUMNS}   # the REQUIRED ones are arrays
    table["thrust_n"] = np.nan_to_num(table["thrust_n"])
    used = tuple(label for _, label in COLUMNS if label in col)
    where = f"{design_name}: " if design_name else ""
    return AscentTable(**table, events=tuple((k, t) for k, t in events if t <= apogee + 1e-9),
                       source=f"{where}simulation {name!r}, data branch "
                              f"{sim.find('flightdata/databranch').get('name')!r}", columns=used)


def flown_conditions(sim, length_m: float | None = None) -> FlownConditions:
    """The rod, wind and site a simulation flew, and its apogee (``length_m``: the rocket's
    length at launch, kept with them)."""
    cond = sim.find("conditions")
    notes = []
    wind = _float(cond, "windaverage", 0.0)
    wdir = _float(cond, "winddirection")
    model = "average"
    if cond is not None:
        w = cond.find("wind[@model='average']")
        if w is not None:
            wind = _float(w, "speed", wind)
            wdir = _float(w, "direction", wdir)
        kind = (cond.findtext("windmodeltype") or "Average").strip().lower()
        if kind not in ("average", ""):
            model = kind
            notes.append(f"the simulation flew OpenRocket's {kind} wind; driftsheet flies its average wind")
    if wdir is None:
        wdir = math.radians(OR_DEFAULT_WIND_FROM_DEG)
    extensions = len(sim.findall("extension"))
    if extensions:
        notes.append(f"the simulation ran {extensions} extension(s) (air brakes, roll control and the like), which "
                     f"driftsheet does not fly")
    types, rows, events = _rows(sim)
    col = {k: i for i, k in enumerate(types)}
    apogee = next(t for k, t in events if k == "apogee")

    def at(label):
        if label not in col:
            return None
        return float(np.interp(apogee, rows[:, col["Time"]], rows[:, col[label]]))

    east, north = at("Position East of launch"), at("Position North of launch")
    if east is None or north is None:   # OpenRocket 12.03 names its x "Position North", beside "parallel to wind"
        east = north = None
    return FlownConditions(_float(cond, "launchrodlength", 1.0), _float(cond, "launchrodangle", 0.0),
                           _float(cond, "launchroddirection", 0.0), wind, math.degrees(wdir) % 360.0,
                           _float(cond, "launchaltitude", 0.0), at("Altitude"), east, north, at("Lateral distance"),
                           _float(cond, "windturbulence"), model, tuple(notes), extensions, length_m)


def _configurations(table: AscentTable):
    """(start s, mask of the rows) of each configuration: a new one at every stage separation."""
    cuts = [0.0] + sorted(t for k, t in table.events if k in CUT_EVENTS)
    for i, start in enumerate(cuts):
        end = cuts[i + 1] if i + 1 < len(cuts) else math.inf
        yield start, (table.time_s >= start) & (table.time_s < end)


def flown_cd(table: AscentTable) -> tuple[np.ndarray, str]:
    """The drag coefficient of each row and where it came from: the drag OpenRocket flew,
    Drag force / (1/2 rho v_a² A), v_a = Mach x the speed of sound and rho its Air density (or
    Air pressure / (R T)), where the branch holds them; else its Drag coefficient column. (Its
    recorded accelerations follow the Drag force; on some designs the Drag coefficient column is
    0.84 to 1.25 times that.)"""
    drag, sound = table.column("drag_n"), table.column("sound_ms")
    rho = table.column("density_kgm3")
    pressure, temperature = table.column("pressure_pa"), table.column("temperature_k")
    if rho is None and pressure is not None and temperature is not None:
        rho = pressure / (OR_GAS_CONSTANT * temperature)
    if drag is None or sound is None or rho is None:
        return table.cd, "Drag coefficient"
    airspeed = table.mach * sound
    with np.errstate(divide="ignore", invalid="ignore"):
        cd = drag / (0.5 * rho * airspeed ** 2 * table.area_m2)
    return np.where(airspeed > 1.0, cd, np.nan), "Drag force / (½ ρ v² A)"


def drag_tables(table: AscentTable) -> tuple[DragTable, ...]:
    """Cd against Mach for each configuration (cut at every stage separation), from the points
    at a small angle of attack (all points where too few are), with the reference area."""
    cd_all, _how = flown_cd(table)
    out: list[DragTable] = []
    for start, seg in _configurations(table):
        ok = seg & np.isfinite(cd_all) & np.isfinite(table.mach) & np.isfinite(table.area_m2) & (cd_all > 0)
        low = ok & (np.abs(table.aoa_rad) <= AOA_MAX_RAD) if table.aoa_rad is not None else ok
        use = low if np.count_nonzero(low) >= 3 else ok
        if not use.any():
            if out:   # a configuration without data: the last one's drag goes on
                continue
            raise InputError("design", f"{table.source}: has no drag coefficient before apogee",
                             "a data branch whose Drag coefficient and Mach number are filled in")
        mach, cd = table.mach[use], cd_all[use]
        order = np.argsort(mach, kind="stable")
        mach, cd = mach[order], cd[order]
        # one Cd per Mach: the mean of the points at the same Mach (boost and coast may both pass it)
        um, inv = np.unique(np.round(mach, 4), return_inverse=True)
        ucd = np.bincount(inv, weights=cd) / np.bincount(inv)
        out.append(DragTable(start, um, ucd, float(np.nanmedian(table.area_m2[use]))))
    return tuple(out)


def pitch_tables(table: AscentTable) -> tuple[PitchTable, ...] | None:
    """The normal force of each configuration, CN = CNa(M) sin(a) + CNb sin²(a) and its moment
    about the nose CN x_cp = CNa(M) x_cp(M) sin(a) + CNb x_b sin²(a): both fitted by least
    squares to the rows at angles of attack a inside CNA_AOA_RAD (the Normal force coefficient,
    and it times the CP location), CNa and CNa x_cp one a group of CNA_GROUP rows in order of
    Mach, CNb and CNb x_b (OpenRocket's body lift, Mach-free) one for the configuration. Where
    the rows give no body lift (none at a large angle, or a fit below zero) it is 0. None where
    the branch holds no such rows."""
    cn, cp, aoa = table.column("cn"), table.column("cp_m"), table.aoa_rad
    if cn is None or cp is None or aoa is None:
        return None
    out: list[PitchTable] = []
    lo, hi = CNA_AOA_RAD
    for start, seg in _configurations(table):
        use = seg & np.isfinite(cn) & np.isfinite(cp) & np.isfinite(aoa) & np.isfinite(table.mach) & \
            (np.abs(aoa) > lo) & (np.abs(aoa) <= hi)
        if np.count_nonzero(use) < 2:
            if out:
                continue
            return None
        order = np.argsort(table.mach[use], kind="stable")
        mach, c, p, a = (x[use][order] for x in (table.mach, cn, cp, np.abs(aoa)))
        groups = np.array_split(np.arange(mach.size), max(1, mach.size // CNA_GROUP))
        sin_a = np.sin(a)
        x = np.zeros((mach.size, len(groups) + 1))
        for j, g in enumerate(groups):
            x[g, j] = sin_a[g]
        x[:, -1] = sin_a ** 2
        body = bool(np.count_nonzero(a > BODY_LIFT_AOA_RAD) >= 3)
        fit = lambda y, cols, x=x: np.linalg.lstsq(x[:, :cols], y, rcond=None)[0]
        force = fit(c, x.shape[1] if body else len(groups))
        if body and force[-1] <= 0:
            body, force = False, fit(c, len(groups))
        moment = fit(c * p, x.shape[1] if body else len(groups))
        cna, cna_x = force[:len(groups)], moment[:len(groups)]
        out.append(PitchTable(start, np.array([np.median(mach[g]) for g in groups]), cna, cna_x / cna,
                              float(force[-1]) if body else 0.0, float(moment[-1] / force[-1]) if body else 0.0))
    return tuple(out)


def _finite(t: np.ndarray, x: np.ndarray | None) -> tuple[np.ndarray, np.ndarray] | None:
    """(times, values) of a column's numbers, or None where it has none."""
    if x is None:
        return None
    ok = np.isfinite(x)
    return (t[ok], x[ok]) if ok.any() else None


def pitch_of(table: AscentTable, length_m: float | None = None) -> tuple[Pitch | None, str]:
    """The body's pitch from the branch: CNa and CP against Mach, CG and the Longitudinal moment
    of inertia against time (where the branch has no moment of inertia, OpenRocket's formats
    1.0 and 1.1, that of a uniform body of ``length_m``: m L²/12). (None, why) where it cannot."""
    tables = pitch_tables(table)
    cg = _finite(table.time_s, table.column("cg_m"))
    if tables is None or cg is None:
        return None, "the data branch gives no normal force, CP and CG at an angle of attack"
    inertia = _finite(table.time_s, table.column("inertia_kgm2"))
    how = "CNa and CP (Normal force coefficient, CP location), CG location, Longitudinal moment of inertia"
    if inertia is None:
        if not length_m:
            return None, "the data branch gives no moment of inertia, and no length of the rocket is known"
        inertia = (table.time_s, table.mass_kg * length_m ** 2 / 12.0)
        how = (f"CNa and CP (Normal force coefficient, CP location), CG location, and the moment of inertia of a "
               f"uniform body of its length {length_m:.3f} m (m L²/12: the branch has none)")
    t = np.union1d(cg[0], inertia[0])
    return Pitch(t, np.interp(t, *cg), np.interp(t, *inertia), tables, how), ""


def coarse_thrust(table: AscentTable, rod_angle_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray, int]:
    """(times, thrust, rows refined): the thrust between rows more than COARSE_ROWS_S apart in
    the burn is the straight line between them plus a parabola, zero at both, sized so that the
    piece's impulse is the one the rows show the motor gave along the flight path,
    m dv + D dt + m g sin(gamma) dt (trapezoidal: v the Total velocity, sin(gamma) its vertical
    share); from lift-off (where the thrust is the weight along the rod) and to burnout (where
    it ends). Rows across a stage's separation or ignition, and where the branch holds no
    velocities or drag force, are left linear."""
    t, T = table.time_s, table.thrust_n
    V, vz, D = table.column("speed_ms"), table.column("vz_ms"), table.column("drag_n")
    if V is None or vz is None or D is None or t.size < 2 or np.max(np.diff(t)) <= COARSE_ROWS_S:
        return t, T, 0
    D, m, g0 = np.nan_to_num(D), table.mass_kg, 9.80665
    liftoff = next((x for k, x in table.events if k == "liftoff"), 0.0)
    burnouts = [x for k, x in table.events if k == "burnout"]
    cuts = [x for k, x in table.events if k in ("stageseparation", "ignition") and x > 0]
    cos_rod = math.cos(math.radians(rod_angle_deg))
    ts, Ts, refined = [t[0]], [T[0]], 0
    pieces = np.arange(1, COARSE_PIECES + 1) / COARSE_PIECES
    for i in range(t.size - 1):
        a, b, Ta, Tb = t[i], t[i + 1], T[i], T[i + 1]
        burnout = next((x for x in burnouts if a < x < b), None)
        if (b - a <= COARSE_ROWS_S or b <= liftoff or (Ta <= 0 and Tb <= 0 and burnout is None)
                or any(a < x <= b for x in cuts) or not (np.isfinite(V[i]) and np.isfinite(V[i + 1]))):
            ts.append(b)
            Ts.append(Tb)
            continue
        refined += 1
        if a < liftoff:   # held on the pad until the thrust is the weight along the rod
            ts.append(liftoff)
            Ts.append(m[i] * g0 * cos_rod)
            a, Ta = liftoff, m[i] * g0 * cos_rod
        end, T_end = (burnout, 0.0) if burnout is not None and Tb <= 0 else (b, Tb)
        sin_g = [vz[j] / V[j] if V[j] > 0.5 else cos_rod for j in (i, i + 1)]
        m_mid = 0.5 * (m[i] + m[i + 1])
        v0 = V[i] if t[i] >= liftoff else 0.0
        impulse = (m_mid * (V[i + 1] - v0) + 0.5 * (D[i] + D[i + 1]) * (b - a)
                   + g0 * m_mid * 0.5 * (sin_g[0] + sin_g[1]) * (b - a))
        dt = end - a
        bump = (impulse - 0.5 * (Ta + T_end) * dt) / dt      # the parabola's mean (N): 6 s (1 - s) has mean 1
        ts += list(a + dt * pieces)
        Ts += list(np.maximum(Ta * (1 - pieces) + T_end * pieces + bump * 6 * pieces * (1 - pieces), 0.0))
        if end < b:
            ts.append(b)
            Ts.append(0.0)
    return np.array(ts), np.array(Ts), refined


def ascent_data(table: AscentTable, length_m: float | None = None, pitch: bool = True,
                rod_angle_deg: float = 0.0) -> AscentData:
    """The ascent's thrust, mass, drag and (``pitch``, where the branch gives it) the body's
    pitch from the data branch's table; ``length_m`` the rocket's length, for a moment of
    inertia where the branch has none."""
    jumps = tuple(sorted(t for k, t in table.events if k in JUMP_EVENTS and t > 0))
    mass = table.mass_kg
    if np.any(~np.isfinite(mass)) or np.any(mass <= 0):
        raise InputError("design", f"{table.source}: gives a mass that is not a positive number before apogee",
                         "a data branch with the Mass filled in")
    t, thrust, _refined = coarse_thrust(table, rod_angle_deg)
    body = pitch_of(table, length_m)[0] if pitch else None
    return AscentData(t, np.maximum(thrust, 0.0), np.interp(t, table.time_s, mass), drag_tables(table),
                      table.source, jumps, body)
