"""The calibration flights (../shared/real-descents/eoss-calibration), read once through
`driftsheet flight` as a user reads them: the defaults are what they give, the defaults' regions
hold their real landings as nominal (exact binomial tests), and `calibrate` on them tells the
truth. docs/make_calibration.py writes the full account (docs/CALIBRATION.md)."""

import pytest

from driftsheet.model.calibrate import Flight, fit_forecast
from driftsheet.model.forecast_fit import default_setting, flight_data, scale_range, LocalSums, Setting
from driftsheet.model.inputs import SPEC_BY_KEY
from driftsheet.model.verify import LEVELS, coverage_of, judge, models_to_verify
from driftsheet.model.decision import paper_model

from helpers import ROOT, cli

EOSS = ROOT.parent / "shared" / "real-descents" / "eoss-calibration"


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    from driftsheet.workbook.flights import read_flights
    book = tmp_path_factory.mktemp("eoss") / "eoss.xlsx"
    tracks = sorted(p for p in EOSS.glob("eoss-*.csv") if not p.name.endswith("_metadata.csv"))
    assert len(tracks) == 50
    assert cli("flight", *tracks, "-o", book, "--time-zone", "America/Denver", "-q")[0] == 0
    return read_flights(book)


def default(key):
    return SPEC_BY_KEY[key].default


def test_the_defaults_are_what_the_calibration_flights_give(flights):
    """If `driftsheet flight` comes to read these tracks otherwise, this says the defaults need
    refitting (python3 docs/make_calibration.py, then the defaults in driftsheet/model/inputs.py)."""
    data = flight_data(flights)
    assert len(flights) == 49                                        # 50 tracks; 316 is not a steady descent
    s, info = default_setting(flights, data)
    # the defaults are the fit, rounded as docs/MODEL.md gives them (σ to 0.01 m/s, ν to 0.1)
    assert (round(s.sigma_deep_ms, 2), round(s.sigma_local_ms, 2), round(s.dof, 1)) == (
        default("sigma_deep_ms"), default("sigma_local_ms"), default("tail_dof"))
    from driftsheet.model.profile_likelihood import RISE_95
    assert info["nll"] - info["free_nll"] <= RISE_95 + 1e-6        # the tails are within the flights' 95 % interval
    typed = Setting(default("sigma_deep_ms"), default("sigma_local_ms"), default("local_length_ft"), default("tail_dof"))
    lo, hi = scale_range(typed, data, LocalSums(data))
    assert (round(lo, 2), round(hi, 2)) == (default("sigma_scale_low"), default("sigma_scale_high"))


def test_the_defaults_regions_hold_the_real_landings_as_nominal_and_are_sharper_than_profile(flights):
    mine = [judge(models_to_verify(f.inputs)[0][1], f) for f in flights]
    forecast = coverage_of("forecast", "", mine)
    profile = coverage_of("profile", "", [judge(paper_model("profile"), f) for f in flights])
    assert all(forecast.consistent(p) for p in LEVELS), {p: forecast.binomial_p(p) for p in LEVELS}
    assert forecast.median_ellipse95_km2 < profile.median_ellipse95_km2


def test_calibrate_on_them_reaches_the_bound_recommends_nothing_worse_and_ignores_an_unidentified_l(flights):
    res = fit_forecast(flights)
    assert any(res.intervals[k][0] == 0.0 and res.at_bound[k][0] for k in ("sigma_deep_ms", "sigma_local_ms"))
    assert res.ridge["is_ridge"] and res.standard_errors == {}
    # nothing worse out of sample than the defaults: either kept, or better
    assert (not res.recommended) or res.scores["cross_validated"] > res.scores["current"]
    with_l = fit_forecast(flights, fit_length=True)
    assert with_l.model_tuning() == res.model_tuning() and with_l.setting == res.setting


def test_the_earlier_gaussian_defaults_core_held_too_many_as_the_docs_say(flights):
    """docs/verification.md and docs/MODEL.md: the earlier Gaussian defaults (σ deep 1.5 m/s growing 0.1 m/s
    per hour, σ local 2 m/s) held 33 of the 49 real landings in their 50 % region, p = 0.02
    (an independent count with scipy's F quantiles of the same flights gives 33 too)."""
    old = [Flight(f.name, f.inputs.replace(sigma_deep_ms=1.5, sigma_local_ms=2.0, tail_dof="gaussian",
                                           sigma_growth_ms_per_h=0.1),
                  f.observed_east_m, f.observed_north_m) for f in flights]
    c = coverage_of("forecast", "", [judge(models_to_verify(f.inputs)[0][1], f) for f in old])
    assert (c.inside[0.5], c.flights, round(c.binomial_p(0.5), 2)) == (33, 49, 0.02)



def test_the_ridge_total_error_interval_is_the_brute_force_profile_on_flights_made_with_no_local_error(flights):
    """Synthetic landings on these flights' own descents, with a deep error alone (σ_deep 1.5 m/s,
    σ_local 0): the fit's maximum lies at the other end of the ridge (σ_deep 0, σ_local 3.7), so
    the total error's profile at a σ_total near the truth must be minimised over the deep share
    from that end to the truth's. Each end of the 95 % interval is where the profile (brute force
    over a grid of shares) has risen by 1.92, and the truth, 0.17 above the maximum, is inside.
    Failing first: the profile started on the share's bound 0 stayed there, and the interval ran
    from 1.87 m/s, where the brute-force profile is 0.2."""
    import math
    import numpy as np
    from driftsheet.model.forecast_fit import Model, fit_forecast_setting
    from driftsheet.model.profile_likelihood import RISE_95
    data = flight_data(flights)
    sd = np.sqrt(data.t2) * (1.5 + data.growth * data.age_h) / math.sqrt(2.0)     # per component, deep part alone
    obs = data.predicted + np.random.default_rng(1000).standard_normal((len(flights), 2)) * sd[:, None]
    synthetic = [Flight(f.name, f.inputs.replace(tail_dof="gaussian"), float(e), float(n))
                 for f, (e, n) in zip(flights, obs)]
    res = fit_forecast_setting(synthetic, tails="gaussian", cross_validate=False)
    assert res.setting.sigma_deep_ms < 0.1 < 3.0 < res.setting.sigma_local_ms     # the far end of the ridge
    m = Model(res.data, res.current, False, False, ridge=True)
    shares = np.linspace(0.0, 1.0, 401)

    def brute(total: float) -> float:
        return min(m.nll([total, f]) for f in shares) - res.nll

    lo, hi = res.ridge.sigma_total.as_tuple()
    assert brute(lo) == pytest.approx(RISE_95, abs=0.05) and brute(hi) == pytest.approx(RISE_95, abs=0.05)
    assert brute(1.5) < RISE_95 and lo < 1.5 < hi
