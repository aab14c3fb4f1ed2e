"""``simulate``: the paper's mean pass, then the randomised passes, then their statistics."""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Callable, TypeVar

import numpy as np

from .atmosphere import density_mismatch, ideal_gas_density
from .convergence import Convergence, points_needed, standard_errors
from .decision import (CalibrationRange, Decision, ErrorModel, ModelRisk, configured_model, decide, error_models,
                       model_risk, over_limit, unchecked_sentence, wind_sentence, WIND_NO_GO_HEAD)
from .surface import SurfaceWind, rows_underground, surface_wind
from .descent import DescentProfile, mean_pass
from ..errors import InputError
from .failures import Mode, any_failure, failure_modes, left_out_words, mixture_interval
from .inputs import DESCENT_INPUT_KEYS, MAX_POINTS, POINTS_LIMIT, ROCKET_DATA_KEYS, Inputs, paper_example
from .forecast_error import age_note, check_members, forecast_points, member_landings, vector_source
from .montecarlo import BLOCK, Members, SliceNoise, block_size, landing_points, new_seed, slice_sigmas
from .parsing import whole_text
from .profiles import EXAMPLE_WINDS, TYPED, Ensemble, WindSource
from .rso import (Boundary, LandingEnergy, Outside, RsoResult, advise, apogee_offset_en, boundary_from_inputs,
                  containment_radii, outside_share, pad_outside_note, rso_result, wilson_interval)
from .ascent_run import ApogeePoint, BookAscent, ascent_warnings, fly_book, typed_point
from .stats import ScatterStats, range_bearing, summarize
from .tails import GAUSSIAN
from .touchdown import Touchdown, deployment
from .wind import WindProfile
from .wording import level_pct
from ..units import KNOT

if TYPE_CHECKING:
    from .tilt import TiltAnswer
    from .ascent_source import AscentSource

__all__ = ["Result", "ModeOutcome", "Touchdown", "deployment", "simulate", "check_warnings"]

TROPOPAUSE_FT = 36_000
#: A lowest wind row further above the launch site than this (ft) leaves the low descent, where
#: the main drifts longest, in a wind nobody gave (the lowest row's, held): say so. The F214's
#: own rows below 2,000 ft are the surface and 1,000 ft (docs/MODEL.md "Wind interpolation").
LOW_WIND_GAP_FT = 1_000.0
#: Landings faster than this (m/s, about Mach 0.3) lie outside what an equilibrium descent
#: describes (docs/MODEL.md "Mid-height sampling"): say so.
MODEL_SPEED_LIMIT_MS = 100.0
#: Fewer passes than this and the 99.7 % figures rest on a handful of points: say so.
FEW_POINTS = 1000


UNITS = dict(distance="m", bearing="deg true", time="s", speed="m/s", energy="J",
             frame="relative to the sub-apogee point")


@dataclass
class ModeOutcome:
    """One failure mode of the run (docs/MODEL.md "Failure modes"): its mean pass, and, where
    it has a probability, its randomised passes. Distances in m (``east_m``/``north_m``
    from the sub-apogee point, ``pad_*`` from the pad), energies in J."""

    mode: Mode
    mean_pass: DescentProfile
    touchdown: Touchdown
    pad_east_m: float
    pad_north_m: float
    energy: LandingEnergy
    east_m: np.ndarray | None = None
    north_m: np.ndarray | None = None
    scatter: ScatterStats | None = None
    rso: RsoResult | None = None

    @property
    def key(self) -> str:
        return self.mode.key

    @property
    def flown(self) -> bool:
        """Were randomised passes flown for this mode (it has a probability)?"""
        return self.east_m is not None

    @property
    def pad_range_m(self) -> float:
        return float(range_bearing(self.pad_east_m, self.pad_north_m)[0])

    @property
    def pad_bearing_deg(self) -> float:
        return float(range_bearing(self.pad_east_m, self.pad_north_m)[1])

    @property
    def outside(self) -> Outside | None:
        return self.rso.outside if self.rso else None

    def to_dict(self) -> dict:
        mp = self.touchdown.to_dict()
        mp.update(pad_east_m=self.pad_east_m, pad_north_m=self.pad_north_m, pad_range_m=self.pad_range_m,
                  pad_bearing_deg=self.pad_bearing_deg)
        scatter = None
        if self.scatter is not None and self.rso is not None:   # a flown mode has both
            scatter = self.scatter.to_dict()
            scatter["pad_frame"] = self.rso.pad_stats.to_dict()
            scatter["containment_radii_m"] = {f"{p:g}": v for p, v in self.rso.radii.items()}
        return dict(mode=self.key, label=self.mode.describe(), probability=self.mode.probability if self.mode.given
                    else None, chance=self.mode.chance,
                    same_as=list(self.mode.same_as), deployment=self.touchdown.deployment, mean_pass=mp,
                    scatter=scatter, probability_outside=self.outside.to_dict() if self.outside else None,
                    landing_energy_j=self.energy.to_dict())


@dataclass(frozen=True)
class CombinedOutside:
    """P(outside) = sum over the modes of p(mode) P(outside | mode), with its 95 % MOVER
    interval, under the configured error model."""

    p: float
    ci_low: float
    ci_high: float
    threshold: float
    verdict: str
    terms: tuple[tuple[str, float, float, float, float], ...]   # (mode, probability, P, low, high)
    left_out: str = ""   # the descents it leaves out, their chance not given (failures.left_out_words)

    def to_dict(self) -> dict:
        return dict(p=self.p, ci_low=self.ci_low, ci_high=self.ci_high, threshold=self.threshold,
                    verdict=self.verdict, terms=[dict(mode=k, probability=w, p=p, ci_low=lo, ci_high=hi)
                                                 for k, w, p, lo, hi in self.terms], left_out=self.left_out or None)


