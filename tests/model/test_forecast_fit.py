"""The forecast model's calibration: intervals that reach their bound, the ridge, the
cross-validated recommendation and --fit-correlation, each against an independent
computation (brute-force grids, a separate maximum likelihood, the closed-form density)."""
import math

import numpy as np
import pytest
from scipy.optimize import minimize

from driftsheet.model.calibrate import Flight, fit_forecast
from driftsheet.model.descent import mean_pass
from driftsheet.model.forecast_error import VectorError, forecast_moments
from driftsheet.model.forecast_fit import RIDGE_WIDTH, fit_forecast_setting
from driftsheet.model.profile_likelihood import RISE_95
from test_verify import forecast_flights


_PARTS: dict = {}


def _parts(f):
    """A flight's closed-form moments at unit deep and unit local σ (forecast_moments, each
    flight's own mean pass), remembered: var = a (σ_deep + g age)² + b σ_local²."""
    key = id(f)
    if key not in _PARTS or _PARTS[key][0] is not f:   # the flight kept with its parts, so its id is never reused
        inp = f.inputs
        prof = mean_pass(inp)
        deep = forecast_moments(prof, VectorError(1.0, 0.0, inp.local_length_ft))
        local = forecast_moments(prof, VectorError(0.0, 1.0, inp.local_length_ft))
        d = np.array([f.observed_east_m, f.observed_north_m]) - deep.mean
        _PARTS[key] = (f, (deep.cov[0, 0], local.cov[0, 0], inp.sigma_growth_ms_per_h * inp.forecast_age_h,
                           float(d @ d)))
    return _PARTS[key][1]


def gaussian_nll(flights, deep: float, local: float) -> float:
    """The negative log-likelihood of the flights under Gaussian tails, from each flight's own
    closed-form moments (forecast_moments), not from the fit's vectorised arrays."""
    total = 0.0
    for f in flights:
        a, b, grown, r2 = _parts(f)
        v = a * (deep + grown) ** 2 + b * local ** 2 + 1e-6
        total += 0.5 * r2 / v + math.log(2 * math.pi * v)
    return total


@pytest.fixture(scope="module")
def no_local():
    """Synthetic flights whose landings carry a deep error alone (σ_local = 0), over descents of
    3,000 to 23,000 ft."""
    return forecast_flights(40, 2.0, 0.0, seed=11)


@pytest.fixture(scope="module")
def no_local_fit(no_local):
    return fit_forecast_setting(no_local, tails="gaussian")


def test_on_flights_made_with_no_local_error_its_interval_reaches_zero(no_local, no_local_fit):
    """The profile at σ_local = 0 lies within 1.92 of the maximum (checked here by a direct
    search over σ_deep alone), so the interval's lower end is the bound 0 itself, and said so;
    the old fit in log σ could only approach it (e^-30) and gave a positive lower end."""
    res = no_local_fit
    lo, hi = res.intervals["sigma_local_ms"]
    assert lo == 0.0 and res.at_bound["sigma_local_ms"] == (True, False)
    at_zero = minimize(lambda x: gaussian_nll(no_local, abs(x[0]), 0.0), [2.0], method="Nelder-Mead").fun
    assert at_zero - res.nll <= RISE_95
    # the upper end is where the profile has risen by exactly χ²₁(0.95)/2: brute force over σ_deep
    deeps = np.linspace(0.0, 4.0, 161)
    prof = min(gaussian_nll(no_local, d, hi) for d in deeps)
    assert prof - res.nll == pytest.approx(RISE_95, abs=0.02)
    # and σ_deep is bounded away from 0, its truth (2 m/s) inside
    dlo, dhi = res.intervals["sigma_deep_ms"]
    assert 0 < dlo < 2.0 < dhi and res.at_bound["sigma_deep_ms"] == (False, False)
    # the fit's own maximum is the brute-force one
    assert res.nll == pytest.approx(min(gaussian_nll(no_local, d, 0.0) for d in deeps), abs=0.01)


