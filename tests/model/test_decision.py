"""Advice that does not hang on one error model (docs/MODEL.md "Advice by error model")."""
import pytest

from driftsheet import simulate
from driftsheet.model.decision import ErrorModel, decide, error_models, model_risk, most_cautious
from driftsheet.model.inputs import Inputs, paper_example
from driftsheet.model.profiles import Ensemble
from driftsheet.model.rules import F214_TABLE


def steady(radius_m=None, **changes):
    """The paper's rocket in a constant 20 kn westerly, with a circle round the pad."""
    d = paper_example()
    d.update(f214_input=[[30, 270, 0, 20], [20, 270, 0, 20], [10, 270, 0, 20], [0, 270, 0, 20]],
             range_radius_m=radius_m, points=4000, seed=5, surface_wind_limit_mph=25.0)
    d.update(changes)
    return d


def touchdown_m(**changes) -> float:
    return simulate(steady(**changes), points=200, seed=1, compare_models=False).rso.touchdown_range_m


def test_paper_and_profile_scatters_differ_as_the_issue_says():
    paper = simulate(steady())
    profile = simulate(steady(correlation_ft="profile"))
    # tight under independent slices, several times wider when the whole column errs together
    tight, wide = paper.scatter.ellipses[-1].semi_major_m, profile.scatter.ellipses[-1].semi_major_m
    assert wide > 5 * tight


def test_a_boundary_the_paper_clears_but_profile_crosses_is_no_go_naming_profile():
    d = touchdown_m()
    r = simulate(steady(radius_m=d + 450.0))
    risks = {x.model.key: x for x in r.decision.risks}
    assert list(risks) == ["paper", "profile"]
    assert risks["paper"].verdict == "go" and risks["paper"].configured
    assert risks["profile"].verdict == "no-go"
    assert r.decision.driver is risks["profile"]
    assert r.verdict == "no-go"
    assert r.advice.startswith("Advice: NO-GO.") and "Under the profile error model, the most cautious of 2" in r.advice
    # the nominal P(outside) of the configured model is still the paper's, and says GO alone
    assert r.rso.outside.verdict == "go"
    js = r.to_dict()["advice_by_error_model"]
    assert [(x["model"], x["verdict"], x["drives_advice"]) for x in js] == [("paper", "go", False),
                                                                           ("profile", "no-go", True)]


def test_where_every_model_clears_the_boundary_the_advice_is_go():
    d = touchdown_m()
    r = simulate(steady(radius_m=d + 5000.0))
    assert [x.verdict for x in r.decision.risks] == ["go", "go"]
    assert r.verdict == "go" and r.advice.startswith("Advice: GO is supported.")


def test_the_extra_model_is_the_same_run_as_configuring_it():
    # common random numbers: the comparison's profile run is the profile model run on its own
    d = touchdown_m()
    r = simulate(steady(radius_m=d + 450.0))
    alone = simulate(steady(radius_m=d + 450.0, correlation_ft="profile"))
    prof = next(x for x in r.decision.risks if x.model.key == "profile")
    assert prof.p == alone.rso.outside.p and prof.ci_high == alone.rso.outside.ci_high
    # and the configured model is not flown twice: its risk is the run's own P(outside)
    assert r.decision.risks[0].p == r.rso.outside.p


def test_an_ar1_model_is_compared_with_both_and_an_ensemble_when_there_is_one():
    inp = Inputs.from_dict(steady(radius_m=3000.0, correlation_ft=2000.0))
    members = tuple(F214_TABLE.convert("ensemble", [[30, 270 + k, 0, 20 + k], [0, 270 + k, 0, 20 + k]])
                    for k in (-6, -2, 2, 6))
    ens = Ensemble("test_ens", "2026-12-14T12:00Z", members)
    assert [m.key for m in error_models(inp, True)] == ["ar1", "paper", "profile", "ensemble"]
    r = simulate(inp, ensemble=ens)
    assert [x.model.key for x in r.decision.risks] == ["ar1", "paper", "profile", "ensemble"]
    # with use_ensemble the ensemble is the configured model, listed once
    r = simulate(inp.replace(use_ensemble=True), ensemble=ens)
    assert [x.model.key for x in r.decision.risks] == ["ensemble", "paper", "profile"]
    assert r.decision.risks[0].configured