_T = TypeVar("_T")


def _flown(part: _T | None) -> _T:
    """A part of a flown mode (its landings, scatter, pad frame, P(outside)): the nominal
    descent is always flown, and against a boundary every mode with a chance is."""
    if part is None:
        raise ValueError("a descent that was not flown has no landings")
    return part


@dataclass
class Result:

    """A finished run. Distances in m relative to the sub-apogee point, bearings in deg true,
    times in s, speeds in m/s, energies in J.

    ``modes[0]`` is the nominal descent: the mean pass, the landings, the scatter and the
    pad frame of the run are its own (the properties below)."""

    inputs: Inputs
    wind: WindProfile
    seed: int
    model: str
    convergence: Convergence
    modes: list[ModeOutcome]
    warnings: list[str] = field(default_factory=list)
    wind_source: WindSource = TYPED
    combined: CombinedOutside | None = None
    decision: Decision | None = None
    surface: SurfaceWind = SurfaceWind(None, None, "not computed")
    rocket_source: str = "typed"   # "from DESIGN (...)" when driftsheet import filled the rocket
    #: The answer of the book's Tilt sheet (`driftsheet tilt`), for the report: None where it has none.
    rod_tilt: TiltAnswer | None = None
    passes_source: str = "the inputs as typed"   # or the command line's --points/--seed, said with the cells
    #: With ``keep_passes``: for each error model, in the order of ``decision.risks``, the
    #: (weight, passes) of the modes that made its risk, so a moved pad can be judged as the run
    #: judged its own (``limits.pad_risk``).
    kept: tuple[tuple[tuple[float, "Flight"], ...], ...] = ()
    #: Where the descent starts: apogee as typed, or flown (``ascent`` = yes).
    apogee: ApogeePoint | None = None
    #: With the ascent on, the inputs as the book has them (``inputs`` holds the flown apogee).
    typed_inputs: Inputs | None = None

    @property
    def book_inputs(self) -> Inputs:
        """The inputs as the book has them: what a later run compares its own with."""
        return self.typed_inputs or self.inputs

    @property
    def apogee_point(self) -> ApogeePoint:
        """Where the descent starts: flown (``ascent`` = yes) or as typed."""
        return self.apogee or typed_point(self.inputs)

    #: The nominal descent's range of P(outside) over the calibration's range of the error's scale,
    #: under the book's model (the forecast model only; ``ModelRisk.calibration`` is each model's, combined).
    calibration: CalibrationRange | None = None

    @property
    def surface_wind_mph(self) -> float | None:
        """The surface wind at the pad (mph), None where it is not known."""
        return self.surface.mph

    @property
    def nominal(self) -> ModeOutcome:
        return self.modes[0]

    @property
    def mean_pass(self) -> DescentProfile:
        return self.nominal.mean_pass

    @property
    def touchdown(self) -> Touchdown:
        return self.nominal.touchdown

    @property
    def east_m(self) -> np.ndarray:
        return _flown(self.nominal.east_m)

    @property
    def north_m(self) -> np.ndarray:
        return _flown(self.nominal.north_m)

    @property
    def scatter(self) -> ScatterStats:
        return _flown(self.nominal.scatter)

    @property
    def rso(self) -> RsoResult:
        return _flown(self.nominal.rso)

    @property
    def points(self) -> int:
        return int(self.east_m.size)

    @property
    def deployment(self) -> str:
        return self.touchdown.deployment

    @property
    def wind_over_limit(self) -> bool:
        """Is the surface wind above the safety code's limit (surface_wind_limit_mph)?"""
        return over_limit(self.surface, self.inputs.surface_wind_limit_mph)

    @property
    def advice(self) -> str:
        """The go/no-go advice (most cautious error model, combined over failure modes), or
        the containment radii where there is no boundary; NO-GO in a wind over the limit."""
        if self.decision:
            return self.decision.advice
        limit = self.inputs.surface_wind_limit_mph
        if self.wind_over_limit:
            return f"Advice: {WIND_NO_GO_HEAD}. {wind_sentence(self.surface, limit)} {self.rso.advice}"
        return " ".join(filter(None, (self.rso.advice, unchecked_sentence(self.surface, limit))))

    @property
    def p_places(self) -> int:
        """The decimals of a per cent every P(outside) of this run is shown to: two, or more
        where a bound would otherwise read as the threshold (wording.band_places)."""
        return self.decision.places if self.decision else 2

    @property
    def verdict(self) -> str | None:
        """"go", "no-go" or "undecided"; without a boundary, "no-go" for the wind alone, else None."""
        if self.decision:
            return self.decision.verdict
        return "no-go" if self.wind_over_limit else None

    @property
    def failures_set(self) -> bool:
        return any_failure(self.inputs)

    @property
    def failures_flown(self) -> bool:
        """Were any failure mode's passes flown (it has a probability)? Their landings are then
        drawn and listed beside the nominal descent's."""
        return any(o.flown for o in self.modes[1:])

    @property
    def nominal_note(self) -> str:
        """Whose the figures round the pad are where failure modes are set (the nominal
        descent's: a failure can land further out, as where the wind blows back over the pad
        and a fast fall stays under an offset apogee); else ""."""
        return ("the nominal descent's, every chute opening; each failure mode's is in the failure-mode table"
                if self.failures_set else "")

    def range_bearing(self):
        """Range (m) and bearing (deg true) of every randomised landing."""
        return range_bearing(self.east_m, self.north_m)

    def _outside_label(self) -> dict[str, Any]:
        """What the JSON's ``probability_outside`` is: the nominal descent's share under the
        book's error model. Where the advice follows another figure (the failure modes
        combined, or a more cautious model), it is not worded as the advice, so that a script
        reading it cannot take its verdict for the run's."""
        d = self.decision
        decides = d is not None and d.driver.configured and not d.driver.combined and not self.wind_over_limit
        label: dict[str, Any] = dict(descent="nominal", model=d.book_model.key if d else None, decides=decides)
        if not decides:
            follows = ("the surface wind over its limit" if self.wind_over_limit else
                       "combined_probability_outside (all descents, weighted by their chances)"
                       if d is None or d.driver.configured else
                       f"the {d.driver.model.key} model (advice_rule cautious: advice_by_error_model)")
            label.update(advice=None, note=f"the nominal descent's own share under the book's error model; the "
                                           f"run's advice and verdict follow {follows}")
        return label

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready results."""
        scatter = self.scatter.to_dict()
        scatter.update(seed=self.seed, sd_east_m=self.scatter.sd_east_m, sd_north_m=self.scatter.sd_north_m,
                       corr_en=self.scatter.corr_en)
        out: dict[str, Any] = {
            "mean_pass": self.touchdown.to_dict(),
            "scatter": scatter,
            "warnings": list(self.warnings),
            "model": self.model,
            "wind_source": self.wind_source.to_dict(),
            "rocket_source": self.rocket_source,
            "rod_tilt": self.rod_tilt.to_dict() if self.rod_tilt else None,
            "apogee": self.apogee_point.to_dict(),
            "passes_source": self.passes_source,
            "units": dict(UNITS),
            "inputs": self.book_inputs.to_dict(),
        }
        out.update(self.rso.to_dict(self.inputs))
        if out["probability_outside"] is not None:
            out["probability_outside"].update(self._outside_label())
            out["probability_outside"]["calibration_range"] = self.calibration.to_dict() if self.calibration else None
            out["probability_outside"]["interval_decided_on"] = "the Monte-Carlo interval (ci_low to ci_high)"
        out["advice"] = self.advice
        out["verdict"] = self.verdict
        # a "go" whose surface-wind check could not run is GO on the landings only: a script that
        # reads the verdict alone must see that too (issue 36)
        out["surface_wind_checked"] = bool(self.surface.known)
        out["go_on_landings_only"] = self.verdict == "go" and not self.surface.known
        out["surface_wind_mph"] = self.surface_wind_mph
        out["surface_wind"] = self.surface.to_dict()
        out["failure_modes"] = [m.to_dict() for m in self.modes]
        out["combined_probability_outside"] = self.combined.to_dict() if self.combined else None
        out["advice_by_error_model"] = self.decision.to_dict() if self.decision else None
        out["convergence"] = self.convergence.to_dict()
        return out


#: The rocket and its descent: where every one still holds the paper's example, as a new
#: template does, the run says so (advice for the paper's rocket is not advice for yours).
ROCKET_KEYS = DESCENT_INPUT_KEYS + ROCKET_DATA_KEYS


def example_rocket_note(inp: Inputs) -> str | None:
    """A warning where the rocket is the template's example (the paper's), else None."""
    paper = paper_example()
    if any(getattr(inp, k) != paper[k] for k in ROCKET_KEYS):
        return None
    return (f"The rocket is the template's example, the paper's ({inp.apogee_ft:,.0f} ft apogee, main at "
            f"{inp.main_ft:,.0f} ft, {inp.mass_kg:g} kg, a {inp.main_diameter_in:g} in main): if it is not yours, "
            f"type your own into Descent Input and Rocket Data, or import its design with driftsheet import")


def example_winds(inp: Inputs) -> bool:
    """Are the F214 rows the template's example (the paper's Figure 7), untouched?"""
    return inp.f214_input == _paper_f214()


def example_winds_note(inp: Inputs) -> str | None:
    """A warning where the F214 rows are the template's example, else None: a run on them
    flies the paper's day, not today's."""
    if not example_winds(inp):
        return None
    return ("The F214 rows are the template's example, the paper's Figure 7, not a forecast of your launch: fetch "
            "today's winds with driftsheet wind, or type the Met Office F214's")


@functools.lru_cache(maxsize=1)
def _paper_f214() -> tuple:
    return Inputs.from_dict(paper_example()).f214_input


def check_warnings(inp: Inputs, wind: WindProfile) -> list[str]:
    """The conditions the paper (and docs/MODEL.md "Wind interpolation", "Density law") warn about but still run."""
    out = [n for n in (example_rocket_note(inp), example_winds_note(inp)) if n]
    if inp.top_amsl_ft > wind.top_ft:
        out.append(f"Apogee is {inp.top_amsl_ft:,.0f} ft AMSL (launch site {inp.launch_alt_ft:,.0f} + apogee "
                   f"{inp.apogee_ft:,.0f} ft), above the top of the wind data at {wind.top_ft:,.0f} ft: the "
                   f"top row's wind is held above it")
    gap = wind.bottom_ft - inp.launch_alt_ft
    if gap > LOW_WIND_GAP_FT:
        held = ("the whole descent" if wind.bottom_ft >= inp.top_amsl_ft else
                f"the descent's lowest {gap:,.0f} ft, down to the ground")
        out.append(f"The lowest wind row is {wind.bottom_ft:,.0f} ft AMSL, {gap:,.0f} ft above the launch site: its "
                   f"wind is held over {held}, where no wind was given. Give the lower rows (the F214's surface "
                   f"and 1,000 ft winds)")
    under = rows_underground(inp, wind)
    if under:
        out.append(under)
    mismatch = density_mismatch(inp.density0, inp.pressure_mb, inp.temp0_k, inp.gas_constant)
    if mismatch > 0.02:
        out.append(f"Sea level density {inp.density0:g} kg/m³ differs by {100 * mismatch:.1f} % from P0/(R T0) = "
                   f"{ideal_gas_density(inp.pressure_mb, inp.temp0_k, inp.gas_constant):.4f} kg/m³: check the "
                   f"Atmospheric Density Model")
    if inp.top_amsl_ft > TROPOPAUSE_FT:
        out.append(f"Apogee is {inp.top_amsl_ft:,.0f} ft AMSL, above the tropopause (about {TROPOPAUSE_FT:,} ft): the "
                   f"paper's density law (a constant lapse rate) and the F214 do not describe the air up there")
    if inp.main_ft > inp.apogee_ft:
        out.append(f"Main chute altitude {inp.main_ft:,.0f} ft is above apogee {inp.apogee_ft:,.0f} ft: treated "
                   f"as motor ejection (the whole descent under the main chute)")
    if inp.main_ft == 0 and inp.main_diameter_in > 0:
        out.append("Main chute altitude is 0 ft AGL: the main would open at the ground, so the whole descent is "
                   "flown without it (under the drogue, or the body alone). Type the altitude it deploys at, or 0 in "
                   "main_diameter_in if the rocket has no main")
    sw = surface_wind(inp, wind)
    if not sw.known:
        out.append(f"No surface wind is known ({sw.source}): the safety code's {inp.surface_wind_limit_mph:g} mph "
                   f"limit was not checked. Type the wind measured or forecast at the pad (surface_wind_kt), or give "
                   f"the F214's surface row")
    elif over_limit(sw, inp.surface_wind_limit_mph):
        out.append(f"The surface wind at the launch site is {sw.mph_text(inp.surface_wind_limit_mph)} mph ({sw.source}), above the safety code's "
                   f"{inp.surface_wind_limit_mph:g} mph limit: no launch in it")
    return out


def age_warning(inp: Inputs, configured: ErrorModel, compared: bool, wind_source: WindSource) -> str | None:
    """Why the forecast error is too small for the winds' lead (forecast_error.age_note), where
    the forecast model flies the passes or is one of the models compared (its deep σ grows
    with the age); else None."""
    flies_forecast = configured.key == "forecast"
    if flies_forecast or (compared and (inp.error_model == "forecast" or inp.advice_rule == "cautious")):
        return age_note(inp, wind_source.valid_time, wind_source.fetched, scatter=flies_forecast)
    return None


AUTO_START = 20 * BLOCK  # first batch of points = auto
#: Factors on both σ, evenly from sigma_scale_low to sigma_scale_high, at which the calibration's
#: range of P(outside) is taken (its lowest and highest; the ends alone where it is monotonic).
CALIBRATION_STEPS = 5
MAX_WORK = 10_000_000_000  # slice-passes (points x slices) a run may take without allow_many_points


def ensemble_members(ensemble: Ensemble | None, prof: DescentProfile) -> Members:
    """Each member's wind along the slices of the mean pass (mid-heights, ft AMSL)."""
    if ensemble is None or not ensemble.members:
        raise InputError("error_model", "is ensemble, but there are no ensemble members to use",
                         "forecast, or fetch members first: driftsheet wind BOOK --ensemble ecmwf_ifs025")
    speeds, dirs = [], []
    for rows in ensemble.members:
        w = WindProfile.from_rows(rows)
        speeds.append(w.speed_kt_at(prof.mid_amsl_ft) * KNOT)
        dirs.append(w.heading_deg_at(prof.mid_amsl_ft))
    return Members(np.array(speeds, dtype=float), np.array(dirs, dtype=float))


