"""The inputs of a descent: one declaration of every input, its label, unit and default.

Every key is also the workbook's defined name and the JSON key, so the template builder,
the readers and ``Inputs.from_dict`` all speak the same words. Defaults are the paper's
example (Figures 7-11) with the corrections of docs/MODEL.md "Density law" (rho0 = 1.225 kg/m3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from ..errors import InputError
from ..units import FT
from . import rules as R
from .parsing import F214Row, blank, fmt

REQUIRED = object()  # sentinel: no default
#: Input keys of driftsheet 0.1, still read: ``f214`` was renamed because Excel takes it for
#: the cell F214 and removes a defined name of that form.
LEGACY_KEYS = {"f214": "f214_input"}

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
#: No run, even with ``allow_many_points``, flies more: it holds each landing in memory (tens
#: of bytes a pass), so more than this is no machine's, and a typo such as 1e308.
POINTS_LIMIT = 10_000_000_000
#: At most this many slices in a descent.
MAX_SLICES = 100_000


@dataclass(frozen=True)
class Spec:
    """How one input is named, shown, defaulted and checked."""

    key: str
    label: str
    unit: str
    default: Any
    rule: R.Rule
    note: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def expected(self) -> str:
        """What would be right, in words (for error messages and the template's validation)."""
        return self.rule.expected(self.unit)

    @property
    def in_percent(self) -> bool:
        """Is the input a number of percent (its unit '%' or '% of ...')? A cell in a percent
        number format holds it as a fraction (Excel stores 1% as 0.01), and is read as shown."""
        return self.unit.startswith("%")


def _spec(key, label, unit, default, rule, note=""):
    return field(default=None if default is REQUIRED else default,
                 metadata={"spec": Spec(key, label, unit, default, rule, note)})


#: The inputs that are polygons (rows of east/north metres or latitude/longitude).
POLYGON_KEYS = ("range_polygon", "launch_area_polygon")
#: The descent's heights and the rocket itself (the template's Descent Input and Rocket Data
#: areas, in their order): what a design file gives, and what a flight record holds first.
DESCENT_KEYS = ("apogee_ft", "main_ft")
#: The template's Descent Input area: the heights, then the delay before the first chute opens
#: (a design file gives it; a flight record may, as an optional column).
DESCENT_INPUT_KEYS = DESCENT_KEYS + ("apogee_deploy_delay_s",)
ROCKET_DATA_KEYS = ("mass_kg", "body_diameter_in", "body_length_in", "fin_area_sqin", "drogue_diameter_in", "drogue_cd",
                    "main_diameter_in", "main_cd")


@dataclass(frozen=True)
class Inputs:
    """Everything a descent needs, in the workbook's units (docs/MODEL.md "Units").

    Build with :meth:`from_dict`; the constructor does no checking.
    """

    # F214 Input
    f214_input: tuple[F214Row, ...] = _spec("f214_input", "F214 wind forecast", "kft AMSL, ° true FROM, 0/1, kt",
                                      REQUIRED, R.F214_TABLE)
    # Descent Input
    apogee_ft: float = _spec("apogee_ft", "Apogee altitude", "ft AGL", REQUIRED, R.positive(200_000))
    main_ft: float = _spec("main_ft", "Main chute altitude", "ft AGL", REQUIRED, R.between(0, 200_000),
                           "set to the apogee for motor ejection")
    apogee_deploy_delay_s: float = _spec("apogee_deploy_delay_s", "Deploy delay after apogee", "s (0 = at apogee)",
                                         0.0, R.between(0, 60), "nothing open from apogee for this long, then the "
                                                                "first chute (a drogue's delay, a motor's ejection)")
    # Rocket Data
    mass_kg: float = _spec("mass_kg", "Rocket dry mass", "kg", REQUIRED, R.between(0.001, 10_000))
    body_diameter_in: float = _spec("body_diameter_in", "Rocket diameter", "in", REQUIRED, R.between(0.1, 200))
    body_length_in: float = _spec("body_length_in", "Rocket length", "in", REQUIRED, R.between(0.1, 5_000))
    fin_area_sqin: float = _spec("fin_area_sqin", "Area of one fin", "sq in", REQUIRED, R.between(0, 100_000))
    drogue_diameter_in: float = _spec("drogue_diameter_in", "Drogue chute diameter", "in", REQUIRED,
                                      R.between(0, 2_000), "0 = no drogue")
    drogue_cd: float = _spec("drogue_cd", "Drogue Cd", "dimensionless", REQUIRED, R.between(0, 10))
    main_diameter_in: float = _spec("main_diameter_in", "Main chute diameter", "in", REQUIRED, R.between(0, 5_000),
                                    "0 = no main (drogue or body alone to the ground)")
    main_cd: float = _spec("main_cd", "Main chute Cd", "dimensionless", REQUIRED, R.between(0.01, 10))
    # Prog Data
    points: int | str = _spec("points", "Number of points", "passes, or auto", 10_000, R.POINTS,
                              "auto: until the standard errors are within tolerance")
    launch_alt_ft: float = _spec("launch_alt_ft", "Launch site altitude", "ft AMSL", REQUIRED, R.between(-2_000, 40_000))
    seed: int | None = _spec("seed", "Random seed", "blank = new", None, R.SEED)
    # Atmospheric Density Model
    pressure_mb: float = _spec("pressure_mb", "Sea level pressure", "mb", 1013.25, R.between(1, 100_000))
    density0: float = _spec("density0", "Sea level density", "kg/m³", 1.225, R.between(0.0001, 100))
    temp0_k: float = _spec("temp0_k", "Sea level temp", "K", 288.15, R.between(10, 1_000))
    lapse_k_per_km: float = _spec("lapse_k_per_km", "Lapse rate", "K/km", 8.0, R.between(-100, 100))
    gas_constant: float = _spec("gas_constant", "Gas constant (dry air)", "J/(kg·K)", 287.04, R.between(1, 10_000))
    gravity: float = _spec("gravity", "Acceleration due to gravity", "m/s²", 9.80665, R.between(0.1, 100))
    # Model tuning (docs/MODEL.md "Randomness and variability")
    slice_ft: float = _spec("slice_ft", "Slice thickness", "ft", 100.0, R.between(1, 100_000))
    sigma_speed_low_ms: float = _spec("sigma_speed_low_ms", "Speed σ at/below boundary", "m/s", 1.33, R.between(0, 100))
    sigma_speed_high_ms: float = _spec("sigma_speed_high_ms", "Speed σ above boundary", "m/s", 2.0, R.between(0, 100))
    sigma_boundary_ft: float = _spec("sigma_boundary_ft", "σ boundary (FL180)", "ft AMSL", 18000.0, R.between(-2_000, 250_000))
    sigma_dir_deg: float = _spec("sigma_dir_deg", "Direction σ", "°", 15.0, R.between(0, 360))
    var_speed_factor: float = _spec("var_speed_factor", "VRB speed σ factor f (σ = f·v)", "× speed", 1.0,
                                    R.between(0, 100))
    var_dir_deg: float = _spec("var_dir_deg", "VRB direction σ", "°", 60.0, R.between(0, 360))
    k_random: float = _spec("k_random", "Randomness scale k_r", "×", 1.0, R.between(0, 100))
    k_variability: float = _spec("k_variability", "Variability scale k_v", "×", 1.0, R.between(0, 100))
    error_model: str = _spec("error_model", "Error model (advice follows it)", "forecast, ensemble or paper",
                             "forecast", R.ERROR_MODEL, 'docs/MODEL.md "The forecast error model"')
    sigma_deep_ms: float = _spec("sigma_deep_ms", "Forecast error: deep part σ", "m/s RMS vector", 1.21,
                                 R.between(0, 50), "one error for the whole column, each pass")
    sigma_local_ms: float = _spec("sigma_local_ms", "Forecast error: local part σ", "m/s RMS vector", 1.61,
                                  R.between(0, 50), "varies with height, AR(1) of length L")
    local_length_ft: float = _spec("local_length_ft", "Forecast error: local length L", "ft", 2000.0,
                                   R.between(1, 1_000_000))
    tail_dof: float | str = _spec("tail_dof", "Forecast error: tails ν", "degrees of freedom, or gaussian",
                                  6.3, R.TAIL_DOF, "the day-to-day scale: Student-t landings; gaussian = none")
    sigma_scale_low: float = _spec("sigma_scale_low", "Forecast error: calibration's range, low", "× both σ", 0.84,
                                   R.between(0.01, 100), "P(outside)'s calibration range: both σ times this ...")
    sigma_scale_high: float = _spec("sigma_scale_high", "Forecast error: calibration's range, high", "× both σ", 1.19,
                                    R.between(0.01, 100), "... to both σ times this (the fitted scale's 95 % interval)")
    sigma_growth_ms_per_h: float = _spec("sigma_growth_ms_per_h", "Forecast error: deep σ growth", "m/s per hour",
                                         0.13, R.between(0, 10), "with the forecast's age")
    forecast_age_h: float = _spec("forecast_age_h", "Forecast age at launch", "hours", 6.0, R.between(0, 240),
                                  "from the forecast's issue (or the sounding's launch) to the launch")
    advice_rule: str = _spec("advice_rule", "Advice follows", "advisory or cautious", "advisory", R.ADVICE_RULE,
                             "cautious: the most cautious of every model run")
    correlation_ft: float | str = _spec("correlation_ft", "Paper model: correlation λ", "ft (0 = the paper, profile)",
                                        0.0, R.CORRELATION, "used when error_model is paper")
    use_ensemble: bool = _spec("use_ensemble", "(0.2 books) ensemble members as the error", "yes/no", False,
                               R.YES_NO, "read from books before error_model; error_model replaces it")
    auto_radius_tol_pct: float = _spec("auto_radius_tol_pct", "Auto points: SE of 99.7 % radius", "% of it", 1.0,
                                       R.between(0.001, 100))
    auto_p_tol_pp: float = _spec("auto_p_tol_pp", "Auto points: SE of P(outside)", "percentage points", 0.2, R.between(0.0001, 100))
    auto_max_points: int = _spec("auto_max_points", "Auto points: at most", "passes", 2_000_000, R.COUNT)
    compare_max_points: int = _spec("compare_max_points", "Comparison models: passes at most", "passes", 200_000,
                                    R.COUNT, "the other error models' P(outside), each with its own interval")
    plot_halfwidth_m: float | None = _spec("plot_halfwidth_m", "Scatter plot half-width", "m (blank = fit)",
                                           None, R.HALF_WIDTH, "blank: the landings and the range boundary fill it")
    # Launch site and range (for the RSO)
    apogee_offset_m: float = _spec("apogee_offset_m", "Apogee offset from the pad", "m", 0.0, R.between(0, 1_000_000),
                                   "weathercocking and ascent drift")
    apogee_offset_bearing_deg: float = _spec("apogee_offset_bearing_deg", "Bearing of apogee from the pad",
                                             "° true", 0.0, R.BEARING)
    launch_lat_deg: float | None = _spec("launch_lat_deg", "Launch site latitude", "° (blank = none)", None, R.LATITUDE)
    launch_lon_deg: float | None = _spec("launch_lon_deg", "Launch site longitude", "° (east +)", None, R.LONGITUDE)
    range_radius_m: float | None = _spec("range_radius_m", "Range radius around the pad", "m (blank = none)", None,
                                         R.OPTIONAL_POSITIVE, "or give a polygon on the Range sheet")
    range_polygon: tuple = _spec("range_polygon", "Range boundary polygon", "m from the pad, or lat/lon", (),
                                 R.POLYGON_TABLE)
    launch_area_radius_m: float | None = _spec("launch_area_radius_m", "Launch area: pads within", "m of the pad "
                                               "(blank = none)", None, R.OPTIONAL_POSITIVE,
                                               "or give a polygon on the Range sheet; driftsheet "
                                               "limits finds the best pad in it")
    launch_area_polygon: tuple = _spec("launch_area_polygon", "Launch area polygon", "m from the pad, or lat/lon", (),
                                       R.POLYGON_TABLE)
    outside_threshold_pct: float = _spec("outside_threshold_pct", "Go/no-go threshold on P(outside)", "%", 1.0,
                                         R.PERCENT)
    energy_threshold_j: float = _spec("energy_threshold_j", "Landing energy threshold", "J", 20.0, R.positive(1e9),
                                      "about 20 J fractures a skull")
    surface_wind_limit_mph: float = _spec("surface_wind_limit_mph", "Surface wind limit", "mph", 20.0,
                                          R.positive(200), "the safety code's: no launch in a stronger wind")
    surface_wind_kt: float | None = _spec("surface_wind_kt", "Surface wind at the pad", "kt (blank = the wind rows)",
                                          None, R.OPTIONAL_SPEED, "measured or forecast at the pad, for the limit")
    surface_wind_from_deg: float | None = _spec("surface_wind_from_deg", "Surface wind at the pad from", "° true (blank = none)",
                                                None, R.OPTIONAL_BEARING)
    # The ascent (docs/MODEL.md "The ascent"): flown from the Ascent sheet's tables, or the apogee as typed
    ascent: bool = _spec("ascent", "Fly the ascent", "yes/no", False, R.YES_NO,
                         "yes: apogee and its offset flown in these winds from the Ascent sheet; no: as typed")
    rod_length_m: float = _spec("rod_length_m", "Launch rod (rail) length", "m", 1.0, R.between(0.01, 100),
                                "OpenRocket's default; driftsheet import takes the simulation's")
    rod_tilt_deg: float = _spec("rod_tilt_deg", "Rod tilt from vertical", "°", 0.0, R.between(0, 60))
    rod_bearing_deg: float = _spec("rod_bearing_deg", "Rod leans toward", "° true", 0.0, R.BEARING,
                                   "the bearing the rod's top leans toward")
    ascent_cd: float | None = _spec("ascent_cd", "Ascent Cd (motor file only)", "dimensionless (blank = none)", None,
                                    R.OPTIONAL_POSITIVE, "the rocket's Cd where the Ascent sheet holds a motor, "
                                                         "not a simulation")
    tilt_max_deg: float = _spec("tilt_max_deg", "Rod tilt: at most", "° from vertical", 20.0, R.between(0, 60),
                                "the safety code's; driftsheet tilt searches up to it")
    weathercock: str = _spec("weathercock", "Ascent: weathercocking", "dynamic or instant", "dynamic", R.WEATHERCOCK,
                             'docs/MODEL.md "The ascent"')
    ascent_margin_cal: float = _spec("ascent_margin_cal", "Ascent: static margin (motor file only)", "calibres", 2.4,
                                     R.between(0.01, 50), "CP behind CG in body diameters, where the Ascent sheet "
                                                          "holds a motor")
    ascent_cn_alpha: float = _spec("ascent_cn_alpha", "Ascent: normal-force slope CNα (motor file only)",
                                   "per radian", 15.0, R.between(0.1, 500),
                                   "on the body's frontal area, where the Ascent sheet holds a motor")
    # Failure modes (docs/MODEL.md "Failure modes"): the chance of each, in % of flights
    # (blank: not given, never 0: the descent is still shown, left out of the combined P(outside))
    p_main_fails_pct: float | None = _spec("p_main_fails_pct", "Main only fails (drogue works)",
                                           "% of flights (blank = not given)", None, R.CHANCE,
                                           "drogue (or body alone) to the ground; the modes exclude each "
                                           "other (README: from overall rates)")
    p_drogue_fails_pct: float | None = _spec("p_drogue_fails_pct", "Drogue only fails (main works)",
                                             "% of flights (blank = not given)", None, R.CHANCE,
                                             "body alone to the main's height, then the main")
    p_nothing_opens_pct: float | None = _spec("p_nothing_opens_pct", "Both fail (nothing opens)",
                                              "% of flights (blank = not given)", None, R.CHANCE,
                                              "body alone from apogee to the ground")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Inputs":
        """Check and convert a mapping of input keys (the workbook's defined names).

        Numbers may be given as numeric text. Unknown keys and missing required keys raise
        :class:`InputError` naming the key; so does any value out of range.
        """
        if not isinstance(d, dict):
            raise InputError("inputs", f"is a {type(d).__name__}", "a mapping of input names to values")
        d, _renamed = upgrade_keys(d)
        d, _note = legacy_error_model(d)
        known = {s.key: s for s in SPECS}
        for k in d:
            if k not in known:
                from difflib import get_close_matches
                current = [key for key in known if key not in LEGACY_INPUTS]   # an old book's keys go unsaid
                near = get_close_matches(str(k), current, n=1)
                raise InputError(str(k), "is not a driftsheet input" + (f" (did you mean {near[0]}?)" if near else ""),
                                 "one of: " + ", ".join(current))
        values: dict[str, Any] = {}
        for s in SPECS:
            raw = d.get(s.key, None)
            if blank(raw):
                if s.required:
                    raise InputError(s.key, "is missing (blank)", s.expected)
                # a blank optional input means None ("none", "fit the data", "a new seed")
                raw = None if s.rule.optional and s.key in d else s.default
            values[s.key] = s.rule.convert(s.key, raw, s.unit)
        inputs = cls(**values)
        inputs._cross_check()
        return inputs

    def replace(self, **changes: Any) -> "Inputs":
        """A copy with some inputs changed, checked like :meth:`from_dict`."""
        d = self.to_dict()
        d.update(changes)
        return Inputs.from_dict(d)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping of every input key (the inverse of :meth:`from_dict`), but the
        legacy keys: ``use_ensemble`` = False beside an ensemble run would read as if the run
        flew no members, where ``error_model`` says what it flew."""
        out: dict[str, Any] = {}
        for s in BOOK_SPECS:
            v = getattr(self, s.key)
            if s.key == "f214_input":
                v = [[r.alt_kft, "VRB" if r.heading_vrb else r.heading_deg, int(r.variable), r.speed_kt]
                     for r in v]
            elif s.key in POLYGON_KEYS:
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
    def failure_probabilities(self) -> dict[str, float]:
        """The chance (0-1) of each failure mode, by mode key; one not given counts no weight
        (:attr:`failure_given` says which were given)."""
        return {k: (v or 0.0) / 100.0 for k, v in self._failure_pct.items()}

    @property
    def failure_given(self) -> dict[str, bool]:
        """Was each failure mode's chance given (typed, 0 included), by mode key? Blank is not 0."""
        return {k: v is not None for k, v in self._failure_pct.items()}

    @property
    def _failure_pct(self) -> dict[str, float | None]:
        return {"main_fails": self.p_main_fails_pct, "drogue_fails": self.p_drogue_fails_pct,
                "nothing_opens": self.p_nothing_opens_pct}

    @property
    def has_site(self) -> bool:
        return self.launch_lat_deg is not None and self.launch_lon_deg is not None

    def _cross_check(self) -> None:
        slices = math.ceil(self.apogee_ft / self.slice_ft)
        if slices > MAX_SLICES:
            raise InputError("slice_ft", f"is {fmt(self.slice_ft)} ft, which cuts the {fmt(self.apogee_ft)} ft descent "
                             f"into {slices:,} slices", f"at most {MAX_SLICES:,} slices: a thickness of at least "
                             f"{self.apogee_ft / MAX_SLICES:g} ft (100 ft is the paper's)")
        if (self.launch_lat_deg is None) != (self.launch_lon_deg is None):
            key = "launch_lon_deg" if self.launch_lon_deg is None else "launch_lat_deg"
            raise InputError(key, "is blank while the other coordinate is given",
                             "both latitude and longitude of the launch site, or neither")
        if self.range_radius_m is not None and self.range_polygon:
            raise InputError("range_radius_m", "is given together with a range polygon",
                             "either a radius or a polygon (clear one of them)")
        if self.launch_area_radius_m is not None and self.launch_area_polygon:
            raise InputError("launch_area_radius_m", "is given together with a launch area polygon",
                             "either a radius or a polygon for the launch area (clear one of them)")
        for key in POLYGON_KEYS:
            if any(len(v) == 4 and v[2] is not None for v in getattr(self, key)) and not self.has_site:
                raise InputError(key, "has vertices in latitude/longitude but the launch site has none",
                                 "the launch site latitude and longitude, or vertices as east/north metres")
        if self.slice_ft > self.apogee_ft:
            raise InputError("slice_ft", f"is {fmt(self.slice_ft)} ft, more than the whole descent "
                             f"({fmt(self.apogee_ft)} ft)", f"a thickness between 0 and {fmt(self.apogee_ft)} ft "
                             "(100 ft is the paper's)")
        if self.drogue_diameter_in > 0 and not self.drogue_cd > 0:
            raise InputError("drogue_cd", f"is {fmt(self.drogue_cd)} with a drogue of "
                             f"{fmt(self.drogue_diameter_in)} in", "a number greater than 0 (about 1.5), "
                             "or set the drogue diameter to 0 for no drogue")
        if self.sigma_scale_low > self.sigma_scale_high:
            raise InputError("sigma_scale_low", f"is {fmt(self.sigma_scale_low)}, above sigma_scale_high "
                             f"({fmt(self.sigma_scale_high)})", "the low end of the calibration's range at most its "
                             "high end (0.84 and 1.2 are the calibration flights')")
        failing = sum(v or 0.0 for v in self._failure_pct.values())
        if failing > 100 + 1e-9:
            raise InputError("p_nothing_opens_pct", f"makes the failure probabilities add up to {failing:g} %",
                             "failure probabilities that add up to at most 100 % (the rest is the nominal descent)")
        # T0 - L h must stay positive over the whole descent (the density law's base).
        lapse = self.lapse_k_per_km / 1000.0
        for h_ft in (self.launch_alt_ft, self.top_amsl_ft):
            t = self.temp0_k - lapse * h_ft * FT
            if not t > 0:
                raise InputError("lapse_k_per_km", f"with T0 = {fmt(self.temp0_k)} K gives a temperature of "
                                 f"{t:.1f} K at {h_ft:,.0f} ft AMSL", "a lapse rate that keeps the temperature "
                                 "T0 - L*h above 0 K over the descent"
                                 + (f": under {self.temp0_k / (h_ft * FT) * 1000:.1f} K/km" if h_ft > 0 else "")
                                 + " (the paper's is 8 K/km)")


def upgrade_keys(d: dict[str, Any]) -> tuple[dict[str, Any], list[tuple[str, str]]]:
    """``d`` with driftsheet 0.1's keys renamed (see :data:`LEGACY_KEYS`), and the renames."""
    renamed = [(old, new) for old, new in LEGACY_KEYS.items() if old in d and new not in d]
    if not renamed:
        return d, []
    d = dict(d)
    for old, new in renamed:
        d[new] = d.pop(old)
    return d, renamed


def legacy_error_model(d: dict[str, Any]) -> tuple[dict[str, Any], str | None]:
    """``d`` with ``error_model`` set from the keys of books before it (driftsheet 0.2 and
    earlier: ``use_ensemble`` and ``correlation_ft``), and a line saying so; ``d`` itself and
    None when the book names its error model (or never chose one)."""
    if "error_model" in d or not ({"use_ensemble", "correlation_ft"} & set(d)):
        return d, None
    try:
        ensemble = R.YES_NO.check("use_ensemble", d["use_ensemble"]) if not blank(d.get("use_ensemble")) else False
    except InputError:
        return d, None   # the bad cell is named by the usual check
    d = dict(d, error_model="ensemble" if ensemble else "paper")
    if ensemble:
        how = ("use_ensemble = yes is read as error_model = ensemble: the members now carry the deep error and the "
               "local forecast error is added on top, where 0.2 added the paper's per-slice randomness")
    else:
        lam = d.get("correlation_ft")
        how = (f"correlation_ft = {lam if not blank(lam) else 0} is read as error_model = paper, the model it ran "
               f"before; the default is now forecast, a forecast error measured against real descents")
    return d, (f"this book has no error_model input (it predates driftsheet 0.3): its {how}. Type forecast, ensemble "
               f"or paper in error_model to choose (`driftsheet new` writes a template that has it)")


SPECS: tuple[Spec, ...] = tuple(f.metadata["spec"] for f in fields(Inputs))
SPEC_BY_KEY: dict[str, Spec] = {s.key: s for s in SPECS}
#: Inputs read from older books only, which a new book does not have (``error_model`` replaced them).
LEGACY_INPUTS = frozenset({"use_ensemble"})
#: The inputs a new book has a cell for.
BOOK_SPECS: tuple[Spec, ...] = tuple(s for s in SPECS if s.key not in LEGACY_INPUTS)


def paper_example() -> dict[str, Any]:
    """The paper's worked example (Figures 7-11) as an input mapping, with rho0 = 1.225 and 10,000
    points (the paper ran 200, which its own statistics cannot rest on)."""
    d = {s.key: s.default for s in BOOK_SPECS if not s.required}
    d.update(f214_input=[list(r) for r in PAPER_F214], apogee_ft=24000.0, main_ft=1000.0, mass_kg=8.0,
             body_diameter_in=3.0, body_length_in=70.0, fin_area_sqin=18.0, drogue_diameter_in=0.0,
             drogue_cd=1.5, main_diameter_in=60.0, main_cd=2.0, points=10_000, launch_alt_ft=750.0)
    return d
