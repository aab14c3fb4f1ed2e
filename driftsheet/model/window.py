"""The launch window: the same flight in each hour's forecast winds, and the safest hour
(docs/MODEL.md "The launch window").

Every hour flies the same inputs, the same seed and the same number of passes, with only
the winds (and the ensemble's members) of that hour, so that the hours differ by their
winds and not by their random draws. An hour without a stored profile is missing, never
filled in from its neighbours.
"""
from __future__ import annotations

from dataclasses import dataclass

from .decision import RANK
from .decision import VERDICT_WORDS as WORDS
from .simulate import Result
from .wording import pct, sentence, counted

#: The verdict words of a window's table; an hour without a boundary has no verdict.
VERDICT_WORDS: dict[str | None, str] = {k: v for k, v in WORDS.items()}
VERDICT_WORDS[None] = "no boundary"

#: An hour GO on its landings whose surface wind is not known (the safety code's limit not
#: checked), in a table's few words beside its wind's "?": never a plain GO.
UNCHECKED_GO_WORDS = "GO (wind ?)"
#: Whose landings a window's figures are: the touchdown, the 99.7 % radius and the landing
#: energy are the nominal descent's (every chute opens); P(outside) is all descents' weighted by
#: their chances where failure modes are set (:func:`p_descent`).
NOMINAL_DESCENT = "nominal descent"
ALL_DESCENTS = "all descents, weighted"


def p_descent(combined: bool) -> str:
    """Whose landings a window's P(outside) counts: all descents weighted by their chances
    (failure modes set), or the nominal descent's."""
    return ALL_DESCENTS if combined else NOMINAL_DESCENT


#: The labels of the facts a window's or the limits' verdicts are judged against, in their
#: order (driftsheet.commands.window.judged_facts gives them their values).
JUDGED_LABELS = ("Threshold", "Range boundary", "Surface wind limit", "Failure modes")


