"""The inputs of a descent: one declaration of every input, its label, unit and default.

Every key is also the workbook's defined name and the JSON key, so the template builder,
the readers and ``Inputs.from_dict`` all speak the same words. Defaults are the paper's
example (Figures 7-11) with MODEL.md's corrections (rho0 = 1.225 kg/m3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Iterable, Sequence

from .errors import InputError
from .units import FT

REQUIRED = object()  # sentinel: no default

# The paper's Figure 7, as rows [alt kft AMSL, heading FROM deg true, variable 0/1, speed kt].
PAPER_F214 = (
    (24, 50, 0, 25),
    (18, 50, 0, 20),
    (10, 30, 0, 15),
    (5, 90, 0, 20),
    (2, 110, 1, 5),
    (1, 120, 0, 10),
    (0, 120, 0, 4),
)

#: Above this many points a run needs an explicit ``allow_many_points``.
MAX_POINTS = 10_000_000
#: At most this many slices in a descent.
MAX_SLICES = 100_000


@dataclass(frozen=True)
class Spec:
    """How one input is named, shown, defaulted and checked."""

    key: str
    label: str
    unit: str
    default: Any
    rule: str  # "pos" > 0, "nonneg" >= 0, "finite", "count", "seed", "f214", "correlation", "halfwidth"
    note: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


def _spec(key, label, unit, default, rule, note=""):
    return field(default=None if default is REQUIRED else default,
                 metadata={"spec": Spec(key, label, unit, default, rule, note)})


@dataclass(frozen=True)
class F214Row:
    """One row of the F214 forecast: altitude (thousands of ft AMSL), heading the wind blows
    FROM (deg true), the variable flag (VRB), speed (knots)."""

    alt_kft: float
    heading_deg: float
    variable: bool
    speed_kt: float
    heading_vrb: bool = False  # the heading cell said "VRB" (heading taken from a neighbour)


@dataclass(frozen=True)
class Inputs:
    """Everything a descent needs, in the workbook's units (see MODEL.md).

    Build with :meth:`from_dict`; the constructor does no checking.
    """

    # F214 Input
    f214: tuple[F214Row, ...] = _spec("f214", "F214 wind forecast", "kft AMSL, ° true FROM, 0/1, kt",
                                      REQUIRED, "f214")
    # Descent Input
    apogee_ft: float = _spec("apogee_ft", "Apogee altitude", "ft AGL", REQUIRED, "pos")
    main_ft: float = _spec("main_ft", "Main chute altitude", "ft AGL", REQUIRED, "nonneg",
                           "set to the apogee for motor ejection")
    # Rocket Data
    mass_kg: float = _spec("mass_kg", "Rocket dry mass", "kg", REQUIRED, "pos")
    body_diameter_in: float = _spec("body_diameter_in", "Rocket diameter", "in", REQUIRED, "pos")
    body_length_in: float = _spec("body_length_in", "Rocket length", "in", REQUIRED, "pos")
    fin_area_sqin: float = _spec("fin_area_sqin", "Area of one fin", "sq in", REQUIRED, "nonneg")
    drogue_diameter_in: float = _spec("drogue_diameter_in", "Drogue chute diameter", "in", REQUIRED,
                                      "nonneg", "0 = no drogue")
    drogue_cd: float = _spec("drogue_cd", "Drogue Cd", "dimensionless", REQUIRED, "nonneg")
    main_diameter_in: float = _spec("main_diameter_in", "Main chute diameter", "in", REQUIRED, "pos")
    main_cd: float = _spec("main_cd", "Main chute Cd", "dimensionless", REQUIRED, "pos")
    # Prog Data
    points: int | str = _spec("points", "Number of points", "passes, or auto", 200, "count",
                              "auto: until the standard errors are within tolerance")
    launch_alt_ft: float = _spec("launch_alt_ft", "Launch site altitude", "ft AMSL", REQUIRED, "finite")
    seed: int | None = _spec("seed", "Random seed", "blank = new", None, "seed")
    # Atmospheric Density Model
    pressure_mb: float = _spec("pressure_mb", "Sea level pressure", "mb", 1013.25, "pos")
    density0: float = _spec("density0", "Sea level density", "kg/m³", 1.225, "pos")
    temp0_k: float = _spec("temp0_k", "Sea level temp", "K", 288.15, "pos")
    lapse_k_per_km: float = _spec("lapse_k_per_km", "Lapse rate", "K/km", 8.0, "finite")
    gas_constant: float = _spec("gas_constant", "Gas constant (dry air)", "J/(kg·K)", 287.04, "pos")
    gravity: float = _spec("gravity", "Acceleration due to gravity", "m/s²", 9.80665, "pos")
    # Model tuning (MODEL.md defaults)
    slice_ft: float = _spec("slice_ft", "Slice thickness", "ft", 100.0, "pos")
    sigma_speed_low_ms: float = _spec("sigma_speed_low_ms", "Speed σ at/below boundary", "m/s", 1.33, "nonneg")
    sigma_speed_high_ms: float = _spec("sigma_speed_high_ms", "Speed σ above boundary", "m/s", 2.0, "nonneg")
    sigma_boundary_ft: float = _spec("sigma_boundary_ft", "σ boundary (FL180)", "ft AMSL", 18000.0, "finite")
    sigma_dir_deg: float = _spec("sigma_dir_deg", "Direction σ", "°", 15.0, "nonneg")
    var_speed_factor: float = _spec("var_speed_factor", "VRB speed σ factor f (σ = f·v)", "× speed", 1.0,
                                    "nonneg")
    var_dir_deg: float = _spec("var_dir_deg", "VRB direction σ", "°", 60.0, "nonneg")
    k_random: float = _spec("k_random", "Randomness scale k_r", "×", 1.0, "nonneg")
    k_variability: float = _spec("k_variability", "Variability scale k_v", "×", 1.0, "nonneg")
    correlation_ft: float | str = _spec("correlation_ft", "Wind error correlation λ", "ft (0 = paper, profile)",
                                        0.0, "correlation")
    auto_radius_tol_pct: float = _spec("auto_radius_tol_pct", "Auto points: SE of 99.7 % radius", "% of it", 1.0,
                                       "pos")
    auto_p_tol_pp: float = _spec("auto_p_tol_pp", "Auto points: SE of P(outside)", "percentage points", 0.2, "pos")
    auto_max_points: int = _spec("auto_max_points", "Auto points: at most", "passes", 2_000_000, "count")
    plot_halfwidth_m: float | None = _spec("plot_halfwidth_m", "Scatter plot half-width", "m (blank = fit)",
                                           5000.0, "halfwidth")
    # Launch site and range (for the RSO)
    apogee_offset_m: float = _spec("apogee_offset_m", "Apogee offset from the pad", "m", 0.0, "nonneg",
                                   "weathercocking and ascent drift")
    apogee_offset_bearing_deg: float = _spec("apogee_offset_bearing_deg", "Bearing of apogee from the pad",
                                             "° true", 0.0, "bearing")
    launch_lat_deg: float | None = _spec("launch_lat_deg", "Launch site latitude", "° (blank = none)", None, "lat")
    launch_lon_deg: float | None = _spec("launch_lon_deg", "Launch site longitude", "° (east +)", None, "lon")
    range_radius_m: float | None = _spec("range_radius_m", "Range radius around the pad", "m (blank = none)", None,
                                         "optpos", "or give a polygon below")
    range_polygon: tuple = _spec("range_polygon", "Range boundary polygon", "m from the pad, or lat/lon", (),
                                 "polygon")
    outside_threshold_pct: float = _spec("outside_threshold_pct", "Go/no-go threshold on P(outside)", "%", 1.0,
                                         "pct")
    energy_threshold_j: float = _spec("energy_threshold_j", "Landing energy threshold", "J", 20.0, "pos",
                                      "about 20 J fractures a skull")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Inputs":
        """Check and convert a mapping of input keys (the workbook's defined names).

        Numbers may be given as numeric text. Unknown keys and missing required keys raise
        :class:`InputError` naming the key; so does any value out of range.
        """
        if not isinstance(d, dict):
            raise InputError("inputs", f"is a {type(d).__name__}", "a mapping of input names to values")
        known = {s.key: s for s in SPECS}
        for k in d:
            if k not in known:
                raise InputError(str(k), "is not a driftsheet input",
                                 "one of: " + ", ".join(known))
        values: dict[str, Any] = {}
        for s in SPECS:
            raw = d.get(s.key, None)
            if _blank(raw):
                if s.required:
                    raise InputError(s.key, "is missing (blank)", _expected(s))
                raw = s.default
                if s.rule == "halfwidth" and s.key in d:
                    raw = None  # an explicit blank half-width means "fit the data"
            values[s.key] = _convert(s, raw)
        inputs = cls(**values)
        inputs._cross_check()
        return inputs

    def replace(self, **changes: Any) -> "Inputs":
        """A copy with some inputs changed, checked like :meth:`from_dict`."""
        d = self.to_dict()
        d.update(changes)
        return Inputs.from_dict(d)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping of every input key (the inverse of :meth:`from_dict`)."""
        out: dict[str, Any] = {}
        for s in SPECS:
            v = getattr(self, s.key)
            if s.key == "f214":
                v = [[r.alt_kft, "VRB" if r.heading_vrb else r.heading_deg, int(r.variable), r.speed_kt]
                     for r in v]
            elif s.key == "range_polygon":
                v = [list(r) for r in v]
            out[s.key] = v
        return out

    # ------------------------------------------------------------------ derived facts
    @property
    def motor_ejection(self) -> bool:
        """Main deploys at (or above) apogee: the whole descent is under the main chute."""
        return self.main_ft >= self.apogee_ft

    @property
    def top_amsl_ft(self) -> float:
        return self.launch_alt_ft + self.apogee_ft

    @property
    def has_site(self) -> bool:
        return self.launch_lat_deg is not None and self.launch_lon_deg is not None

    def _cross_check(self) -> None:
        slices = math.ceil(self.apogee_ft / self.slice_ft)
        if slices > MAX_SLICES:
            raise InputError("slice_ft", f"is {_fmt(self.slice_ft)} ft, which cuts the {_fmt(self.apogee_ft)} ft descent "
                             f"into {slices:,} slices", f"at most {MAX_SLICES:,} slices: a thickness of at least "
                             f"{self.apogee_ft / MAX_SLICES:g} ft (100 ft is the paper's)")
        if (self.launch_lat_deg is None) != (self.launch_lon_deg is None):
            key = "launch_lon_deg" if self.launch_lon_deg is None else "launch_lat_deg"
            raise InputError(key, "is blank while the other coordinate is given",
                             "both latitude and longitude of the launch site, or neither")
        if self.range_radius_m is not None and self.range_polygon:
            raise InputError("range_radius_m", "is given together with a range polygon",
                             "either a radius or a polygon (clear one of them)")
        if any(len(v) == 4 and v[2] is not None for v in self.range_polygon) and not self.has_site:
            raise InputError("range_polygon", "has vertices in latitude/longitude but the launch site has none",
                             "the launch site latitude and longitude, or vertices as east/north metres")
        if self.slice_ft > self.apogee_ft:
            raise InputError("slice_ft", f"is {_fmt(self.slice_ft)} ft, more than the whole descent "
                             f"({_fmt(self.apogee_ft)} ft)", f"a thickness between 0 and {_fmt(self.apogee_ft)} ft "
                             "(100 ft is the paper's)")
        if self.drogue_diameter_in > 0 and not self.drogue_cd > 0:
            raise InputError("drogue_cd", f"is {_fmt(self.drogue_cd)} with a drogue of "
                             f"{_fmt(self.drogue_diameter_in)} in", "a number greater than 0 (about 1.5), "
                             "or set the drogue diameter to 0 for no drogue")
        # T0 - L h must stay positive over the whole descent (the density law's base).
        lapse = self.lapse_k_per_km / 1000.0
        for h_ft in (self.launch_alt_ft, self.top_amsl_ft):
            t = self.temp0_k - lapse * h_ft * FT
            if not t > 0:
                raise InputError("lapse_k_per_km", f"with T0 = {_fmt(self.temp0_k)} K gives a temperature of "
                                 f"{t:.1f} K at {_fmt(h_ft)} ft AMSL", "T0 - L*h > 0 over the descent "
                                 "(the paper's lapse rate is 8 K/km)")


SPECS: tuple[Spec, ...] = tuple(f.metadata["spec"] for f in fields(Inputs))
SPEC_BY_KEY: dict[str, Spec] = {s.key: s for s in SPECS}


# ---------------------------------------------------------------------- conversion
def _blank(v: Any) -> bool:
    return v is None or (isinstance(v, str) and not v.strip())


def _fmt(x: float) -> str:
    return f"{x:g}"


def _expected(s: Spec) -> str:
    return {
        "pos": f"a number greater than 0{_unit(s)}",
        "nonneg": f"a number, 0 or more{_unit(s)}",
        "finite": f"a number{_unit(s)}",
        "count": f"a whole number of passes from 1 to {MAX_POINTS:,}" + (", or auto" if s.key == "points" else ""),
        "seed": "a whole number 0 or more, or blank for a new seed",
        "f214": "at least one row of altitude (kft), heading (0-360 or VRB), variable (0/1), speed (kt)",
        "correlation": "0 (the paper), a length in ft greater than 0, or 'profile'",
        "halfwidth": "a number of metres greater than 0, or blank to fit the data",
        "bearing": "a bearing from 0 to 360 degrees true",
        "lat": "a latitude from -90 to 90 degrees (north positive), or blank",
        "lon": "a longitude from -180 to 180 degrees (east positive), or blank",
        "optpos": f"a number greater than 0{_unit(s)}, or blank",
        "pct": "a percentage greater than 0 and less than 100",
        "polygon": "at least 3 vertices, each as east and north metres from the pad or as latitude and longitude",
    }[s.rule]


def _unit(s: Spec) -> str:
    return f" ({s.unit})" if s.unit else ""


def to_number(key: str, v: Any, expected: str, row: int | None = None, col: int | None = None) -> float:
    """A finite float from a number or numeric text, else :class:`InputError`."""
    if isinstance(v, bool):
        raise InputError(key, f"is {v!r}, not a number", expected, row, col)
    if isinstance(v, str):
        text = v.strip().replace(",", "")
        try:
            x = float(text)
        except ValueError:
            raise InputError(key, f"is the text {v!r}, not a number", expected, row, col) from None
    elif isinstance(v, (int, float)) or hasattr(v, "__float__"):
        try:
            x = float(v)
        except (TypeError, ValueError, OverflowError):
            raise InputError(key, f"is {v!r}, not a number", expected, row, col) from None
    else:
        raise InputError(key, f"is {v!r}, not a number", expected, row, col)
    if not math.isfinite(x):
        raise InputError(key, f"is {v!r}, not a finite number", expected, row, col)
    return x


def _whole(key: str, v: Any, expected: str) -> int:
    x = to_number(key, v, expected)
    if x != int(x):
        raise InputError(key, f"is {_fmt(x)}, not a whole number", expected)
    return int(x)


def _convert(s: Spec, v: Any) -> Any:
    exp = _expected(s)
    if s.rule == "f214":
        return parse_f214(v)
    if s.rule == "seed":
        if v is None:
            return None
        n = _whole(s.key, v, exp)
        if n < 0:
            raise InputError(s.key, f"is {n}", exp)
        return n
    if s.rule == "count":
        if s.key == "points" and isinstance(v, str) and v.strip().lower() == "auto":
            return "auto"
        n = _whole(s.key, v, exp)
        if n < 1:
            raise InputError(s.key, f"is {n}", exp)
        return n
    if s.rule == "correlation":
        if isinstance(v, str) and v.strip().lower() in ("profile", "inf", "infinity", "∞"):
            return "profile"
        x = to_number(s.key, v, exp)
        if x < 0:
            raise InputError(s.key, f"is {_fmt(x)}", exp)
        return x
    if s.rule == "polygon":
        return parse_polygon(v)
    if s.rule in ("halfwidth", "optpos", "lat", "lon"):
        if v is None:
            return None
        x = to_number(s.key, v, exp)
        ok = {"lat": -90 <= x <= 90, "lon": -180 <= x <= 180}.get(s.rule, x > 0)
        if not ok:
            raise InputError(s.key, f"is {_fmt(x)}", exp)
        return x
    if s.rule in ("bearing", "pct"):
        x = to_number(s.key, v, exp)
        if not (0 <= x <= 360 if s.rule == "bearing" else 0 < x < 100):
            raise InputError(s.key, f"is {_fmt(x)}", exp)
        return x % 360.0 if s.rule == "bearing" else x
    x = to_number(s.key, v, exp)
    if s.rule == "pos" and not x > 0:
        raise InputError(s.key, f"is {_fmt(x)}", exp)
    if s.rule == "nonneg" and x < 0:
        raise InputError(s.key, f"is {_fmt(x)}", exp)
    return x


_F214_EXPECT = (
    "an altitude in thousands of ft AMSL (e.g. 24)",
    "a heading the wind blows FROM, 0 to 360 degrees true, or VRB",
    "0 or 1 (1 = variable, VRB)",
    "a speed in knots, 0 or more",
)


def parse_f214(rows: Any) -> tuple[F214Row, ...]:
    """Check F214 rows ``[alt_kft, heading, variable, speed_kt]`` and sort them by altitude.

    Blank rows are ignored. A heading of "VRB" sets the variable flag and takes the
    heading of the nearest row that has one (MODEL.md). Duplicate altitudes are an error.
    """
    if isinstance(rows, (str, bytes)) or not isinstance(rows, Iterable):
        raise InputError("f214", f"is {rows!r}", _expected(SPEC_BY_KEY["f214"]))
    parsed: list[tuple[int, float, float | None, bool, float]] = []
    for i, row in enumerate(rows):
        cells = list(row) if isinstance(row, Sequence) and not isinstance(row, str) else None
        if cells is None:
            raise InputError("f214", f"row {i + 1} is {row!r}", "four values: altitude, heading, variable, speed",
                             i)
        cells = (cells + [None] * 4)[:4] if len(cells) <= 4 else cells
        if len(cells) > 4 and not all(_blank(c) for c in cells[4:]):
            raise InputError("f214", f"row {i + 1} has {len(cells)} values",
                             "four values: altitude, heading, variable, speed", i)
        alt, hdg, var, spd = cells[:4]
        if all(_blank(c) for c in (alt, hdg, var, spd)):
            continue
        if _blank(alt):
            raise InputError("f214", "altitude is blank", _F214_EXPECT[0], i, 0)
        if _blank(hdg):
            raise InputError("f214", "heading is blank", _F214_EXPECT[1], i, 1)
        if _blank(spd):
            raise InputError("f214", "speed is blank", _F214_EXPECT[3], i, 3)
        a = to_number("f214", alt, _F214_EXPECT[0], i, 0)
        vrb = isinstance(hdg, str) and hdg.strip().upper() == "VRB"
        h = None
        if not vrb:
            h = to_number("f214", hdg, _F214_EXPECT[1], i, 1)
            if not 0 <= h <= 360:
                raise InputError("f214", f"heading is {_fmt(h)}", _F214_EXPECT[1], i, 1)
            h = h % 360.0
        if _blank(var):
            flag = False
        else:
            fv = to_number("f214", var, _F214_EXPECT[2], i, 2)
            if fv not in (0.0, 1.0):
                raise InputError("f214", f"variable flag is {_fmt(fv)}", _F214_EXPECT[2], i, 2)
            flag = fv == 1.0
        s = to_number("f214", spd, _F214_EXPECT[3], i, 3)
        if s < 0:
            raise InputError("f214", f"speed is {_fmt(s)}", _F214_EXPECT[3], i, 3)
        parsed.append((i, a, h, flag or vrb, s))
    if not parsed:
        raise InputError("f214", "has no usable rows", _expected(SPEC_BY_KEY["f214"]))
    parsed.sort(key=lambda r: r[1])
    for (i0, a0, *_), (i1, a1, *_) in zip(parsed, parsed[1:]):
        if a0 == a1:
            raise InputError("f214", f"altitude {_fmt(a1)} kft appears twice (rows {i0 + 1} and {i1 + 1})",
                             "each altitude once", i1, 0)
    known = [(a, h) for (_, a, h, _, _) in parsed if h is not None]
    if not known:
        raise InputError("f214", "every heading is VRB", "at least one row with a heading in degrees",
                         parsed[0][0], 1)
    out = []
    for (_, a, h, flag, s) in parsed:
        vrb = h is None
        if vrb:  # nearest row with a heading; ties go to the lower row
            h = min(known, key=lambda k: (abs(k[0] - a), k[0]))[1]
        out.append(F214Row(a, h, flag, s, vrb))
    return tuple(out)


_POLY_EXPECT = ("east metres from the pad", "north metres from the pad", "latitude, -90 to 90",
                "longitude, -180 to 180")


def parse_polygon(rows: Any) -> tuple:
    """Range polygon rows [east_m, north_m, lat, lon]; each row gives one of the two pairs.
    Returns rows (east, north) or (None, None, lat, lon); blank rows are ignored."""
    if rows is None:
        return ()
    if isinstance(rows, (str, bytes)) or not isinstance(rows, Iterable):
        raise InputError("range_polygon", f"is {rows!r}", _expected(SPEC_BY_KEY["range_polygon"]))
    out = []
    for i, row in enumerate(rows):
        cells = (list(row) + [None] * 4)[:4] if isinstance(row, Sequence) and not isinstance(row, str) else None
        if cells is None:
            raise InputError("range_polygon", f"row {i + 1} is {row!r}", "east, north, latitude, longitude", i)
        if all(_blank(c) for c in cells):
            continue
        en = [not _blank(c) for c in cells[:2]]
        ll = [not _blank(c) for c in cells[2:]]
        if all(en) and not any(ll):
            out.append(tuple(to_number("range_polygon", cells[j], _POLY_EXPECT[j], i, j) for j in (0, 1)))
        elif all(ll) and not any(en):
            lat = to_number("range_polygon", cells[2], _POLY_EXPECT[2], i, 2)
            lon = to_number("range_polygon", cells[3], _POLY_EXPECT[3], i, 3)
            if not -90 <= lat <= 90:
                raise InputError("range_polygon", f"latitude is {_fmt(lat)}", _POLY_EXPECT[2], i, 2)
            if not -180 <= lon <= 180:
                raise InputError("range_polygon", f"longitude is {_fmt(lon)}", _POLY_EXPECT[3], i, 3)
            out.append((None, None, lat, lon))
        else:
            col = 0 if not all(en) and any(en) else 2
            raise InputError("range_polygon", f"row {i + 1} is incomplete", "either east and north metres, or "
                             "latitude and longitude (not a mixture)", i, col)
    if 0 < len(out) < 3:
        raise InputError("range_polygon", f"has {len(out)} vertices", "at least 3 vertices", len(out) - 1)
    return tuple(out)


def paper_example() -> dict[str, Any]:
    """The paper's worked example (Figures 7-11) as an input mapping, with rho0 = 1.225."""
    d = {s.key: s.default for s in SPECS if not s.required}
    d.update(f214=[list(r) for r in PAPER_F214], apogee_ft=24000.0, main_ft=1000.0, mass_kg=8.0,
             body_diameter_in=3.0, body_length_in=70.0, fin_area_sqin=18.0, drogue_diameter_in=0.0,
             drogue_cd=1.5, main_diameter_in=60.0, main_cd=2.0, points=200, launch_alt_ft=750.0)
    return d
