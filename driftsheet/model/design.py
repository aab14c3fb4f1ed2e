"""The rocket from its OpenRocket design (docs/MODEL.md "The rocket from its design file").

From the design's XML tree (lengths and masses in SI, angles in radians; OpenRocket's own
file format): the sustainer's body length (the nose cone, body tubes and transitions along its
axis), its largest diameter, the area of one fin (trapezoidal, elliptical or free-form, from
its own geometry), every parachute's diameter, Cd and deployment, and its streamers. A stored
simulation with data gives the apogee, the mass at apogee (the mass column at the APOGEE event,
burnt motor included; at the ground hit where a stage separates after the apogee, since the
stack at apogee is not what comes down) and the position at apogee, with the wind that
simulation used.
Nothing is guessed: what the file does not hold is left for the user and said so.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any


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
    delay_s: float = 0.0       # seconds after its event that it opens (OpenRocket's <deploydelay>)
    separation: str = ""       # event 'lowerstageseparation': when the stage below separates (its <separationevent>)
    ident: str = ""            # OpenRocket's <id>: a data branch's deployment event names it as its source

    @property
    def deploy_m(self) -> float:
        """The deployment altitude (m above the launch site) of a chute whose event is
        "altitude" (the readers refuse one without)."""
        if self.altitude_m is None:
            raise ValueError(f"parachute {self.name!r} deploys at no altitude")
        return self.altitude_m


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
    chutes: tuple[Chute, ...] | None = None   # the chutes as this simulation deploys them, else the design's
    notes: tuple[str, ...] = ()
    apogee_source: str = "Altitude at the APOGEE event"
    mass_source: str = "Mass at the APOGEE event (burnt motor included)"
    status: str = ""                 # OpenRocket's status="...": 'outdated' if the design changed since
    launch: str = ""                 # how it was launched (rod, site), in words, for the offset's source
    summary_only: bool = False       # a <flightdata> summary without a data branch
    openings: tuple = ()             # (chute ident or "", s after the APOGEE event, m below it, vertical m/s there)
    wind_words: str = ""             # the wind it flew in words, where not its average wind (a multi-level wind)
    others_opened: tuple = ()        # (name, stage) of each chute of a lower stage its descent opens (no separation)
    never_opened: tuple = ()         # names of the sustainer's chutes its data never open, where they name each opening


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
    format_version: str = ""     # the file's format: 'OpenRocket 1.10', 'RockSim 4'


#: Where each imported value comes from in an OpenRocket design (RockSim names its own).
ORK_ELEMENTS: dict[str, str] = {"length": "nose cone, body tubes and transitions of the sustainer (<length>)",
                "diameter": "the largest <radius> x 2", "fin": "the fin set's own geometry",
                "chute_diameter": "<diameter>", "cd": "<cd>", "altitude": "<deployaltitude>"}


def _value(el, tag: str) -> tuple[float | None, bool]:
    """(number, automatic) of ``<tag>``: OpenRocket writes an automatic value as ``auto`` and,
    since 22.02, as ``auto 0.06985`` (the word, then the value it resolved to), which is read."""
    x = el.find(tag)
    if x is None or x.text is None or not x.text.strip():
        return None, False
    words = x.text.split()
    auto = words[0].lower() == "auto"
    if auto:
        words = words[1:]
    if not words:
        return None, auto
    try:
        return float(words[0]) if len(words) == 1 else float("nan"), auto
    except ValueError:
        raise InputError(tag, f"gives <{tag}> as {x.text.strip()!r} in <{el.tag}> {el.findtext('name') or ''!r}",
                         "a number, 'auto' or 'auto' and a number (OpenRocket writes SI units)") from None


def _num(el, tag: str) -> float | None:
    v, _ = _value(el, tag)
    if v is not None and not math.isfinite(v):
        x = el.find(tag)
        raise InputError(tag, f"gives <{tag}> as {x.text.strip()!r} in <{el.tag}> {el.findtext('name') or ''!r}",
                         "a number, 'auto' or 'auto' and a number (OpenRocket writes SI units)")
    return v


def _fin_area(fs) -> float:
    """The area (m²) of one fin of a fin set, from its own geometry."""
    if fs.tag == "trapezoidfinset":
        root, tip, h = (_num(fs, k) or 0.0 for k in ("rootchord", "tipchord", "height"))
        return 0.5 * (root + tip) * h
    if fs.tag == "ellipticalfinset":
        return math.pi / 4.0 * (_num(fs, "rootchord") or 0.0) * (_num(fs, "height") or 0.0)
    pts = [(float(p.get("x")), float(p.get("y"))) for p in fs.iter("point")]
    return abs(signed_area(pts))


def tube_fins_words(tubes: list[str], flat_fins: bool) -> str:
    """What the import says of tube fins (OpenRocket's or RockSim's): their area is not read."""
    return (f"tube fins ({', '.join(repr(t) for t in tubes)}): a tube's area is not a flat fin's, so their drag is not "
            f"in the fin area" + (" (the flat fins' is taken)" if flat_fins else
                                  " (0 taken: type an equivalent flat fin's area if you know one)"))


def _children(el):
    sub = el.find("subcomponents")
    return list(sub) if sub is not None else []


def launch_length_m(root) -> float | None:
    """The rocket's length at launch (m): the nose cone, body tubes and transitions of every
    stage, in series (pods and parallel boosters beside them are not counted). None where
    there is none (not an OpenRocket design)."""
    rocket = root.find("rocket") if root.tag == "openrocket" else None
    if rocket is None:
        return None
    length = sum(_num(comp, "length") or 0.0 for stage in _children(rocket) if stage.tag == "stage"
                 for comp in _children(stage) if comp.tag in EXTERNAL)
    return length or None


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
    pods = [el for el in sustainer.iter() if el.tag in ("podset", "parallelstage")]
    if pods:
        raise InputError("design", "has " + ", ".join(
            f"{'pods' if el.tag == 'podset' else 'parallel boosters'} {el.findtext('name') or el.tag!r}" for el in pods),
            "a single-axis rocket (pods and parallel boosters cannot be mapped onto one body)")
    length, radii, fins = 0.0, [], []
    for comp in _children(sustainer):
        if comp.tag in EXTERNAL:
            length += _num(comp, "length") or 0.0
            radii += [r for r in (_num(comp, t) for t in ("radius", "aftradius", "foreradius")) if r]
    if not radii:
        raise InputError("design", "gives no numeric radius for any body tube, nose cone or transition",
                         "at least one diameter that is not 'auto'")
    chutes, overrides, streamers, tubes = [], [], [], []
    for el in sustainer.iter():
        if el.tag in FINSETS:
            fins.append((el.findtext("name") or el.tag, _fin_area(el)))
        elif el.tag == "tubefinset":
            tubes.append(el.findtext("name") or "tube fins")
        elif el.tag == "parachute":
            name = el.findtext("name") or "parachute"
            diameter = _num(el, "diameter")
            if not diameter or diameter <= 0:
                raise InputError("design", f"gives parachute {name!r} no diameter", "its <diameter> in metres")
            cd, cd_auto = _value(el, "cd")
            default = _deployed(el, Chute(name, diameter, AUTO_CD if cd is None else cd, cd is None or cd_auto,
                                          "ejection", None, ident=(el.findtext("id") or "").strip()))
            chutes.append(default)
            overrides.append({c.get("configid"): _deployed(c, default) for c in el.findall("deploymentconfiguration")})
        elif el.tag == "streamer":
            cd = _num(el, "cd")
            area = (_num(el, "striplength") or 0.0) * (_num(el, "stripwidth") or 0.0)
            streamers.append((el.findtext("name") or "streamer", area * (cd if cd is not None else AUTO_CD)))
    if any(c.cd_auto for c in chutes):
        notes.append(f"Cd 'auto' read as OpenRocket's {AUTO_CD}")
    if len(fins) > 1:
        notes.append(f"{len(fins)} fin sets: the largest fin ({max(fins, key=lambda f: f[1])[0]}) is taken")
    if tubes:
        notes.append(tube_fins_words(tubes, bool(fins)))
    separation = Separation.of(stages[1] if len(stages) > 1 else None)
    chutes = [separation.apply(c, None) for c in chutes]
    elsewhere = {(el.findtext("id") or "").strip(): (el.findtext("name") or el.tag, st.findtext("name") or "a lower stage")
                 for st in stages[1:] for el in st.iter() if el.tag in ("parachute", "streamer")}
    elsewhere.pop("", None)
    sims = [_simulation(s, chutes, overrides, separation, elsewhere) for s in root.iter("simulation")]
    creator = root.get("creator") or "OpenRocket"
    version = root.get("version")
    return Design(rocket.findtext("name") or "rocket", creator, length, 2 * max(radii),
                  max((a for _, a in fins), default=0.0), chutes, streamers, sims, notes=notes,
                  format_version=f"OpenRocket {version}" if version else "OpenRocket")


#: OpenRocket's stage separation events (<separationevent>), in words.
SEPARATION_WORDS = {"ejection": "on its motor's ejection charge", "burnout": "at its motor's burnout",
                    "ignition": "at its motor's ignition", "upperignition": "at the upper stage's ignition",
                    "upper": "at the upper stage's ignition", "launch": "at launch", "never": "never"}


@dataclass(frozen=True)
class Separation:
    """When the stage below the sustainer separates from it: its <separationevent> and
    <separationdelay>, overridden per flight configuration by its <separationconfiguration>."""

    default: tuple[str, float]
    by_config: dict

    @classmethod
    def of(cls, stage) -> "Separation":
        if stage is None:
            return cls(("never", 0.0), {})
        def read(el, base):
            return ((el.findtext("separationevent") or base[0]).strip().lower(),
                    _num(el, "separationdelay") if _num(el, "separationdelay") is not None else base[1])
        default = read(stage, ("never", 0.0))
        return cls(default, {c.get("configid"): read(c, default) for c in stage.findall("separationconfiguration")})

    def apply(self, c: Chute, configid: str | None) -> Chute:
        """``c`` as it opens when deployed on the lower stage's separation: that separation's
        event, its delay added to the chute's own."""
        if c.event != "lowerstageseparation":
            return c
        from dataclasses import replace
        event, delay = self.by_config.get(configid, self.default) if configid else self.default
        return replace(c, separation=event, delay_s=c.delay_s + (delay or 0.0))