class Setup:
    """What every pass of one run shares, built once: each mode's mean pass and slice noise,
    the ensemble's winds along the slices, the boundary and the apogee offset. Every error
    model and every mode then only flies passes."""

    def __init__(self, inp: Inputs, wind: WindProfile, ensemble: Ensemble | None, seed: int, workers: int | None,
                 ascent: BookAscent | None = None):
        from .geo import to_east_north
        self.inp, self.wind, self.ensemble, self.seed, self.workers = inp, wind, ensemble, seed, workers
        self.modes = failure_modes(inp)
        self.profiles = {m.key: mean_pass(m.inputs, wind) for m in self.modes}
        self.ascent = ascent
        self._response: dict = {}
        self._shifts: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.noise: dict[str, SliceNoise] = {m.key: slice_sigmas(m.inputs, self.profiles[m.key]) for m in self.modes}
        self._members: dict[str, Members] = {}
        self.offset = apogee_offset_en(inp)
        self.boundary: Boundary = boundary_from_inputs(inp, to_east_north)
        self.to_east_north = to_east_north

    @property
    def has_ensemble(self) -> bool:
        return self.ensemble is not None and bool(self.ensemble.members)

    def members(self, key: str) -> Members:
        if key not in self._members:
            self._members[key] = ensemble_members(self.ensemble, self.profiles[key])
        return self._members[key]

    def response(self, vector):
        """The ascent's apogee answering the forecast error ``vector`` along the nominal descent's
        slices (with the ascent on), built once for each error."""
        from .ascent_response import MAX_ASCENT_SLICES, ascent_response
        key = (vector.sigma_deep_ms, vector.sigma_local_ms, vector.length_ft)
        if key not in self._response:
            prof = self.profiles[self.modes[0].key]
            if prof.n > MAX_ASCENT_SLICES:
                raise InputError("slice_ft", f"is {self.inp.slice_ft:g} ft: {prof.n:,} slices, and the ascent's answer "
                                 f"to the wind errors flies four ascents a slice", f"at most {MAX_ASCENT_SLICES:,} "
                                 f"slices with the ascent on: a thickness of at least "
                                 f"{self.inp.apogee_ft / MAX_ASCENT_SLICES:,.0f} ft")
            a = self.ascent
            assert a is not None, "the ascent's answer is asked for only with the ascent on"
            self._response[key] = ascent_response(a.data, a.rod, a.atmosphere, self.wind, self.inp.launch_alt_ft, prof,
                                                  *key)
        return self._response[key]

    def ascent_moments(self, mode: Mode, vector) -> tuple[tuple[float, float] | None, np.ndarray | None]:
        """With the ascent on, the forecast error's landing mean shift (east, north m) and 2 x 2
        covariance for ``mode`` with the apogee's answer (the local part's alone under the
        ensemble, whose members fly their own ascents); else (None, None)."""
        if self.ascent is None:
            return None, None
        shift, cov = self.response(vector).moments(self.profiles[mode.key])
        return (float(shift[0]), float(shift[1])), cov

    def member_shifts(self, key: str):
        """With the ascent on, each ensemble member's own apogee shift (east, north m)."""
        if self.ascent is None:
            return None
        if key not in self._shifts:
            from .ascent_response import member_shifts
            a = self.ascent
            assert self.ensemble is not None, "members' shifts are asked for only under the ensemble"
            self._shifts[key] = member_shifts(a.data, a.rod, a.atmosphere,
                                              [WindProfile.from_rows(r) for r in self.ensemble.members],
                                              self.inp.launch_alt_ft, a.apogee, self.profiles[key])
        return self._shifts[key]

    def fly(self, mode: Mode, model: ErrorModel, n: int, progress=None, first_block: int = 0) -> Flight:
        """``n`` passes of ``mode`` under ``model``: east and north (m, from the sub-apogee
        point), and under the ensemble each pass's standard deep draw of the members' fit
        (:mod:`.ensemble_fit`). With the ascent on, the forecast error moves each pass's apogee
        too (docs/MODEL.md "The ascent in the Monte-Carlo passes")."""
        members = self.members(mode.key) if model.ensemble else None
        if members is not None:
            check_members(members.count)
        picks = np.empty((2, n)) if members is not None else None
        if model.vector is not None:   # forecast, ensemble: drawn from their exact distribution
            vector = model.vector if members is None else replace(model.vector, sigma_deep_ms=0.0)
            bias, cov = self.ascent_moments(mode, vector)
            shift = self.member_shifts(mode.key) if bias is not None and members is not None else None
            e, nn = forecast_points(self.profiles[mode.key], model.vector, n, self.seed, first_block=first_block,
                                    stream=mode.stream, members=members, picks=picks, cov=cov, shift=shift, bias=bias)
            if progress:
                progress(n, n)
        else:
            e, nn = landing_points(self.profiles[mode.key], self.noise[mode.key], n, self.seed, model.correlation_ft,
                                   workers=self.workers, progress=progress, first_block=first_block,
                                   stream=mode.stream)
        return Flight(e, nn, picks, members.count if members is not None else 0,
                      model.vector.dof if model.vector is not None else GAUSSIAN)

    def member_count(self, mode: Mode) -> tuple[int, int, float, float]:
        """How many of the ensemble members' own mean passes (with the ascent on, from their own
        apogees) land outside the boundary, of how many, and the Wilson interval of that count:
        the distribution-free figure, information only."""
        me, mn = member_landings(self.profiles[mode.key], self.members(mode.key))
        shift = self.member_shifts(mode.key)
        if shift is not None:
            me, mn = me + shift[0], mn + shift[1]
        k = int(np.count_nonzero(self.outside(me, mn)))
        return (k, me.size, *wilson_interval(k, me.size))

    def outside(self, east: np.ndarray, north: np.ndarray) -> np.ndarray:
        """Which landings (sub-apogee frame) fall outside the boundary."""
        return ~self.boundary.inside(east + self.offset[0], north + self.offset[1])

    def scaled_shares(self, mode: Mode, flight: Flight, factors: np.ndarray) -> np.ndarray:
        """P(outside) of ``flight`` with every pass's offset from the mode's mean pass times each
        of ``factors``: exactly the passes of both σ times that factor (the same draws), so the
        calibration's range needs no passes of its own."""
        prof = self.profiles[mode.key]
        ce, cn = prof.landing_east_m, prof.landing_north_m
        return np.array([float(np.mean(self.outside(ce + k * (flight.east - ce), cn + k * (flight.north - cn))))
                         for k in factors])

    def calibration(self, model: ErrorModel, weighted: list[tuple[float, Mode, Flight]]) -> CalibrationRange | None:
        """The range of P(outside) (combined over the weighted modes) over the calibration's
        range of the error's scale, for the forecast model; None for the paper's and the
        ensemble (whose members set the deep error and carry their own uncertainty)."""
        if model.vector is None or model.ensemble:
            return None
        factors = np.linspace(self.inp.sigma_scale_low, self.inp.sigma_scale_high, CALIBRATION_STEPS)
        total = sum(w * self.scaled_shares(m, f, factors) for w, m, f in weighted)
        return CalibrationRange(float(np.min(total)), float(np.max(total)), self.inp.sigma_scale_low,
                                self.inp.sigma_scale_high)

    def share_outside(self, flight: Flight) -> tuple[int, int, float, float, float]:
        """(outside, passes, P, low, high) of a flight: the Wilson interval, or under the
        ensemble the interval that holds the members' sampling uncertainty too
        (:func:`.ensemble_fit.ensemble_interval`)."""
        out = self.outside(flight.east, flight.north)
        return (int(np.count_nonzero(out)), int(out.size), *outside_share(out, flight.picks, flight.members, self.seed))

    def analyse(self, mode: Mode, flight: Flight) -> RsoResult:
        prof = self.profiles[mode.key]
        rso = rso_result(mode.inputs, flight.east, flight.north, prof.landing_east_m, prof.landing_north_m,
                         prof.landing_energy_j, self.to_east_north, flight.dof)
        if rso.outside is not None and flight.picks is not None:  # the interval the members' sampling allows
            k, n, _p, lo, hi = self.share_outside(flight)
            rso = replace(rso, outside=advise(k, n, self.inp.outside_threshold_pct / 100.0, (lo, hi)))
        return rso

    def outcome(self, mode: Mode, flight: Flight | None = None, rso: RsoResult | None = None) -> ModeOutcome:
        prof = self.profiles[mode.key]
        oe, on = self.offset
        out = ModeOutcome(mode, prof, Touchdown.of(mode.inputs, prof), prof.landing_east_m + oe,
                          prof.landing_north_m + on, LandingEnergy(prof.landing_energy_j, self.inp.energy_threshold_j))
        if flight is not None:
            out.east_m, out.north_m = flight.east, flight.north
            out.scatter = summarize(flight.east, flight.north, flight.dof)
            out.rso = rso or self.analyse(mode, flight)
        return out


