"""Forecast error that behaves like forecast error: correlated wind errors (MODEL.md's
lambda), the standard errors of the statistics and points = auto."""
import math

import numpy as np
import pytest

from driftsheet import simulate
from driftsheet.model.convergence import se_proportion
from driftsheet.model.inputs import paper_example


def spread(r):
    c = np.cov(r.east_m, r.north_m)
    return math.sqrt(c[0, 0] + c[1, 1])


def flight(**kw):
    d = dict(paper_example(), error_model="paper")
    d.update(apogee_ft=10000.0, main_ft=1000.0, **kw)  # a typical 3 km descent
    return d


def exact_spread(d):
    """sqrt(var east + var north) of the landings, from the closed-form moments."""
    from driftsheet import Inputs
    from driftsheet.model.descent import mean_pass
    from driftsheet.model.moments import landing_moments
    from driftsheet.model.montecarlo import slice_sigmas
    inp = Inputs.from_dict(d)
    prof = mean_pass(inp)
    return math.sqrt(np.trace(landing_moments(prof, slice_sigmas(inp, prof), inp.correlation_ft).cov))


@pytest.mark.parametrize("lam", [3000.0, "profile"])
def test_correlated_errors_do_not_depend_on_the_slice_thickness(lam):
    # exactly (tests/model/test_moments.py checks the moments against the passes): what is
    # left, under 2 %, is the paper's VRB band, whose edges move with the slicing
    coarse = exact_spread(flight(correlation_ft=lam, slice_ft=100.0))
    fine = exact_spread(flight(correlation_ft=lam, slice_ft=25.0))
    assert abs(fine / coarse - 1) < 0.02
    # and the passes say the same within 4 standard errors of a spread (about 0.3 % at 60,000)
    assert spread(simulate(flight(correlation_ft=lam, slice_ft=25.0), points=60_000, seed=2)) == pytest.approx(
        fine, rel=4 * 0.003)


def test_independent_slices_spread_scales_with_the_square_root_of_the_thickness():
    # A smooth profile (no VRB row): with the paper's VRB step the flagged band's edges move
    # with the slicing (at 100 ft the slice centres fall on the nearest-row ties), which adds
    # a few per cent of its own; that converges from 50 ft down.
    rows = [[r[0], r[1], 0, r[3]] for r in paper_example()["f214_input"]]
    n = 40_000
    coarse = spread(simulate(flight(slice_ft=100.0, f214_input=rows), points=n, seed=5))
    fine = spread(simulate(flight(slice_ft=25.0, f214_input=rows), points=n, seed=6))
    assert coarse / fine == pytest.approx(math.sqrt(100 / 25), rel=0.02)


def test_correlation_widens_the_spread_severalfold():
    n = 20_000
    paper = spread(simulate(flight(), points=n, seed=7))
    column = spread(simulate(flight(correlation_ft="profile"), points=n, seed=8))
    assert column > 4 * paper
    ar = spread(simulate(flight(correlation_ft=3000.0), points=n, seed=9))
    assert paper < ar < column


def test_profile_direction_noise_rotates_the_mean_drift():
    """One direction error per pass for the whole column, no speed error: every landing is the
    mean-pass drift D rotated by the same angle d ~ N(0, sigma²). So the range is |D| exactly,
    the mean is exp(-sigma²/2) D, the bearing's circular sd is sigma, and the variances along
    and across D are |D|² ((1 + e^(-2s²))/2 - e^(-s²)) and |D|² (1 - e^(-2s²))/2."""
    sigma_deg = 20.0
    d = flight(correlation_ft="profile", sigma_speed_low_ms=0.0, sigma_speed_high_ms=0.0, sigma_dir_deg=sigma_deg,
               var_speed_factor=0.0, var_dir_deg=sigma_deg)
    n = 40_000
    r = simulate(d, points=n, seed=10)
    D = np.array([r.mean_pass.landing_east_m, r.mean_pass.landing_north_m])
    L = np.linalg.norm(D)
    s = math.radians(sigma_deg)
    rng, brg = r.range_bearing()
    np.testing.assert_allclose(rng, L, rtol=1e-5)
    mean = np.array([r.east_m.mean(), r.north_m.mean()])
    u = D / L
    v = np.array([u[1], -u[0]])
    var_along = L ** 2 * ((1 + math.exp(-2 * s * s)) / 2 - math.exp(-s * s))
    var_across = L ** 2 * (1 - math.exp(-2 * s * s)) / 2
    se_along = math.sqrt(var_along / n)
    assert abs(mean @ u - math.exp(-s * s / 2) * L) < 4 * se_along
    assert abs(mean @ v) < 4 * math.sqrt(var_across / n)
    pts = np.column_stack([r.east_m, r.north_m]) - mean
    assert np.var(pts @ u) == pytest.approx(var_along, rel=0.05)
    assert np.var(pts @ v) == pytest.approx(var_across, rel=0.03)
    assert r.scatter.bearing_deg.sd == pytest.approx(sigma_deg, rel=0.02)