def opens_at_apogee(c: Chute) -> bool:
    """Does ``c`` open at (or about) apogee: at apogee, on the motor's ejection charge, or on the
    separation of the stage below when that comes on its motor's ejection charge?"""
    return c.event in APOGEE_EVENTS or (c.event == "lowerstageseparation" and c.separation == "ejection")


def _deployed(el, default: Chute) -> Chute:
    """``default`` as deployed by ``el``'s <deployevent>, <deployaltitude> and <deploydelay> (a
    <deploymentconfiguration> overrides only what it gives, as OpenRocket reads it)."""
    from dataclasses import replace
    event = (el.findtext("deployevent") or default.event).strip().lower()
    altitude = _num(el, "deployaltitude")
    delay = _num(el, "deploydelay")
    c = replace(default, event=event, altitude_m=default.altitude_m if altitude is None else altitude,
                delay_s=default.delay_s if delay is None else delay)
    if event == "altitude" and (c.altitude_m is None or c.altitude_m < 0):
        raise InputError("design", f"deploys parachute {c.name!r} at an altitude without a <deployaltitude>",
                         "its deployment altitude in metres above the launch site")
    return c


def _launch_words(cond) -> str:
    """How a simulation was launched, in words: its rod's tilt and direction (degrees in the
    file), into the wind or not, and the site's altitude."""
    if cond is None:
        return ""
    angle, direction = _num(cond, "launchrodangle"), _num(cond, "launchroddirection")
    into = (cond.findtext("launchintowind") or "").strip().lower() == "true"
    site = _num(cond, "launchaltitude")
    parts = []
    if angle:
        parts.append(f"its launch rod {angle:g}° from vertical "
                     + ("into the wind" if into else f"toward {direction or 0.0:g}°"))
    elif angle is not None:
        parts.append("a vertical launch rod")
    if site is not None:
        parts.append(f"a launch site {site:,.0f} m above sea level")
    return ", ".join(parts)