@dataclass
class Hour:
    """One hour of the window: its run, or why it has none. Distances in m from the pad,
    wind in mph, energy in J."""

    valid_time: str
    result: Result | None = None
    missing: str = ""          # why there is no run for this hour

    @property
    def ok(self) -> bool:
        return self.result is not None

    @property
    def run(self) -> Result:
        """The run of an hour that is :attr:`ok`."""
        if self.result is None:
            raise ValueError(f"the hour {self.valid_time} has no run ({self.missing})")
        return self.result

    @property
    def surface_wind_mph(self) -> float | None:
        return self.result.surface_wind_mph if self.result else None

    def wind_text(self, width: int = 0) -> str:
        """The surface wind in mph beside the hour's limit, to the digits that tell them apart
        ("?" when it is not known), right-aligned in ``width``."""
        if self.surface_wind_mph is None:
            return f"{'?':>{width}}"
        return f"{self.run.surface.mph_text(self.run.inputs.surface_wind_limit_mph):>{width}}"

    @property
    def wind_within_limit(self) -> bool | None:
        """Within the limit, over it, or None where no surface wind is known (or no run)."""
        if self.result is None or not self.result.surface.known:
            return None
        return not self.result.wind_over_limit

    @property
    def touchdown_range_m(self) -> float | None:
        return self.result.rso.touchdown_range_m if self.result else None

    @property
    def touchdown_bearing_deg(self) -> float | None:
        return self.result.rso.touchdown_bearing_deg if self.result else None

    @property
    def radius_997_m(self) -> float | None:
        """Round the pad, holding 99.7 % of the nominal descent's landings, under the model
        that drives this hour's advice (the configured one without a boundary)."""
        if not self.result:
            return None
        risk = self.risk
        return risk.radius_997_m if risk is not None and risk.radius_997_m is not None else \
            self.result.rso.radii[0.997]

    @property
    def model(self) -> str | None:
        """The error model every figure of this hour comes from, in a word or two."""
        if not self.result:
            return None
        if self.risk is not None:
            return self.risk.model.short
        return "ensemble" if self.result.model.startswith("ensemble") else self.result.inputs.error_model

    @property
    def risk(self):
        """The P(outside) the advice rests on: the deciding model's, combined over the
        failure modes when they are set (None without a boundary)."""
        r = self.result
        return r.decision.driver if r and r.decision else None

    @property
    def landing_energy_j(self) -> float | None:
        return self.result.touchdown.landing_energy_j if self.result else None

    @property
    def verdict(self) -> str | None:
        """"go", "no-go", "undecided"; without a boundary "no-go" only for the wind."""
        return self.result.verdict if self.result else None

    @property
    def unchecked(self) -> bool:
        """GO on its landings with no surface wind known: the surface-wind limit was not checked."""
        return self.ok and self.verdict == "go" and self.wind_within_limit is None

    @property
    def verdict_text(self) -> str:
        """The verdict in a table's words: a GO whose wind is unchecked is said to be so."""
        return UNCHECKED_GO_WORDS if self.unchecked else VERDICT_WORDS[self.verdict]

    @property
    def colour(self) -> str | None:
        """The verdict whose colour a banner of this hour takes: never green where its surface
        wind is not known."""
        return "undecided" if self.unchecked else self.verdict

    @property
    def advice(self) -> str:
        return self.result.advice if self.result else f"missing: {self.missing}"

    def rank_key(self) -> tuple:
        """Smaller is safer: within the wind limit (a wind not known between within and
        over), then the verdict, then the upper bound of P(outside), then the 99.7 % radius
        round the pad."""
        risk = self.risk
        wind = {True: 0, None: 1, False: 2}[self.wind_within_limit]
        return (wind, RANK.get(self.verdict or "", 0), risk.ci_high if risk else 0.0, self.radius_997_m)

    def to_dict(self, best: bool = False) -> dict:
        if not self.ok:
            return dict(valid_time=self.valid_time, status="missing", reason=self.missing, best=False)
        r, risk = self.run, self.risk
        return dict(valid_time=self.valid_time, status="ok", surface_wind_mph=self.surface_wind_mph,
                    surface_wind_limit_mph=r.inputs.surface_wind_limit_mph, surface_wind_ok=self.wind_within_limit,
                    touchdown_range_m=self.touchdown_range_m, touchdown_bearing_deg=self.touchdown_bearing_deg,
                    radius_997_m=self.radius_997_m,
                    model=self.model,
                    probability_outside=None if risk is None else dict(
                        p=risk.p, ci_low=risk.ci_low, ci_high=risk.ci_high, model=risk.model.key,
                        combined_over_failure_modes=risk.combined),
                    landing_energy_j=self.landing_energy_j, energy_threshold_j=r.inputs.energy_threshold_j,
                    verdict=self.verdict, advice=self.advice, best=best, points=r.points, seed=r.seed,
                    wind_source=r.wind_source.to_dict())


@dataclass
class Window:
    """Every hour asked for, in time order; the best hour (only ever a GO hour, within the
    wind limit), or where no hour is GO the least bad, labelled as such; and why."""

    hours: list[Hour]
    best: Hour | None
    why: str
    least_bad: Hour | None = None

    @property
    def combined(self) -> bool:
        """Is P(outside) of all descents, weighted (failure modes set), in the hours flown?"""
        return any(getattr(h.result, "combined", None) for h in self.hours if h.ok)

    @property
    def missing(self) -> list[Hour]:
        return [h for h in self.hours if not h.ok]

    @property
    def marked(self) -> Hour | None:
        """The hour a table marks: the best, or else the least bad."""
        return self.best or self.least_bad

    @property
    def beyond_radius(self) -> list[Hour]:
        """The hours whose mean-pass touchdown lies farther from the pad than their 99.7 % radius."""
        return [h for h in self.hours if (d := h.touchdown_range_m) is not None and (r := h.radius_997_m) is not None
                and d > r]

    def beyond_radius_note(self) -> str | None:
        """Why a touchdown can lie beyond the 99.7 % radius, naming the hours, or None."""
        far = self.beyond_radius
        if not far:
            return None
        which = ", ".join(f"{h.valid_time[11:16]}Z ({h.touchdown_range_m:,.0f} m against {h.radius_997_m:,.0f} m, "
                          f"{h.model})" for h in far[:4]) + (" ..." if len(far) > 4 else "")
        return (f"* The mean-pass touchdown lies beyond the 99.7 % radius at {which}: the radius is measured from "
                f"the pad and holds 99.7 % of that hour's landings under its deciding model, whose scatter is not "
                f"centred on the mean pass (the mean pass flies the forecast with no error; the scatter's own "
                f"centre is elsewhere), so the two are different figures, not a contradiction.")

    def to_dict(self) -> dict:
        return dict(window=[h.to_dict(h is self.best) for h in self.hours],
                    best_hour=self.best.valid_time if self.best else None,
                    least_bad_hour=self.least_bad.valid_time if self.least_bad else None, why=self.why,
                    missing_hours=[dict(valid_time=h.valid_time, reason=h.missing) for h in self.missing],
                    beyond_radius_note=self.beyond_radius_note(),
                    units=dict(distance="m from the pad", wind="mph", energy="J", time="UTC",
                               model="every figure of an hour comes from the error model in its 'model'",
                               descent=dict(touchdown_range_m=NOMINAL_DESCENT, radius_997_m=NOMINAL_DESCENT,
                                            landing_energy_j=NOMINAL_DESCENT,
                                            probability_outside=p_descent(self.combined))))


