"""The rocket from its OpenRocket design (docs/MODEL.md "The rocket from its design file").

From the design's XML tree (lengths and masses in SI, angles in radians; OpenRocket's own
file format): the sustainer's body length (the nose cone, body tubes and transitions along its
axis), its largest diameter, the area of one fin (trapezoidal, elliptical or free-form, from
its own geometry), every parachute's diameter, Cd and deployment, and its streamers. A stored
simulation with data gives the apogee, the mass at apogee (the mass column at the APOGEE event,
burnt motor included) and the position at apogee, with the wind that simulation used.
Nothing is guessed: what the file does not hold is left for the user and said so.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import InputError
from ..units import FT, INCH
from .plane import signed_area

AUTO_CD = 0.8        # OpenRocket's parachute Cd when the file says "auto"
APOGEE_EVENTS = ("apogee", "ejection")   # deployments at (or about) apogee
EXTERNAL = ("nosecone", "bodytube", "transition")
FINSETS = ("trapezoidfinset", "ellipticalfinset", "freeformfinset")


@dataclass(frozen=True)
class Chute:
    name: str
    diameter_m: float
    cd: float
    cd_auto: bool
    event: str
    altitude_m: float | None   # the deployment altitude (event "altitude"), m above the launch site


@dataclass(frozen=True)
class Simulation:
    name: str
    has_data: bool
    apogee_m: float | None = None
    mass_kg: float | None = None
    east_m: float | None = None
    north_m: float | None = None
    descent_s: float | None = None
    wind_ms: float | None = None
    wind_dir_deg: float | None = None
    chutes: tuple[Chute, ...] | None = None   # the chutes as this simulation deploys them (RockSim), else the design's
    notes: tuple[str, ...] = ()
    apogee_source: str = "Altitude at the APOGEE event"


@dataclass
class Design:
    name: str
    creator: str
    body_length_m: float
    diameter_m: float
    fin_area_m2: float
    chutes: list[Chute]
    streamers: list[tuple[str, float]]          # (name, drag area Cd x length x width, m²)
    simulations: list[Simulation]
    sources: dict[str, str] = field(default_factory=dict)   # input key -> where it came from
    notes: list[str] = field(default_factory=list)
    elements: dict[str, str] = field(default_factory=lambda: dict(ORK_ELEMENTS))   # what each value is read from


#: Where each imported value comes from in an OpenRocket design (RockSim names its own).
ORK_ELEMENTS = {"length": "nose cone, body tubes and transitions of the sustainer (<length>)",
                "diameter": "the largest <radius> x 2", "fin": "the fin set's own geometry",
                "chute_diameter": "<diameter>", "cd": "<cd>", "altitude": "<deployaltitude>"}


def _num(el, tag: str) -> float | None:
    x = el.find(tag)
    if x is None or x.text is None:
        return None
    t = x.text.strip()
    if t.lower() == "auto":
        return None
    try:
        return float(t)
    except ValueError:
        raise InputError(tag, f"gives <{tag}> as {t!r} in <{el.tag}> {el.findtext('name') or ''!r}",
                         "a number (OpenRocket writes SI units)") from None


def _fin_area(fs) -> float:
    """The area (m²) of one fin of a fin set, from its own geometry."""
    if fs.tag == "trapezoidfinset":
        root, tip, h = (_num(fs, k) or 0.0 for k in ("rootchord", "tipchord", "height"))
        return 0.5 * (root + tip) * h
    if fs.tag == "ellipticalfinset":
        return math.pi / 4.0 * (_num(fs, "rootchord") or 0.0) * (_num(fs, "height") or 0.0)
    pts = [(float(p.get("x")), float(p.get("y"))) for p in fs.iter("point")]
    return abs(signed_area(pts))


def _children(el):
    sub = el.find("subcomponents")
    return list(sub) if sub is not None else []


def read_design(root) -> Design:
    """A :class:`Design` from the root ``<openrocket>`` element."""
    if root.tag != "openrocket":
        raise InputError("design", f"has the root element <{root.tag}>", "an OpenRocket design (<openrocket>) or a RockSim one (<RockSimDocument>)")
    rocket = root.find("rocket")
    if rocket is None:
        raise InputError("design", "has no <rocket>", "an OpenRocket design with a rocket")
    stages = [s for s in _children(rocket) if s.tag == "stage"]
    if not stages:
        raise InputError("design", "has no stage", "a rocket with at least one stage")
    notes = []
    if len(stages) > 1:
        notes.append(f"{len(stages)} stages: the sustainer (the first, top stage) is read; the boosters' descent is "
                     f"not this one")
    sustainer = stages[0]
    if any(el.tag in ("podset", "parallelstage") for el in sustainer.iter()):
        raise InputError("design", "has pods or parallel boosters", "a single-axis rocket (pods cannot be mapped "
                         "onto one body)")
    length, radii, fins = 0.0, [], []
    for comp in _children(sustainer):
        if comp.tag in EXTERNAL:
            length += _num(comp, "length") or 0.0
            radii += [r for r in (_num(comp, t) for t in ("radius", "aftradius", "foreradius")) if r]
    if not radii:
        raise InputError("design", "gives no numeric radius for any body tube, nose cone or transition",
                         "at least one diameter that is not 'auto'")
    chutes, streamers = [], []
    for el in sustainer.iter():
        if el.tag in FINSETS:
            fins.append((el.findtext("name") or el.tag, _fin_area(el)))
        elif el.tag == "parachute":
            cd = _num(el, "cd")
            name = el.findtext("name") or "parachute"
            event = (el.findtext("deployevent") or "ejection").strip().lower()
            diameter = _num(el, "diameter")
            altitude = _num(el, "deployaltitude") if event == "altitude" else None
            if not diameter or diameter <= 0:
                raise InputError("design", f"gives parachute {name!r} no diameter", "its <diameter> in metres")
            if event == "altitude" and (altitude is None or altitude < 0):
                raise InputError("design", f"deploys parachute {name!r} at an altitude without a <deployaltitude>",
                                 "its deployment altitude in metres above the launch site")
            chutes.append(Chute(name, diameter, AUTO_CD if cd is None else cd, cd is None, event, altitude))
        elif el.tag == "streamer":
            cd = _num(el, "cd")
            area = (_num(el, "striplength") or 0.0) * (_num(el, "stripwidth") or 0.0)
            streamers.append((el.findtext("name") or "streamer", area * (cd if cd is not None else AUTO_CD)))
    if any(c.cd_auto for c in chutes):
        notes.append(f"Cd 'auto' read as OpenRocket's {AUTO_CD}")
    if len(fins) > 1:
        notes.append(f"{len(fins)} fin sets: the largest fin ({max(fins, key=lambda f: f[1])[0]}) is taken")
    sims = [_simulation(s) for s in root.iter("simulation")]
    creator = root.get("creator") or "OpenRocket"
    return Design(rocket.findtext("name") or "rocket", creator, length, 2 * max(radii),
                  max((a for _, a in fins), default=0.0), chutes, streamers, sims, notes=notes)


def _simulation(sim) -> Simulation:
    name = sim.findtext("name") or "simulation"
    cond = sim.find("conditions")
    wind = wdir = None
    if cond is not None:
        wind = _num(cond, "windaverage")
        w = cond.find("wind")
        if w is not None:
            wind = _num(w, "speed") if _num(w, "speed") is not None else wind
            d = _num(w, "direction")
            wdir = math.degrees(d) % 360 if d is not None else None
    branch = sim.find("flightdata/databranch")
    if branch is None or not branch.findall("datapoint"):
        return Simulation(name, False, wind_ms=wind, wind_dir_deg=wdir)
    types = [t.strip() for t in (branch.get("types") or "").split(",")]
    rows = [[float(v) for v in p.text.split(",")] for p in branch.findall("datapoint")]
    col = {t: i for i, t in enumerate(types)}
    if "Time" not in col or "Altitude" not in col:
        raise InputError("design", f"names simulation {name!r}'s data columns "
                         + ", ".join(repr(t) for t in types[:3]) + ", not OpenRocket's English 'Time' and 'Altitude' "
                         "(saved in another language?)",
                         "a design saved by OpenRocket in English (Preferences > General > Language), whose "
                         "columns driftsheet can tell apart; it never guesses which column is which")
    apogee = next((float(e.get("time")) for e in branch.findall("event") if e.get("type") == "apogee"), None)
    ground = next((float(e.get("time")) for e in branch.findall("event") if e.get("type") == "groundhit"), None)
    if apogee is None:
        return Simulation(name, False, wind_ms=wind, wind_dir_deg=wdir)
    t = [r[col["Time"]] for r in rows]

    def at(column: str) -> float | None:
        if column not in col:
            return None
        ys = [r[col[column]] for r in rows]
        for i in range(1, len(t)):
            if t[i] >= apogee:
                f = 0.0 if t[i] == t[i - 1] else (apogee - t[i - 1]) / (t[i] - t[i - 1])
                return ys[i - 1] + f * (ys[i] - ys[i - 1])
        return ys[-1]

    return Simulation(name, True, at("Altitude"), at("Mass"), at("Position East of launch"),
                      at("Position North of launch"), (ground - apogee) if ground is not None else None, wind, wdir)


def design_inputs(d: Design, sim: Simulation | None) -> tuple[dict, dict, list[str]]:
    """The book's rocket and descent inputs from ``d`` (and ``sim``): values by key, where
    each came from, and notes."""
    notes = list(dict.fromkeys(list(d.notes) + list(sim.notes if sim is not None else ())))
    chutes = list(sim.chutes) if sim is not None and sim.chutes is not None else d.chutes
    if not chutes:
        raise InputError("design", "has no parachute", "a design with at least one parachute (a streamer alone is "
                         "not mapped: driftsheet flies chutes)")
    early = [c for c in chutes if c.event in APOGEE_EVENTS]
    late = [c for c in chutes if c.event == "altitude"]
    other = [c for c in chutes if c not in early and c not in late]
    if other:
        raise InputError("design", f"deploys {other[0].name!r} on '{other[0].event}'",
                         "parachutes deployed at apogee (or ejection) or at an altitude")
    if len(early) > 1 or len(late) > 1:
        raise InputError("design", "has a cluster of parachutes opening together",
                         "one parachute at apogee and at most one at an altitude")
    v: dict = dict(body_length_in=d.body_length_m / INCH, body_diameter_in=d.diameter_m / INCH,
                   fin_area_sqin=d.fin_area_m2 / INCH ** 2)
    el = d.elements
    src = {"body_length_in": el["length"], "body_diameter_in": el["diameter"], "fin_area_sqin": el["fin"]}
    if late:
        main = late[0]
        v.update(main_diameter_in=main.diameter_m / INCH, main_cd=main.cd, main_ft=main.altitude_m / FT)
        src.update(main_diameter_in=f"parachute {main.name!r} {el['chute_diameter']}", main_cd=f"parachute {main.name!r} {el['cd']}",
                   main_ft=f"parachute {main.name!r} {el['altitude']}")
        if early:
            dro = early[0]
            v.update(drogue_diameter_in=dro.diameter_m / INCH, drogue_cd=dro.cd)
            src.update(drogue_diameter_in=f"parachute {dro.name!r} {el['chute_diameter']}", drogue_cd=f"parachute {dro.name!r} {el['cd']}")
        else:
            v.update(drogue_diameter_in=0.0)
            src.update(drogue_diameter_in="no parachute opens at apogee")
    else:   # one chute at apogee: a motor-ejection flight, the main at apogee
        main = early[0]
        v.update(main_diameter_in=main.diameter_m / INCH, main_cd=main.cd, drogue_diameter_in=0.0)
        src.update(main_diameter_in=f"parachute {main.name!r} {el['chute_diameter']}", main_cd=f"parachute {main.name!r} {el['cd']}",
                   drogue_diameter_in="the only parachute opens at apogee: motor ejection")
    if d.streamers:
        notes.append("streamers are not flown: " + ", ".join(f"{n} (drag area {a:.3f} m²)" for n, a in d.streamers))
    if sim is None or not sim.has_data:
        notes.append("no simulation with data: it gives no apogee, no mass at apogee and no position at apogee")
        if not late:
            notes.append("motor ejection: set the main's height to the apogee you type")
        return v, src, notes
    if sim.apogee_m is not None:
        v["apogee_ft"] = sim.apogee_m / FT
        src["apogee_ft"] = f"simulation {sim.name!r}: {sim.apogee_source}"
        if not late:
            v["main_ft"] = v["apogee_ft"]
            src["main_ft"] = "motor ejection: the main at apogee"
    if sim.mass_kg is not None:
        v["mass_kg"] = sim.mass_kg
        src["mass_kg"] = f"simulation {sim.name!r}: Mass at the APOGEE event (burnt motor included)"
    else:
        notes.append(f"simulation {sim.name!r} holds no mass at apogee")
    if sim.east_m is None or sim.north_m is None:
        notes.append(f"simulation {sim.name!r} holds no position at apogee")
    else:
        v["apogee_offset_m"] = math.hypot(sim.east_m, sim.north_m)
        v["apogee_offset_bearing_deg"] = math.degrees(math.atan2(sim.east_m, sim.north_m)) % 360
        src["apogee_offset_m"] = src["apogee_offset_bearing_deg"] = (
            f"simulation {sim.name!r}: Position East/North of launch at APOGEE, in that simulation's wind"
            + (f" ({sim.wind_ms:g} m/s" + (f", direction {sim.wind_dir_deg:.0f}° as OpenRocket gives it"
                                             if sim.wind_dir_deg is not None else "") + ")"
               if sim.wind_ms is not None else ""))
    return v, src, notes