def _multilevel_words(cond) -> str:
    """The wind a simulation flew where it is OpenRocket's multi-level wind (24.12 on:
    <windmodeltype>MultiLevel, its <windlevel>s' altitude m, speed m/s and direction in
    radians FROM), in words; "" where it flew its average wind."""
    if cond is None or (cond.findtext("windmodeltype") or "").strip().lower() != "multilevel":
        return ""
    ml = cond.find("wind[@model='multilevel']")
    levels = []
    for lv in (ml.findall("windlevel") if ml is not None else []):
        try:
            levels.append((float(lv.get("altitude")), float(lv.get("speed")), math.degrees(float(lv.get("direction"))) % 360))
        except (TypeError, ValueError):
            continue
    if not levels:
        return "its multi-level wind (no levels read)"
    ref = "AGL" if ml is not None and (ml.get("altituderef") or "").strip().lower() == "agl" else "AMSL"
    if len(levels) == 1:
        a, v, d = levels[0]
        return f"its multi-level wind (one level, at {a:,.0f} m {ref}: {v:g} m/s, direction {d:.0f}° as OpenRocket gives it)"
    speeds = [v for _, v, _ in levels]
    return (f"its multi-level wind ({len(levels)} levels from {levels[0][0]:,.0f} to {levels[-1][0]:,.0f} m {ref}, "
            f"{min(speeds):g} to {max(speeds):g} m/s)")