def test_descents_of_one_length_are_a_ridge_reported_as_such_with_no_plus_minus(capsys, tmp_path):
    """All from the same height, every flight has the same S/T²: the deep and local parts trade
    off, the deep share's interval runs over most of [0, 1], and the report gives the total
    error and the combinations instead of a ±."""
    flights = [f for f in forecast_flights(60, 1.5, 2.0, seed=3, apogee_ft=20_000.0)]
    res = fit_forecast(flights, tails="gaussian")
    assert res.ridge["is_ridge"] and res.ridge["deep_share"][1] - res.ridge["deep_share"][0] > RIDGE_WIDTH
    assert res.standard_errors == {}
    lo, hi = res.ridge["sigma_total_ms"]
    assert 0 < lo < hi < 10
    # every combination it lists predicts within its stated likelihood, recomputed here
    f0 = -res.log_likelihood
    for c in res.ridge["combinations"]:
        assert gaussian_nll(flights, c["sigma_deep_ms"], c["sigma_local_ms"]) - f0 == pytest.approx(c["delta_nll"],
                                                                                                    abs=1e-3)
    from driftsheet.commands.calibrate import summary
    text = summary(res)
    import re
    assert not re.search(r"±\s*[\d.]", text) and "a ridge" in text and "deep share" in text


def brute_force_loo(flights) -> float:
    """Leave one out by hand: each flight's log density under the Gaussian maximum of the
    others (a separate Nelder-Mead in |σ|)."""
    total = 0.0
    for i, f in enumerate(flights):
        rest = flights[:i] + flights[i + 1:]
        x = minimize(lambda x, rest=rest: gaussian_nll(rest, abs(x[0]), abs(x[1])), [1.5, 1.5], method="Nelder-Mead",
                     options=dict(xatol=1e-6, fatol=1e-9, maxiter=2000)).x
        total -= gaussian_nll([f], abs(x[0]), abs(x[1]))
    return total


def test_the_cross_validated_score_is_leave_one_out_by_hand():
    flights = [Flight(f.name, f.inputs.replace(tail_dof="gaussian"), f.observed_east_m, f.observed_north_m)
               for f in forecast_flights(12, 1.5, 2.0, seed=8)]
    res = fit_forecast_setting(flights, tails="gaussian")
    assert res.scores.cross_validated == pytest.approx(brute_force_loo(flights), abs=1e-3)
    assert res.scores.current == pytest.approx(-gaussian_nll(flights, 1.0, 1.0), abs=1e-6)   # the flights' own setting


def test_a_setting_is_recommended_only_when_it_predicts_better_out_of_sample(capsys):
    """The same flights judged against two current settings: one far too narrow (σ 0.3) is
    beaten out of sample, and the fit is offered as a complete setting; against the truth
    itself it is not, and nothing is to be typed. Both scores are printed."""
    from driftsheet.commands.calibrate import summary
    truth = forecast_flights(30, 1.5, 2.0, seed=12)
    narrow = [Flight(f.name, f.inputs.replace(sigma_deep_ms=0.3, sigma_local_ms=0.3), f.observed_east_m,
                     f.observed_north_m) for f in truth]
    at_truth = [Flight(f.name, f.inputs.replace(sigma_deep_ms=1.5, sigma_local_ms=2.0), f.observed_east_m,
                       f.observed_north_m) for f in truth]
    beat = fit_forecast(narrow, tails="gaussian")
    assert beat.recommended and beat.scores["cross_validated"] > beat.scores["current"]
    tuning = beat.model_tuning()
    assert set(tuning) == {"error_model", "sigma_deep_ms", "sigma_local_ms", "local_length_ft", "tail_dof",
                           "sigma_scale_low", "sigma_scale_high", "sigma_growth_ms_per_h"}   # complete: L, tails, range
    kept = fit_forecast(at_truth, tails="gaussian")
    assert not kept.recommended and kept.model_tuning() == {}
    assert kept.scores["cross_validated"] <= kept.scores["current"]
    for res in (beat, kept):
        text = summary(res)
        assert f"{res.scores['cross_validated']:,.1f}" in text and f"{res.scores['current']:,.1f}" in text


def test_fit_correlation_on_flights_that_cannot_fix_l_gives_the_answer_without_it():
    """Descents of one length cannot fix L: --fit-correlation's interval for it runs to the
    input's bound, so the fit holds the current L and returns, value for value, what it
    returns without --fit-correlation, and says why."""
    flights = forecast_flights(30, 1.5, 2.0, seed=5, apogee_ft=20_000.0)
    with_l = fit_forecast(flights, fit_length=True, tails="gaussian")
    without = fit_forecast(flights, tails="gaussian")
    assert with_l.model_tuning() == without.model_tuning() and with_l.setting == without.setting
    assert with_l.estimates == without.estimates and with_l.intervals == without.intervals
    assert any(n.startswith("local_length_ft is not determined by these flights") for n in with_l.notes)
