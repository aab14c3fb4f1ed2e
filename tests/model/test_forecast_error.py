"""The forecast error model: its closed form against the process it describes."""
import math

import numpy as np
import pytest

from driftsheet import Inputs, simulate
from driftsheet.model.descent import mean_pass
from driftsheet.model.forecast_error import (VectorError, component_variance, forecast_moments, forecast_points,
                                             local_sum, vector_error)
from driftsheet.model.inputs import SPEC_BY_KEY, paper_example
from driftsheet.model.montecarlo import correlation_phi


@pytest.fixture
def prof():
    return mean_pass(Inputs.from_dict(paper_example()))


def slice_by_slice(prof, err: VectorError, n: int, seed: int):
    """The process itself: per pass a deep vector and an AR(1) local vector down the slices,
    each component sigma / sqrt(2), added to every slice's wind for its time."""
    rng = np.random.default_rng(seed)
    t = prof.time_s
    phi = correlation_phi(prof.mid_amsl_ft, err.length_ft)
    deep = rng.standard_normal((2, n)) * err.sigma_deep_ms / math.sqrt(2)
    local = rng.standard_normal((2, n)) * err.sigma_local_ms / math.sqrt(2)
    total = deep * t.sum() + local * t[0]
    for i in range(1, prof.n):
        local = phi[i] * local + math.sqrt(1 - phi[i] ** 2) * rng.standard_normal((2, n)) * err.sigma_local_ms / math.sqrt(2)
        total += local * t[i]
    return prof.landing_east_m + total[0], prof.landing_north_m + total[1]


@pytest.mark.parametrize("err", [VectorError(2.0, 2.0, 500.0), VectorError(2.0, 2.0, 5000.0),
                                 VectorError(2.0, 0.0, 2000.0), VectorError(0.0, 3.0, 2000.0)],
                         ids=["L500", "L5000", "deep-alone", "local-alone"])
def test_the_closed_form_is_the_slice_by_slice_process(prof, err):
    n = 40_000
    e, nn = slice_by_slice(prof, err, n, 3)
    m = forecast_moments(prof, err)
    var = m.cov[0, 0]
    assert m.cov[0, 1] == 0 and m.cov[1, 1] == var
    for x, centre in ((e, m.mean[0]), (nn, m.mean[1])):
        assert abs(x.mean() - centre) < 4 * math.sqrt(var / n)
        assert x.var() == pytest.approx(var, rel=4 * math.sqrt(2 / n))
    assert abs(np.mean(e * nn) - e.mean() * nn.mean()) < 4 * var / math.sqrt(n)   # the two components uncorrelated


def test_the_double_sum_recursion_is_the_double_sum(prof):
    t, h = prof.time_s, prof.mid_amsl_ft
    for length in (300.0, 2000.0, 1e6):
        direct = float(t @ np.exp(-np.abs(h[:, None] - h[None, :]) / length) @ t)
        assert local_sum(prof, length) == pytest.approx(direct, rel=1e-12)
    # deep alone: (sigma²/2) T², the whole column's time times one error
    assert component_variance(prof, VectorError(3.0, 0.0, 1.0)) == pytest.approx(4.5 * t.sum() ** 2, rel=1e-15)


def test_no_error_lands_every_pass_on_the_mean_pass(prof):
    e, n = forecast_points(prof, VectorError(0.0, 0.0, 2000.0), 3000, 1)
    assert np.all(e == prof.landing_east_m) and np.all(n == prof.landing_north_m)


def test_the_passes_are_drawn_from_the_closed_form_and_centred_on_the_mean_pass():
    d = paper_example()
    r = simulate(d, points=200_000, seed=9)
    assert r.inputs.error_model == "forecast"
    var = forecast_moments(r.mean_pass, vector_error(r.inputs)).cov[0, 0]
    se = math.sqrt(var / r.points)
    # no shortening: the scatter's mean is the mean pass within its standard error
    assert abs(r.scatter.mean_east_m - r.mean_pass.landing_east_m) < 4 * se
    assert abs(r.scatter.mean_north_m - r.mean_pass.landing_north_m) < 4 * se
    assert r.scatter.sd_east_m ** 2 == pytest.approx(var, rel=4 * math.sqrt(2 / r.points))
    deep = r.inputs.sigma_deep_ms + 6 * r.inputs.sigma_growth_ms_per_h
    assert f"σ deep {deep:.2f} m/s" in r.model and "L 2,000 ft" in r.model and f"tails ν = {SPEC_BY_KEY['tail_dof'].default:.3g}" in r.model