def _simulation(sim, chutes: list[Chute], overrides: list[dict], separation: Separation,
                elsewhere: dict | None = None) -> Simulation:
    name = sim.findtext("name") or "simulation"
    status = (sim.get("status") or "").strip().lower()
    cond = sim.find("conditions")
    wind = wdir = None
    configid = None
    if cond is not None:
        configid = (cond.findtext("configid") or "").strip() or None
        wind = _num(cond, "windaverage")
        wdir = _num(cond, "winddirection")   # radians, the bearing it blows from
        w = cond.find("wind[@model='average']") if cond.find("wind[@model='average']") is not None else cond.find("wind")
        if w is not None:
            wind = _num(w, "speed") if _num(w, "speed") is not None else wind
            wdir = _num(w, "direction") if _num(w, "direction") is not None else wdir
        wdir = math.degrees(wdir) % 360 if wdir is not None else None
    notes = []
    wind_words = _multilevel_words(cond)
    flown = tuple(separation.apply(o.get(configid, c), configid) if configid else c
                  for c, o in zip(chutes, overrides))
    for c, f in zip(chutes, flown):
        if (c.event, c.altitude_m, c.delay_s) != (f.event, f.altitude_m, f.delay_s):
            notes.append(f"parachute {f.name!r} deploys in simulation {name!r}'s flight configuration on "
                         f"{event_words(f)} (its default: {event_words(c)})")
    if status == "outdated":
        notes.append(f"simulation {name!r} is marked outdated in the file: the design was changed after it was run, so "
                     f"its results are of the design as it was (run it again in OpenRocket and save)")
    base: dict[str, Any] = dict(wind_ms=wind, wind_dir_deg=wdir, chutes=flown, status=status, launch=_launch_words(cond),
                                wind_words=wind_words)
    data = sim.find("flightdata")
    branch = sim.find("flightdata/databranch")
    if branch is None or not branch.findall("datapoint"):
        return _summary(name, data, notes, base)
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
        return _summary(name, data, notes, base)
    t = [r[col["Time"]] for r in rows]

    def at(column: str) -> float | None:
        return _at_time(t, rows, col, column, apogee)

    top = at("Altitude")
    openings = []
    for e in branch.findall("event"):
        if e.get("type") == "recoverydevicedeployment":
            te = float(e.get("time"))
            x, vz = _at_time(t, rows, col, "Altitude", te), _at_time(t, rows, col, "Vertical velocity", te)
            openings.append(((e.get("source") or "").strip(), te - apogee, (top - x) if x is not None and top is not None
                             else None, vz))
    mass, mass_source = at("Mass"), Simulation.mass_source
    if "Mass" in col:   # what comes down: after a stage separation that follows the apogee, the stages that stay
        landed = rows[-1][col["Mass"]]
        if mass and abs(landed - mass) > 1e-3 * mass:
            later = [float(e.get("time")) for e in branch.findall("event")
                     if e.get("type") == "stageseparation" and float(e.get("time")) > apogee]
            mass_source = ("Mass at ground hit, what comes down" + (
                f": the lower stage separates {later[0] - apogee:.1f} s after apogee, and the "
                f"{mass:,.3f} kg at the APOGEE event is the whole stack's" if later else
                f" (the {mass:,.3f} kg at the APOGEE event is not)"))
            mass = landed
    sources = [o[0] for o in openings]
    others = tuple(elsewhere[x] for x in sources if elsewhere and x in elsewhere)
    named = ground is not None and any(e.get("source") for e in branch.findall("event"))   # its events name their
    # sources (format 1.9 on): a chute that opened would be named, to the ground hit
    never = tuple(f.name for f in flown if named and f.ident and f.event != "never" and f.ident not in sources
                  and not (f.event == "altitude" and top is not None and (f.altitude_m or 0.0) > top))
    return Simulation(name, True, top, mass, at("Position East of launch"),
                      at("Position North of launch"), (ground - apogee) if ground is not None else None,
                      notes=tuple(notes), mass_source=mass_source, openings=tuple(openings), others_opened=others,
                      never_opened=never, **base)