def _detail(h: Hour) -> str:
    return (f"99.7 % of landings within {h.radius_997_m:,.0f} m of the pad ({h.model} model); mean-pass touchdown "
            f"{h.touchdown_range_m:,.0f} m from the pad; surface wind "
            + (f"{h.wind_text()} mph" if h.surface_wind_mph is not None else "not known"))


def _ties(chosen: Hour, hours: list[Hour]) -> str:
    """How a tie on the upper bound of P(outside) was broken, or "": the hours ranked level
    with ``chosen`` up to its radius share its bound, and the smallest 99.7 % radius chose."""
    key = chosen.rank_key()
    ties = [h for h in hours if h.rank_key()[:2] == key[:2] and abs(h.rank_key()[2] - key[2]) <= 1e-12]
    return (f"; {len(ties)} hours share that bound, and this one has the smallest 99.7 % radius" if len(ties) > 1
            else "")


def safest(hours: list[Hour]) -> tuple[Hour | None, Hour | None, str]:
    """The best hour (GO, within the wind limit: the lowest upper bound of P(outside), then
    the smallest 99.7 % radius), or None with the least bad hour; and why, in words."""
    ran = [h for h in hours if h.ok]
    if not ran:
        return None, None, "no hour of the window could be flown: every hour is missing (see why beside each)"
    first = min(ran, key=lambda h: h.rank_key())
    limit = first.run.inputs.surface_wind_limit_mph
    go = [h for h in ran if h.verdict == "go" and h.wind_within_limit]
    if go:
        best = min(go, key=lambda h: h.rank_key())
        risk = best.risk
        bound = f"{pct(risk.ci_high, best.run.p_places)} ({risk.model.short} model)"
        lead = (f"GO, the only GO hour: the upper bound of its P(outside) is {bound}" if len(go) == 1 else
                f"GO, with the lowest upper bound of P(outside), {bound}, of the {counted(len(go), 'GO hour')}"
                + _ties(best, go))
        return best, None, f"{lead}. {sentence(_detail(best))}"
    within = [h for h in ran if h.wind_within_limit]
    if not within and all(h.wind_within_limit is False for h in ran):
        why = (f"no hour is GO: every hour is over the {limit:g} mph surface-wind limit. The least bad is "
               f"{first.valid_time}, the lightest wind over the limit at its verdict")
    elif first.risk is None:
        why = ("no hour is GO: without a range boundary there is no P(outside) to call an hour GO. The least bad is "
               f"{first.valid_time}, the smallest 99.7 % radius" + (f" within the {limit:g} mph surface-wind limit"
                                                                     if first.wind_within_limit else ""))
    else:
        risk = first.risk
        verdict = ("GO on its landings only (no surface wind known, so the surface-wind limit was not checked)"
                   if first.unchecked else VERDICT_WORDS[first.verdict])
        why = (f"no hour is GO. The least bad is {first.valid_time}: {verdict}, with the lowest "
               f"upper bound of P(outside), {pct(risk.ci_high, first.run.p_places)} ({risk.model.short} model)"

               + ("" if first.wind_within_limit or first.unchecked else
                  (", and no surface wind known" if first.wind_within_limit is None
                   else f", over the {limit:g} mph surface-wind limit"))
               + _ties(first, ran))
    return None, first, f"{why}. {sentence(_detail(first))}"


def window(hours: list[Hour]) -> Window:
    best, least_bad, why = safest(hours)
    return Window(hours, best, why, least_bad)