def test_the_model_used_is_written_with_the_result(paper):
    assert "independent slices" in simulate(paper, points=10, seed=1).to_dict()["model"]
    assert "λ = 3,000 ft" in simulate(paper, points=10, seed=1, correlation_ft=3000).to_dict()["model"]
    assert "profile" in simulate(paper, points=10, seed=1, correlation_ft="profile").to_dict()["model"]


def test_reported_standard_errors_match_the_spread_over_seeds():
    d = flight(range_radius_m=800.0, correlation_ft=2000.0)  # P(outside) about 13 %
    n, reps = 4000, 120
    stats, ses = [], []
    for seed in range(reps):
        r = simulate(d, points=n, seed=100 + seed)
        rd = r.to_dict()
        stats.append([rd["scatter"]["mean_east_m"], rd["scatter"]["mean_north_m"], rd["scatter"]["range_m"]["sd"],
                      rd["containment_radii_m"]["0.997"], rd["probability_outside"]["p"]])
        se = rd["convergence"]["standard_errors"]
        ses.append([se["mean_east_m"], se["mean_north_m"], se["range_sd_m"], se["radius_997_m"], se["p_outside"]])
    spread_over_seeds = np.std(np.array(stats), axis=0, ddof=1)
    reported = np.mean(np.array(ses), axis=0)
    assert 0.02 < np.mean(np.array(stats)[:, 4]) < 0.5  # a P(outside) worth estimating
    # with 120 seeds the spread itself is known to about 6.5 %: 20 % is three of those
    np.testing.assert_allclose(reported, spread_over_seeds, rtol=0.2)


def test_auto_points_reaches_what_the_standard_error_formula_needs():
    d = flight(range_radius_m=800.0, correlation_ft=2000.0, points="auto", auto_p_tol_pp=0.25, seed=11)
    r = simulate(d)
    conv = r.to_dict()["convergence"]
    p = r.rso.outside.p
    tol = 0.0025
    formula = p * (1 - p) / tol ** 2  # the n at which sqrt(p (1 - p) / n) = tol
    assert conv["auto"] and conv["converged"] and conv["points"] == r.points
    assert se_proportion(r.rso.outside.outside, r.points) <= tol
    assert 0.9 * formula <= r.points <= 1.5 * formula + 20 * 512
    # and the radius tolerance holds too
    assert conv["standard_errors"]["radius_997_m"] <= 0.01 * r.rso.radii[0.997]


def test_auto_points_stops_at_the_cap_and_says_so():
    d = flight(range_radius_m=800.0, correlation_ft=2000.0, points="auto", auto_p_tol_pp=0.01,
               auto_max_points=30_000, seed=12)
    r = simulate(d)
    assert r.points == 30_000 and r.to_dict()["convergence"]["converged"] is False
    assert any("stopped at the cap" in w for w in r.warnings)
    # a cap under 1,000: the few-points warning names the cap to raise, not "points = auto" (it is)
    r = simulate(dict(d, auto_max_points=300))
    few = [w for w in r.warnings if w.startswith("Only ")]
    assert r.points == 300 and few == ["Only 300 points: the 99.7 % figures rest on a few landings; raise "
                                       "auto_max_points (it is 300) to 10,000 or more for a go/no-go decision"]


def test_auto_points_extends_the_same_stream():
    d = flight(points="auto", seed=13)
    r = simulate(d)
    fixed = simulate(d, points=r.points)
    np.testing.assert_array_equal(r.east_m, fixed.east_m)