def _at_time(t: list, rows: list, col: dict, column: str, when: float) -> float | None:
    """``column`` of a data branch, interpolated in time at ``when``."""
    if column not in col:
        return None
    ys = [r[col[column]] for r in rows]
    for i in range(1, len(t)):
        if t[i] >= when:
            f = 0.0 if t[i] == t[i - 1] else (when - t[i - 1]) / (t[i] - t[i - 1])
            return ys[i - 1] + f * (ys[i] - ys[i - 1])
    return ys[-1]


def _summary(name: str, data, notes: list[str], base: dict) -> Simulation:
    """A simulation without a data branch: its <flightdata> summary's apogee (maxaltitude) and
    descent time (flighttime - timetoapogee), where it has them; no mass and no position."""
    def attr(key: str) -> float | None:
        try:
            return float(data.get(key)) if data is not None and data.get(key) is not None else None
        except ValueError:
            return None
    top, up, total = attr("maxaltitude"), attr("timetoapogee"), attr("flighttime")
    if top is None or not top > 0:
        return Simulation(name, False, notes=tuple(notes), **base)
    notes = notes + [f"simulation {name!r} was saved without its data, only its summary: the apogee is its "
                     f"maxaltitude; it holds no mass at apogee (the book's is kept: type the rocket's) and no position "
                     f"at apogee"]
    return Simulation(name, True, top, descent_s=(total - up) if total and up and total > up else None,
                      notes=tuple(notes), apogee_source="the summary's maxaltitude (saved without its data)",
                      summary_only=True, **base)


def event_words(c: Chute) -> str:
    """A chute's deployment in words: 'apogee', "'altitude' at 152.4 m", '..., 2 s after it'."""
    words = {"apogee": "apogee", "ejection": "the motor's ejection charge", "never": "never (not deployed)",
             "launch": "launch", "lowerstageseparation": "the lower stage's separation"}
    w = f"'altitude' at {c.altitude_m:,.1f} m" if c.event == "altitude" else words.get(c.event, repr(c.event))
    if c.event == "lowerstageseparation":
        w += f" ({SEPARATION_WORDS.get(c.separation, repr(c.separation))})"
    return w + (f", {c.delay_s:g} s after it" if c.delay_s else "")


def flown_chutes(d: Design, sim: Simulation | None) -> tuple[Chute | None, Chute | None, list[str]]:
    """The chutes the book flies from ``d`` as ``sim`` deploys them: the one that opens at (or
    about) apogee, the one at an altitude (either may be None), and notes; a design that
    cannot be flown so is refused by name (:class:`InputError`)."""
    chutes = list(sim.chutes) if sim is not None and sim.chutes is not None else list(d.chutes)
    apogee_m = sim.apogee_m if sim is not None and sim.has_data else None
    if sim is not None and sim.others_opened:    # the stack comes down whole, under a lower stage's chutes
        counts = {o: sim.others_opened.count(o) for o in dict.fromkeys(sim.others_opened)}
        raise InputError("design", f"in simulation {sim.name!r} the rocket comes down under " + ", ".join(
            f"parachute {n!r} of stage {st!r}" + ("" if k == 1 else " (twice)" if k == 2 else f" ({k} times)")
            for (n, st), k in counts.items()) + ", the stages not separating"
            + ("; " + ", ".join(f"parachute {n!r}" for n in sim.never_opened) + " never opens" if sim.never_opened else ""),
            "a simulation whose descent is the sustainer under its own chutes (choose another with --simulation; "
            "driftsheet flies one body's chutes)")
    flown, left = [], []
    for c in chutes:
        if c.event == "never":
            left.append(f"parachute {c.name!r} never deploys")
        elif c.event == "altitude" and apogee_m is not None and c.deploy_m > apogee_m:
            left.append(f"parachute {c.name!r} deploys at {c.altitude_m:,.0f} m, above the simulation's apogee of "
                        f"{apogee_m:,.0f} m: it opens when falling through that height, which never comes (OpenRocket's "
                        f"rule too)")
        else:
            flown.append(c)
    notes = [f"{w}: not flown" for w in left]
    if sim is not None and sim.never_opened:
        notes += [f"in simulation {sim.name!r} parachute {n!r} never opens (its data name no deployment of it, to the "
                  f"ground hit): driftsheet flies it as the design deploys it, so that simulation's descent is not the "
                  f"book's" for n in sim.never_opened if any(c.name == n for c in flown)]
    if chutes and not flown:
        raise InputError("design", "has no parachute that deploys: " + "; ".join(left),
                         "a parachute deployed at apogee, on the motor's ejection charge or at an altitude below the "
                         "apogee")
    chutes = flown
    if not chutes:
        if d.streamers:
            raise InputError("design", "has no parachute, only " + ", ".join(
                f"streamer {n!r} (drag area {a:.3f} m²)" for n, a in d.streamers),
                "a design with at least one parachute (driftsheet flies parachutes; a streamer alone is not mapped)")
        raise InputError("design", "has no parachute (nor a streamer): a ballistic descent", "a design with at least "
                         "one parachute (driftsheet flies a descent under parachutes)")
    early = [c for c in chutes if opens_at_apogee(c)]
    late = [c for c in chutes if c.event == "altitude"]
    other = [c for c in chutes if c not in early and c not in late]
    if other:
        raise InputError("design", f"deploys parachute {other[0].name!r} on {event_words(other[0])}",
                         "parachutes deployed at apogee (or on the ejection charge) or at an altitude")
    for group, when in ((early, "at apogee (or on the ejection charge)"), (late, "at an altitude")):
        if len(group) > 1:
            raise InputError("design", f"opens {len(group)} parachutes {when}: "
                             + " and ".join(f"{c.name!r} ({event_words(c)})" for c in group),
                             "one parachute at apogee and at most one at an altitude (a cluster opening together is "
                             "not one chute of driftsheet's)")
    return (early[0] if early else None), (late[0] if late else None), notes