def test_the_deep_error_grows_with_the_forecasts_age():
    inp = Inputs.from_dict(dict(paper_example(), sigma_deep_ms=1.0, sigma_growth_ms_per_h=0.25, forecast_age_h=8))
    assert vector_error(inp) == VectorError(3.0, inp.sigma_local_ms, inp.local_length_ft, float(inp.tail_dof))


def test_a_seed_gives_the_same_landings_on_any_thread_count():
    d = dict(paper_example(), points=5000, seed=4)
    a, b = simulate(d, workers=1), simulate(d, workers=2)
    assert np.array_equal(a.east_m, b.east_m) and np.array_equal(a.north_m, b.north_m)


def test_a_forecast_fetched_further_ahead_than_its_typed_age_is_said_to_be_too_narrow():
    """Fetched 2027-06-11T09:30Z for 2027-06-12T19:00Z is 33.5 h ahead: an age of 6 h (the
    default) is at least 27.5 h short, which the run says with the age to type (34 h); an age
    of 34 h, or the paper's model (whose σ does not grow with age), says nothing."""
    from driftsheet.model.forecast_error import age_note, lead_hours
    from driftsheet.model.inputs import paper_example
    from driftsheet.model.profiles import WindSource
    from driftsheet import simulate
    assert lead_hours("2027-06-12T19:00Z", "2027-06-11T09:30Z") == 33.5
    assert lead_hours("2027-06-12T19:00Z", None) is None and lead_hours("2027-06-12T19:00Z", "soon") is None
    src = WindSource("Open-Meteo forecast", "best_match", "2027-06-12T19:00Z", "2027-06-11T09:30Z")
    r = simulate(paper_example(), points=500, seed=1, wind_source=src)
    note = [w for w in r.warnings if "fetched 2027-06-11T09:30Z" in w]
    assert len(note) == 1 and "33.5 h ahead" in note[0] and "is 6 h" in note[0] and "at least 34 h" in note[0]
    assert not [w for w in simulate(paper_example(), points=500, seed=1, wind_source=src, forecast_age_h=34).warnings
                if "fetched" in w]
    assert not [w for w in simulate(paper_example(), points=500, seed=1, wind_source=src, error_model="paper").warnings
                if "fetched" in w]
    assert age_note(Inputs.from_dict(paper_example()), "2027-06-12T19:00Z", "2027-06-12T12:00Z") is not None   # 7 h
    # the passes fly the ensemble's members, whose deep error takes no age: only the forecast model's line
    # under "Advice by error model" is too narrow, and without a boundary there is no such line to warn of
    from driftsheet.model.profiles import Ensemble
    from driftsheet.model.rules import F214_TABLE
    members = tuple(F214_TABLE.convert("ensemble", [[30, 270 + k, 0, 15 + k], [0, 270 + k, 0, 15 + k]])
                    for k in (-4, -2, 0, 2, 4))
    ens = Ensemble("ecmwf_ifs025", "2027-06-12T19:00Z", members)
    warned = [w for w in simulate(paper_example(), points=500, seed=1, wind_source=src, ensemble=ens,
                                  range_radius_m=3000.0).warnings if "fetched" in w]
    assert len(warned) == 1 and "so the forecast model's figures (under Advice by error model) are too narrow, " \
                                "though not the run's scatter" in warned[0]
    assert not [w for w in simulate(paper_example(), points=500, seed=1, wind_source=src, ensemble=ens).warnings
                if "fetched" in w]
    assert age_note(Inputs.from_dict(paper_example()), "2027-06-12T19:00Z", "2027-06-12T13:30Z") is None      # 5.5 h
