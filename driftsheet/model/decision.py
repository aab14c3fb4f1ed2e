"""Advice that does not hang on one error model (docs/MODEL.md "Advice by error model").

The paper's independent slices give a far tighter scatter than the fully correlated
``profile`` model, and nobody yet knows which is nearer the truth. So with a range boundary
the probability of landing outside is found under the configured model, the paper's, the
``profile`` model and the ensemble (when the book has one); the go/no-go advice follows the
most cautious of them and names it. Each P(outside) is combined over the failure modes when
any has a probability. The safety code's surface-wind limit overrides a GO.
"""
from __future__ import annotations

from dataclasses import dataclass

from .inputs import Inputs
from .montecarlo import model_name
from .rso import verdict_of
from .surface import SurfaceWind

#: Most cautious first: NO-GO outranks undecided outranks GO.
RANK = {"go": 0, "undecided": 1, "no-go": 2}
#: Each verdict in a word (tables), and as the advice starts.
VERDICT_WORDS = {"go": "GO", "no-go": "NO-GO", "undecided": "undecided"}
VERDICT_HEADS = {"go": "GO is supported", "no-go": "NO-GO", "undecided": "undecided"}
TAIL = ("This is advice from an experimental, uncalibrated model about its own scatter, not a guarantee about the "
        "flight: the RSO decides.")


@dataclass(frozen=True)
class ErrorModel:
    """One way of randomising the winds: the correlation lambda (ft, 0 or "profile") and
    whether each pass flies an ensemble member."""

    key: str                       # "paper", "profile", "ar1" or "ensemble"
    correlation_ft: float | str
    ensemble: bool

    @property
    def name(self) -> str:
        if self.ensemble:
            return f"ensemble (members as the forecast error, {model_name(self.correlation_ft)} on top)"
        return model_name(self.correlation_ft)

    @property
    def short(self) -> str:
        """The model in a word or two: paper, profile, ensemble, or its lambda."""
        return f"λ = {self.correlation_ft:g} ft" if self.key == "ar1" else self.key


def configured_model(inp: Inputs) -> ErrorModel:
    lam = inp.correlation_ft
    key = "ensemble" if inp.use_ensemble else "paper" if lam == 0 else "profile" if lam == "profile" else "ar1"
    return ErrorModel(key, lam, inp.use_ensemble)


def error_models(inp: Inputs, has_ensemble: bool) -> list[ErrorModel]:
    """The configured model first, then the paper's, ``profile`` and the ensemble (when
    there is one), each once."""
    out = [configured_model(inp), ErrorModel("paper", 0.0, False), ErrorModel("profile", "profile", False)]
    if has_ensemble:
        out.append(ErrorModel("ensemble", inp.correlation_ft, True))
    seen, unique = set(), []
    for m in out:
        if (m.correlation_ft, m.ensemble) not in seen:
            seen.add((m.correlation_ft, m.ensemble))
            unique.append(m)
    return unique


@dataclass(frozen=True)
class ModelRisk:
    """P(outside) under one error model (combined over the failure modes when ``combined``)
    with its 95 % interval and the verdict it alone would give."""

    model: ErrorModel
    p: float
    ci_low: float
    ci_high: float
    verdict: str
    points: int
    configured: bool
    combined: bool
    by_mode: tuple[tuple[str, float, float, float, float], ...] = ()   # (mode, weight, P, low, high)
    radius_997_m: float | None = None   # round the pad, holding 99.7 % of the nominal descent's landings

    def band(self) -> str:
        return f"{self.p:.2%} (95 % interval {self.ci_low:.2%} to {self.ci_high:.2%})"

    def to_dict(self, driver: bool = False) -> dict:
        return dict(model=self.model.key, name=self.model.name, correlation_ft=self.model.correlation_ft,
                    ensemble=self.model.ensemble, p=self.p, ci_low=self.ci_low, ci_high=self.ci_high,
                    verdict=self.verdict, points=self.points, configured=self.configured,
                    combined_over_failure_modes=self.combined, drives_advice=driver, radius_997_m=self.radius_997_m,
                    by_mode=[dict(mode=k, probability=w, p=p, ci_low=lo, ci_high=hi) for k, w, p, lo, hi in self.by_mode])


def model_risk(model: ErrorModel, p: float, lo: float, hi: float, threshold: float, points: int, configured: bool,
               combined: bool, by_mode=(), radius_997_m: float | None = None) -> ModelRisk:
    return ModelRisk(model, p, lo, hi, verdict_of(lo, hi, threshold), points, configured, combined, tuple(by_mode),
                     radius_997_m)


@dataclass(frozen=True)
class Decision:
    """The go/no-go advice: the most cautious error model's, unless the surface wind is
    over the limit."""

    verdict: str
    advice: str
    driver: ModelRisk
    risks: tuple[ModelRisk, ...]
    threshold: float
    surface: SurfaceWind
    surface_wind_limit_mph: float

    @property
    def surface_wind_mph(self) -> float | None:
        return self.surface.mph

    @property
    def wind_over_limit(self) -> bool:
        return over_limit(self.surface, self.surface_wind_limit_mph)

    def to_dict(self) -> list[dict]:
        return [r.to_dict(r is self.driver) for r in self.risks]


def most_cautious(risks: list[ModelRisk]) -> ModelRisk:
    """NO-GO before undecided before GO; between equals, the highest upper bound."""
    return max(risks, key=lambda r: (RANK[r.verdict], r.ci_high))


def over_limit(surface: SurfaceWind, limit_mph: float) -> bool:
    """Is a known surface wind above the safety code's limit? (An unknown one is not
    checked: a warning says so.)"""
    return surface.known and surface.mph > limit_mph


def decide(risks: list[ModelRisk], threshold: float, surface: SurfaceWind, limit_mph: float) -> Decision:
    """The advice: the most cautious model's verdict, worded with every model's figure;
    NO-GO whatever they say when the surface wind is over the limit."""
    driver = most_cautious(risks)
    over = over_limit(surface, limit_mph)
    verdict = "no-go" if over else driver.verdict
    share = (f"{driver.band()} of landings fall outside the range"
             + (", combined over the failure modes" if driver.combined else ""))
    against = {"go": f"below the {threshold:.1%} threshold",
               "no-go": f"above the {threshold:.1%} threshold",
               "undecided": f"an interval that includes the {threshold:.1%} threshold (run more points, or treat it "
                            f"as NO-GO)"}[driver.verdict]
    head = VERDICT_HEADS[verdict]
    parts = [f"Advice: {head}."]
    if over:
        parts.append(wind_sentence(surface, limit_mph))
    if len(risks) > 1:
        parts.append(f"Under the {driver.model.short} error model, the most cautious of {len(risks)}, {share}, "
                     f"{against}.")
        parts.append("Under " + "; under ".join(f"{r.model.short}: {r.band()}" for r in risks if r is not driver)
                     + ".")
    else:
        parts.append(f"{share[0].upper()}{share[1:]}, {against}.")
    parts.append(TAIL)
    return Decision(verdict, " ".join(parts), driver, tuple(risks), threshold, surface, limit_mph)


def wind_sentence(surface: SurfaceWind, limit_mph: float) -> str:
    """Why a surface wind over the safety code's limit is NO-GO, in words."""
    return (f"The surface wind at the launch site, {surface.mph:.1f} mph ({surface.source}), is above the safety "
            f"code's {limit_mph:g} mph limit.")