def design_inputs(d: Design, sim: Simulation | None) -> tuple[dict, dict, list[str]]:
    """The book's rocket and descent inputs from ``d`` (and ``sim``): values by key, where
    each came from, and notes. A deploy delay is applied afterwards, on the book's own drag
    and air (:func:`deploy_delays`)."""
    notes = list(dict.fromkeys(list(d.notes) + list(sim.notes if sim is not None else ())))
    at_apogee, at_altitude, said = flown_chutes(d, sim)
    notes += said
    early, late = [c for c in (at_apogee,) if c], [c for c in (at_altitude,) if c]
    v: dict = dict(body_length_in=d.body_length_m / INCH, body_diameter_in=d.diameter_m / INCH,
                   fin_area_sqin=d.fin_area_m2 / INCH ** 2)
    el = d.elements
    src = {"body_length_in": el["length"], "body_diameter_in": el["diameter"], "fin_area_sqin": el["fin"]}
    if late:
        main = late[0]
        v.update(main_diameter_in=main.diameter_m / INCH, main_cd=main.cd, main_ft=main.deploy_m / FT)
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
                   drogue_diameter_in="the only parachute opens at apogee: motor ejection"
                   + ("" if main.event == "apogee" else f" (it opens on {event_words(main)})"))
    if d.streamers:
        notes.append("streamers are not flown: " + ", ".join(f"{n} (drag area {a:.3f} m²)" for n, a in d.streamers))
    if sim is None or not sim.has_data:
        notes.append("no simulation with data: it gives no apogee, no mass at apogee and no position at apogee")
        if not late:
            notes.append("motor ejection: set the main's height to the apogee you type")
        return v, src, notes
    if sim.launch:
        notes.append(f"simulation {sim.name!r} flew from {sim.launch}: the book's launch site is its own (the apogee "
                     f"is above the site; check the offset's rod and wind are today's)")
    if sim.apogee_m is not None:
        v["apogee_ft"] = sim.apogee_m / FT
        src["apogee_ft"] = f"simulation {sim.name!r}: {sim.apogee_source}"
        if not late:
            v["main_ft"] = v["apogee_ft"]
            src["main_ft"] = "motor ejection: the main at apogee"
    if sim.summary_only:
        pass   # its note says there is no mass and no position
    elif sim.mass_kg is not None:
        v["mass_kg"] = sim.mass_kg
        src["mass_kg"] = f"simulation {sim.name!r}: {sim.mass_source}"
    else:
        notes.append(f"simulation {sim.name!r} holds no mass at apogee")
    if sim.east_m is None or sim.north_m is None:
        if not sim.summary_only:
            notes.append(f"simulation {sim.name!r} holds no position at apogee")
    else:
        v["apogee_offset_m"] = math.hypot(sim.east_m, sim.north_m)
        v["apogee_offset_bearing_deg"] = math.degrees(math.atan2(sim.east_m, sim.north_m)) % 360
        src["apogee_offset_m"] = src["apogee_offset_bearing_deg"] = (
            f"simulation {sim.name!r}: Position East/North of launch at APOGEE, in "
            + (sim.wind_words if sim.wind_words else "that simulation's wind"
               + (f" ({sim.wind_ms:g} m/s" + (f", direction {sim.wind_dir_deg:.0f}° as OpenRocket gives it"
                                                if sim.wind_dir_deg is not None else "") + ")"
                  if sim.wind_ms is not None else "")) + (f" and {sim.launch}" if sim.launch else ""))
    return v, src, notes