@dataclass(frozen=True)
class Flight:
    """The randomised passes of one mode under one error model: east and north (m, from the
    sub-apogee point); under the ensemble, each pass's standard deep draw of the members' fit
    (2 x passes) and how many members there are;
    the degrees of freedom of the distribution they are drawn from (:mod:`.tails`)."""

    east: np.ndarray
    north: np.ndarray
    picks: np.ndarray | None = None
    members: int = 0
    dof: float = math.inf

    def __iter__(self):  # e, n = flight
        return iter((self.east, self.north))

    def joined(self, more: "Flight") -> "Flight":
        picks = None if self.picks is None else np.concatenate([self.picks, more.picks], axis=1)
        return Flight(np.concatenate([self.east, more.east]), np.concatenate([self.north, more.north]), picks,
                      self.members, self.dof)


class _Extra:
    """Progress over the passes a run adds after its own (failure modes, other error models)."""

    def __init__(self, progress, total: int):
        self.progress, self.total, self.done = progress, total, 0

    def part(self):
        if not self.progress:
            return None
        base = self.done
        return lambda done, _total: self.progress(base + done, self.total)

    def add(self, n: int) -> None:
        self.done += n


def simulate(inputs: Inputs | dict, points: int | str | None = None, seed: int | None = None, *,
             progress: Callable[[int, int], None] | None = None, workers: int | None = None,
             allow_many_points: bool = False, ensemble: Ensemble | None = None,
             wind_source: WindSource = TYPED, compare_models: bool = True, keep_passes: bool = False,
             ascent: "AscentSource | None" = None, **overrides: Any) -> Result:
    """Run the model: the mean pass and ``points`` randomised passes (or ``"auto"``: batches
    until the standard errors meet the tolerances, up to ``auto_max_points``).

    ``points``, ``seed`` and any other input key given as a keyword override the inputs.
    With no seed anywhere a new one is drawn and recorded in the result, so every run can
    be repeated exactly. Under the ensemble (``error_model`` ensemble, or forecast with
    ``ensemble`` given), the members of ``ensemble`` are fitted as the deep error.

    Every failure mode gets its mean pass; those with a probability get as many randomised
    passes as the nominal descent, on their own streams. With a range boundary (and
    ``compare_models``), P(outside) is also found under the paper's model, ``profile`` and
    the ensemble (``ensemble`` given), with the same seed and at most ``compare_max_points``
    passes each (their intervals are their own passes'); the advice follows the book's
    model, or the most cautious with ``advice_rule`` cautious. ``keep_passes`` keeps every
    model's passes in the result (``Result.kept``).
    """
    inp = inputs if isinstance(inputs, Inputs) else Inputs.from_dict(inputs)
    changes = dict(overrides)
    if points is not None:
        changes["points"] = points
    if seed is not None:
        changes["seed"] = seed
    if changes:
        inp = inp.replace(**changes)
    cap = inp.auto_max_points if inp.points == "auto" else int(inp.points)
    if cap > POINTS_LIMIT:
        key = "auto_max_points" if inp.points == "auto" else "points"
        raise InputError(key, f"is {whole_text(cap)}", f"at most {POINTS_LIMIT:,} even with allow_many_points (each "
                         f"pass's landing is held in memory)")
    if cap > MAX_POINTS and not allow_many_points:
        key = "auto_max_points" if inp.points == "auto" else "points"
        raise InputError(key, f"is {whole_text(cap)}", f"at most {MAX_POINTS:,} (pass allow_many_points, "
                         "or --allow-many-points, to run more)")
    wind = WindProfile.from_rows(inp.f214_input)
    book_ascent = point = None
    typed_inputs = None
    if inp.ascent:   # apogee and its offset flown in these winds (docs/MODEL.md "The ascent")
        typed_inputs = inp
        inp, book_ascent, point = fly_book(inp, ascent, wind)
    warnings = check_warnings(inp, wind)
    if book_ascent is not None:
        warnings += ascent_warnings(book_ascent)
    example = example_rocket_note(typed_inputs) if typed_inputs is not None else None
    if example and example not in warnings:   # the rocket as typed is the paper's, whatever apogee it flies
        warnings.insert(0, example)
    if wind_source.kind == TYPED.kind and example_winds(inp):   # nobody typed these for this launch
        wind_source = EXAMPLE_WINDS
    run_seed = inp.seed if inp.seed is not None else new_seed()
    setup = Setup(inp, wind, ensemble, run_seed, workers, book_ascent)
    nominal = setup.modes[0]
    for m in setup.modes:
        v = setup.profiles[m.key].landing_speed_ms
        if v > MODEL_SPEED_LIMIT_MS:
            warnings.append(f"{m.describe()}: the mean pass lands at {v:,.0f} m/s, far above the "
                            f"{MODEL_SPEED_LIMIT_MS:.0f} m/s that an equilibrium descent under a parachute or a "
                            f"tumbling body can describe (air is no longer incompressible and the fall never reaches "
                            f"its equilibrium speed); check the mass, the diameters and the Cd")
    prof = setup.profiles[nominal.key]
    if cap * prof.n > MAX_WORK and not allow_many_points:
        key = "auto_max_points" if inp.points == "auto" else "points"
        raise InputError(key, f"is {whole_text(cap)}: {whole_text(cap)} passes through {prof.n:,} slices is {cap * prof.n:.1e} "
                         f"slice-passes, which would take minutes", f"at most {MAX_WORK // prof.n:,} passes for "
                         f"this descent (or thicker slices, or --allow-many-points)")
    block = block_size(prof.n)
    if inp.error_model == "ensemble" and not setup.has_ensemble:
        setup.members(nominal.key)   # says what to do
    configured = configured_model(inp, setup.has_ensemble)
    compared = compare_models and setup.boundary.kind != "none"   # the other models are flown only against a boundary
    late = age_warning(inp, configured, compared, wind_source)
    if late:
        warnings.append(late)
    error_model = configured.name
    if configured.vector is not None:
        error_model += f" at a forecast age of {inp.forecast_age_h:g} h; {vector_source(inp)}"
    if configured.ensemble:
        members = setup.members(nominal.key)   # raises without an ensemble
        assert ensemble is not None and configured.vector is not None
        error_model = (f"ensemble: the {members.count} members of {ensemble.model} (valid {ensemble.valid_time}) "
                       f"fitted as the deep error (their landings' mean and spread, with the sampling uncertainty of "
                       f"{members.count} members), the local forecast error on top (σ local "
                       f"{configured.vector.sigma_local_ms:.2f} m/s, L {configured.vector.length_ft:,.0f} ft)"
                       + (f"; {configured.reason}" if configured.reason else ""))
        wind_source = WindSource(wind_source.kind, wind_source.model, wind_source.valid_time, wind_source.fetched,
                                 members.count, wind_source.detail, ensemble.model)

    def passes(n: int, first_block: int = 0) -> Flight:
        return setup.fly(nominal, configured, n, progress, first_block)

    def analyse(f: Flight):
        rso = setup.analyse(nominal, f)
        ses = standard_errors(f.east, f.north, np.hypot(f.east, f.north), np.hypot(rso.pad_east_m, rso.pad_north_m),
                              rso.outside.outside if rso.outside else None)
        return rso, ses

    if inp.points == "auto":
        flight = passes(min(max(AUTO_START // block, 1) * block, cap))
        while True:
            east = flight.east
            rso, ses = analyse(flight)
            tol_r = inp.auto_radius_tol_pct / 100.0 * rso.radii[0.997]
            tol_p = inp.auto_p_tol_pp / 100.0
            need = points_needed(east.size, ses.radius_997_m, tol_r)
            if ses.p_outside is not None:
                need = max(need, points_needed(east.size, ses.p_outside, tol_p))
            converged = need <= east.size
            if converged or east.size >= cap:
                break
            target = min(cap, max(east.size + block, int(math.ceil(need * 1.1 / block)) * block))
            flight = flight.joined(passes(target - east.size, first_block=east.size // block))
        if not converged:
            warnings.append(f"points = auto stopped at the cap of {cap:,} points before the standard errors met "
                            f"their tolerances; raise auto_max_points or loosen the tolerances")
        mode = "auto: standard errors within tolerance" if converged else "auto: stopped at auto_max_points"
        convergence = Convergence(True, mode, converged, int(east.size), ses, radius_tol_m=tol_r,
                                  p_tol=tol_p if ses.p_outside is not None else None)
    else:
        flight = passes(cap)

        rso, ses = analyse(flight)
        convergence = Convergence(False, "fixed", None, int(flight.east.size), ses)
    east = flight.east
    if east.size < FEW_POINTS:
        remedy = (f"raise auto_max_points (it is {inp.auto_max_points:,}) to {FEW_POINTS * 10:,} or more"
                  if inp.points == "auto" else f"use {FEW_POINTS * 10:,} or more (or points = auto)")
        warnings.append(f"Only {east.size:,} point{'' if east.size == 1 else 's'}: the 99.7 % figures rest on a few "
                        f"landings; {remedy} for a go/no-go decision")
    n = int(east.size)
    outside_note = pad_outside_note(rso.boundary)
    if outside_note:
        warnings.append(outside_note)

    # the failure modes: every mean pass; passes where the mode has a probability
    weighted = [m for m in setup.modes if m.probability > 0]
    failing = [m for m in weighted if m is not nominal]
    others = error_models(inp, setup.has_ensemble)[1:] if compared else []
    n_cmp = min(n, inp.compare_max_points)   # the comparison models' passes, each with its own interval
    extra = _Extra(progress, n * len(failing) + n_cmp * len(others) * len(weighted))
    outcomes = [setup.outcome(nominal, flight, rso)]
    flights = {nominal.key: flight}
    for m in setup.modes[1:]:
        if m in failing:
            f = flights[m.key] = setup.fly(m, configured, n, extra.part())
            extra.add(n)
            outcomes.append(setup.outcome(m, f))
        else:
            outcomes.append(setup.outcome(m))
    failures = any_failure(inp)
    combined = None
    risks: list[ModelRisk] = []
    kept = []
    threshold = inp.outside_threshold_pct / 100.0
    if rso.outside:
        terms = [(o.key, o.mode.probability, _flown(o.outside).p, _flown(o.outside).ci_low, _flown(o.outside).ci_high)
                 for o in outcomes if o.mode.probability > 0]

        p, lo, hi = mixture_interval([t[1:] for t in terms], shared=configured.ensemble)
        if failures:
            combined = CombinedOutside(p, lo, hi, threshold, model_risk(configured, p, lo, hi, threshold, n, True,
                                                                          True).verdict, tuple(terms),
                                       left_out_words(setup.modes))
        calibration = setup.calibration(configured, [(m.probability, m, flights[m.key]) for m in weighted])
        nominal_calibration = setup.calibration(configured, [(1.0, nominal, flight)])
        risks.append(model_risk(configured, p, lo, hi, threshold, n, True, failures, terms, rso.radii[0.997],
                                calibration=calibration,
                                member_count=setup.member_count(nominal) if configured.ensemble else None))
        if keep_passes:   # only where asked: the comparisons' passes are let go otherwise
            kept.append(tuple((m.probability, flights[m.key]) for m in weighted))
        for model in others:
            terms = []
            radius = None
            passes_of = []
            flown = []
            for m in weighted:
                f = setup.fly(m, model, n_cmp, extra.part())
                extra.add(n_cmp)
                flown.append((m.probability, m, f))
                terms.append((m.key, m.probability, *setup.share_outside(f)[2:]))
                if keep_passes:
                    passes_of.append((m.probability, f))
                if m is nominal:
                    radius = containment_radii(f.east + setup.offset[0], f.north + setup.offset[1])[0.997]
            if radius is None:   # every flight fails: the nominal descent has no weight, but its radius is the table's
                f = setup.fly(nominal, model, n_cmp)
                radius = containment_radii(f.east + setup.offset[0], f.north + setup.offset[1])[0.997]
            p, lo, hi = mixture_interval([t[1:] for t in terms], shared=model.ensemble)
            risks.append(model_risk(model, p, lo, hi, threshold, n_cmp, False, failures, terms, radius,
                                    calibration=setup.calibration(model, flown),
                                    member_count=setup.member_count(nominal) if model.ensemble else None))
            if keep_passes:
                kept.append(tuple(passes_of))
    surface = surface_wind(inp, wind)
    decision = (decide(risks, threshold, surface, inp.surface_wind_limit_mph, inp.advice_rule,
                       left_out_words(setup.modes) if failures else "") if risks else None)
    if point is not None and configured.vector is None:
        warnings.append("The ascent was flown once, in the mean winds: under the paper's error model every pass starts "
                        "from that apogee (only the forecast error and the ensemble move each pass's apogee)")
    if decision and decision.driver.calibration and decision.driver.calibration.straddles(threshold):
        c = decision.driver.calibration
        warnings.append(f"The calibration's range of P(outside), {c.text(decision.places)}, the calibration flights' 95 % "
                        f"range of the error's scale, holds the {level_pct(threshold)} threshold: the advice is decided "
                        f"on the Monte-Carlo interval, and at the other end of that range it could be otherwise")
    return Result(inp, wind, run_seed, error_model, convergence, outcomes, warnings, wind_source, combined, decision,
                  surface, kept=tuple(kept), apogee=point, typed_inputs=typed_inputs,
                  calibration=nominal_calibration if rso.outside else None)