def test_the_most_cautious_is_no_go_then_undecided_then_go_then_the_highest_upper_bound():
    m = [ErrorModel(k, 0.0, False) for k in ("a", "b", "c", "d")]
    go1 = model_risk(m[0], 0.001, 0.0, 0.004, 0.01, 1000, True, False)
    go2 = model_risk(m[1], 0.001, 0.0, 0.006, 0.01, 1000, False, False)
    und = model_risk(m[2], 0.009, 0.005, 0.02, 0.01, 1000, False, False)
    nogo = model_risk(m[3], 0.05, 0.03, 0.07, 0.01, 1000, False, False)
    assert most_cautious([go1, go2]) is go2
    assert most_cautious([go1, und, go2]) is und
    assert most_cautious([und, nogo, go1]) is nogo


def test_a_surface_wind_over_the_limit_is_no_go_whatever_the_scatter():
    m = ErrorModel("paper", 0.0, False)
    go = model_risk(m, 0.0, 0.0, 0.001, 0.01, 4000, True, False)
    from driftsheet.model.surface import SurfaceWind
    from driftsheet.units import KNOT, MPH
    at_pad = lambda mph: SurfaceWind(mph * MPH / KNOT, 90.0, "typed as measured or forecast at the pad")
    d = decide([go], 0.01, at_pad(23.0), 20.0)
    assert d.verdict == "no-go" and "23.0 mph (typed as measured or forecast at the pad), is above the safety " \
                                   "code's 20 mph limit" in d.advice
    assert decide([go], 0.01, at_pad(19.0), 20.0).verdict == "go"
    assert decide([go], 0.01, at_pad(20.04), 20.0).verdict == "no-go"   # 20.0 mph shown, and over it
    # a wind that is not known is not checked: the scatter decides, and a warning says so
    assert decide([go], 0.01, SurfaceWind(None, None, "no row"), 20.0).verdict == "go"
    # the wind at the launch site is read from the wind rows: 20 kn is 23.0 mph
    r = simulate(steady(radius_m=100_000.0, surface_wind_limit_mph=20.0))
    assert r.surface_wind_mph == pytest.approx(20 * 1852 / 1609.344, rel=1e-6)
    assert r.verdict == "no-go" and any("20 mph" in w for w in r.warnings)
    assert simulate(steady(radius_m=100_000.0, surface_wind_limit_mph=25.0)).verdict == "go"


def test_without_a_boundary_nothing_is_compared_and_no_extra_passes_are_flown():
    calls = []
    r = simulate(steady(), progress=lambda done, total: calls.append(total))
    assert r.decision is None and r.to_dict()["advice_by_error_model"] is None
    assert set(calls) == {4000}


def test_the_extra_runs_cost_the_passes_they_add():
    # two models, no failure modes: the run flies its 4,000 passes, then 4,000 for profile
    seen = []
    simulate(steady(radius_m=3000.0), progress=lambda done, total: seen.append((done, total)))
    assert seen[-1] == (4000, 4000) and max(t for _, t in seen) == 4000
    assert sum(1 for d, t in seen if d == t) == 2


def test_without_a_boundary_a_wind_over_the_limit_is_still_no_go():
    r = simulate(steady(surface_wind_limit_mph=20.0), points=500)
    assert r.decision is None and r.verdict == "no-go"
    assert r.advice.startswith("Advice: NO-GO. The surface wind at the launch site, 23.0 mph")
    assert "99.7 % within" in r.advice   # the radii still follow
    assert simulate(steady(), points=500).verdict is None