def deploy_delays(inp, d: Design, sim: Simulation | None) -> tuple[dict, dict, list[str]]:
    """Each flown chute's deploy delay on the book's own drag and air (``inp``: the book with
    the design's inputs): values by key, where each came from, and notes.

    A main at an altitude set to open seconds after the rocket falls through it opens lower by
    the fall in those seconds (:func:`~driftsheet.model.descent.delayed_main_ft`): that is the
    main's height the book flies, for any apogee. A chute at apogee that opens seconds after it
    (its deploydelay, or a motor's ejection charge after the apogee, from the chosen
    simulation's own data where it has them) gives ``apogee_deploy_delay_s``: the book's
    rocket falls that long from apogee with nothing open, for any apogee it flies."""
    from .descent import delayed_main_ft, fall_from_apogee_m
    at_apogee, at_altitude, _ = flown_chutes(d, sim)
    values, sources, notes = {}, {}, []
    if at_altitude is not None and at_altitude.delay_s > 0:
        ft, speed = delayed_main_ft(inp, at_altitude.delay_s)
        values["main_ft"] = ft
        sources["main_ft"] = (f"parachute {at_altitude.name!r} <deployaltitude> {at_altitude.altitude_m:,.1f} m, less "
                              f"the fall in its {at_altitude.delay_s:g} s <deploydelay> at the book's {speed:.1f} m/s above "
                              f"the main: it opens at {ft * FT:,.1f} m")
        notes.append(f"parachute {at_altitude.name!r} opens {at_altitude.delay_s:g} s after the rocket falls through "
                     f"{at_altitude.altitude_m:,.1f} m (its deploydelay): at the book's {speed:.1f} m/s above the main "
                     f"it opens at {ft * FT:,.1f} m ({ft:,.0f} ft), the main's height the book flies")
    values["apogee_deploy_delay_s"] = 0.0
    if at_apogee is None:
        sources["apogee_deploy_delay_s"] = "no parachute opens at apogee"
        return values, sources, notes
    opened = _opening(at_apogee, sim, at_altitude is None)
    measured = opened is not None and abs(opened[1]) >= 0.5
    sources["apogee_deploy_delay_s"] = (
        f"simulation {sim.name!r}: parachute {at_apogee.name!r} opened within 0.5 s of the APOGEE event "
        f"({event_words(at_apogee)})" if opened is not None and sim is not None and not measured else
        f"parachute {at_apogee.name!r} opens at apogee, with no delay" if at_apogee.event == "apogee" else
        f"parachute {at_apogee.name!r} opens on {event_words(at_apogee)}, flown at apogee (no simulation data say "
        f"how long after it)")
    own = f"; its {at_apogee.delay_s:g} s deploydelay included" if at_apogee.delay_s else ""
    delay, said = 0.0, ""
    if measured and sim is not None and opened is not None:
        _, dt, drop, vz = opened
        if dt > 0:
            delay = dt
            sources["apogee_deploy_delay_s"] = (f"simulation {sim.name!r}: parachute {at_apogee.name!r} opened "
                                                f"{dt:.1f} s after the APOGEE event ({event_words(at_apogee)}{own})")
            said = (f"in simulation {sim.name!r} parachute {at_apogee.name!r} opened {dt:.1f} s after the APOGEE "
                    f"event" + (f", {drop:,.0f} m below it" if drop is not None else "")
                    + f" ({event_words(at_apogee)}{own})")
        else:
            notes.append(f"in simulation {sim.name!r} parachute {at_apogee.name!r} opened {-dt:.1f} s before the "
                         f"APOGEE event ({event_words(at_apogee)}{own})" + (f", still climbing at {vz:.0f} m/s"
                                                                            if vz is not None and vz > 0 else "")
                         + ": driftsheet opens it at apogee")
    elif at_apogee.delay_s > 0:   # no data, or data run before the delay was set
        delay = at_apogee.delay_s
        sources["apogee_deploy_delay_s"] = (f"parachute {at_apogee.name!r} <deploydelay>: {delay:g} s after "
                                            f"{event_words(replace(at_apogee, delay_s=0.0))}")
        said = f"parachute {at_apogee.name!r} opens {delay:g} s after apogee (its deploydelay)"
    if delay > 0:
        delay = values["apogee_deploy_delay_s"] = round(delay, 1)    # as the cell holds it
        h = fall_from_apogee_m(inp, delay)
        notes.append(f"{said}: the book's apogee_deploy_delay_s is {delay:g} s, so the rocket falls from apogee with "
                     f"nothing open, about {h:,.0f} m from rest under the body's drag, before the chute opens (from "
                     f"every apogee flown)" if measured else
                     f"{said}, about {h:,.0f} m below it after a fall from rest with nothing open (under the body's "
                     f"drag): the book's apogee_deploy_delay_s is {delay:g} s, flown from every apogee")
    return values, sources, notes


def _opening(c: Chute, sim: Simulation | None, alone: bool):
    """The opening of ``c`` in ``sim``'s data (source, s after apogee, m below it, vertical
    m/s), matched by its <id> where the events name their source, else the first opening of a
    design that flies ``c`` alone; None where the data do not say."""
    if sim is None or not sim.openings:
        return None
    if any(o[0] for o in sim.openings):
        return next((o for o in sim.openings if c.ident and o[0] == c.ident), None)
    return sim.openings[0] if alone and len(sim.openings) == 1 else None


#: A descent time this far (as a share) from the design's own simulation is flagged.
DESCENT_FLAG = 0.15


@dataclass(frozen=True)
class DescentCheck:
    """The book's mean-pass descent time against the design's own simulation (s), and what it
    would be without the paper's body and fin drag (Appendix 1: body and fins at 45°, Cd 1),
    which OpenRocket and RockSim do not add to a descent under a chute."""

    ours_s: float
    theirs_s: float
    bare_s: float

    @property
    def ratio(self) -> float:
        return self.ours_s / self.theirs_s - 1.0

    @property
    def flagged(self) -> bool:
        return abs(self.ratio) > DESCENT_FLAG

    @property
    def body_drag_is_the_cause(self) -> bool:
        return self.flagged and abs(self.bare_s / self.theirs_s - 1.0) <= DESCENT_FLAG

    def words(self) -> str:
        said = (f"the book's mean pass descends in {self.ours_s:,.0f} s from the imported apogee; the simulation took "
                f"{self.theirs_s:,.0f} s from apogee to the ground ({100 * self.ratio:+.0f} %)")
        if not self.flagged:
            return said
        said += f": more than {100 * DESCENT_FLAG:.0f} % apart"
        if self.body_drag_is_the_cause:
            return (said + f", from the paper's body and fin drag (Appendix 1), which the design's simulation does not "
                    f"add under a chute: without it the descent takes {self.bare_s:,.0f} s "
                    f"({100 * (self.bare_s / self.theirs_s - 1.0):+.0f} %). A model difference, not a wrong import")
        return (said + f"; not from the body and fin drag (without it: {self.bare_s:,.0f} s). Check the chutes, the "
                f"mass and the deployment against the design")


def descent_check(inp, theirs_s: float) -> DescentCheck:
    """:class:`DescentCheck` of the inputs ``inp`` against a simulation's ``theirs_s``. The
    descent without the body and fin drag keeps the fall before the first chute opens (a
    deploy delay: nothing is open, and OpenRocket flies the body's drag there too), and flies
    the rest without them from the height that chute opens at."""
    from .descent import mean_pass
    mp = mean_pass(inp)
    bare = inp.replace(body_length_in=0.1, body_diameter_in=0.1, fin_area_sqin=0.0)
    fall = int((mp.phase == 0).sum())
    fall_s = float(mp.cum_time_s[fall - 1]) if fall else 0.0
    opens_ft = float(mp.bottom_agl_ft[fall - 1]) if fall else inp.apogee_ft
    if fall and opens_ft <= 0.0:    # the delay outlasts the fall: no chute opens before the ground
        bare_s = fall_s
    else:
        if fall:
            bare = bare.replace(apogee_ft=opens_ft, main_ft=min(inp.main_ft, opens_ft), apogee_deploy_delay_s=0.0,
                                slice_ft=min(inp.slice_ft, opens_ft))   # a low opening: one slice at most
        bare_s = fall_s + mean_pass(bare).descent_time_s
    return DescentCheck(float(mp.descent_time_s), float(theirs_s), float(bare_s))
