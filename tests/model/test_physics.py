"""Physical laws of the model against their closed forms (one test per law)."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from driftsheet import InputError, Inputs, simulate
from driftsheet.model.atmosphere import density
from driftsheet.model.descent import air_density, mean_pass, slice_edges_ft
from driftsheet.model.drag import DragModel, terminal_velocity
from driftsheet.units import FT, INCH, KNOT, SQIN
from driftsheet.model.wind import WindProfile

G, R = 9.80665, 287.04


def test_density_at_sea_level_is_rho0():
    assert density(0.0, 1.225, 288.15, 0.008, R, G) == pytest.approx(1.225, rel=1e-15)


def test_density_halves_by_24000_ft():
    # The paper: "it decreases by 50% by 24000 ft"; MODEL.md: about 0.48 rho0.
    t = 288.15 - 0.008 * 24000 * FT
    exact = 1.225 * (t / 288.15) ** (G / (0.008 * R) - 1)
    got = density(24000 * FT, 1.225, 288.15, 0.008, R, G)
    assert got == pytest.approx(exact, rel=1e-12)
    assert got / 1.225 == pytest.approx(0.476, abs=0.002)


def test_isothermal_limit_at_zero_lapse():
    h = np.array([0.0, 1000.0, 7000.0])
    iso = density(h, 1.2, 250.0, 0.0, R, G)
    np.testing.assert_allclose(iso, 1.2 * np.exp(-G * h / (R * 250.0)), rtol=1e-14)
    # and the law is continuous into it
    np.testing.assert_allclose(density(h, 1.2, 250.0, 1e-9, R, G), iso, rtol=1e-6)


def test_density_law_refuses_nonpositive_temperature():
    with pytest.raises(InputError) as e:
        density(40000.0, 1.225, 288.15, 0.008, R, G)
    assert e.value.key == "lapse_k_per_km"


def test_temperature_below_zero_inside_descent_is_an_input_error(paper):
    paper["lapse_k_per_km"] = 40.0  # T0 - L h = -13.6 K at 24,750 ft AMSL
    with pytest.raises(InputError, match="lapse_k_per_km"):
        Inputs.from_dict(paper)


def constant_density_inputs(paper):
    # With L = g/R the density law's exponent g/(LR) - 1 is 0: density is rho0 everywhere.
    paper.update(lapse_k_per_km=1000 * G / R, apogee_ft=3000.0, main_ft=3000.0, launch_alt_ft=0.0,
                 f214_input=[[0, 90, 0, 20]])
    return Inputs.from_dict(paper)


def test_constant_density_and_wind_drift_is_wind_times_time(paper):
    inp = constant_density_inputs(paper)
    prof = mean_pass(inp)
    np.testing.assert_allclose(prof.density, 1.225, rtol=1e-12)
    area = DragModel.from_inputs(inp).phase2_m2
    v = math.sqrt(2 * 8.0 * G / (1.225 * area))
    t = 3000 * FT / v
    assert prof.descent_time_s == pytest.approx(t, rel=1e-12)
    # wind FROM 090 at 20 kt carries the rocket due west for the whole descent
    assert prof.landing_east_m == pytest.approx(-20 * KNOT * t, rel=1e-12)
    assert prof.landing_north_m == pytest.approx(0.0, abs=1e-9)


def test_no_wind_descent_time_matches_quadrature(paper):
    paper["f214_input"] = [[0, 0, 0, 0]]
    inp = Inputs.from_dict(paper)
    drag = DragModel.from_inputs(inp)

    def inv_v(h_agl_ft, acd):  # s per m at h ft AGL
        rho = float(air_density(inp, inp.launch_alt_ft + h_agl_ft))
        return 1.0 / terminal_velocity(inp.mass_kg, inp.gravity, rho, acd)

    upper = quad(inv_v, inp.main_ft, inp.apogee_ft, args=(drag.phase1_m2,), epsabs=0, epsrel=1e-12)[0]
    lower = quad(inv_v, 0.0, inp.main_ft, args=(drag.phase2_m2,), epsabs=0, epsrel=1e-12)[0]
    exact = (upper + lower) * FT
    prof = mean_pass(inp)
    assert prof.descent_time_s == pytest.approx(exact, rel=1e-6)
    assert prof.landing_east_m == 0 and prof.landing_north_m == 0


def test_drag_areas_of_appendix_1(paper):
    d = DragModel.from_inputs(Inputs.from_dict(paper))
    assert d.body_m2 == pytest.approx(0.7071 * 70 * INCH * 3 * INCH)
    assert d.fins_m2 == pytest.approx(0.7071 * 1.66 * 18 * SQIN)
    assert d.drogue_m2 == 0.0  # drogue diameter 0: no drogue
    assert d.main_m2 == pytest.approx(math.pi * (60 * INCH) ** 2 / 4 * 2.0)
    assert d.phase1_m2 == pytest.approx(d.body_m2 + d.fins_m2)
    paper.update(drogue_diameter_in=24, drogue_cd=1.5)
    d2 = DragModel.from_inputs(Inputs.from_dict(paper))
    assert d2.drogue_m2 == pytest.approx(math.pi * (24 * INCH) ** 2 / 4 * 1.5)


def test_equilibrium_velocity_balances_weight():
    v = terminal_velocity(8.0, G, 1.1, 3.7)
    assert 0.5 * 1.1 * 3.7 * v ** 2 == pytest.approx(8.0 * G, rel=1e-14)


def test_slices_split_exactly_at_main_altitude():
    e = slice_edges_ft(24000, 1050, 100)
    assert e[0] == 24000 and e[-1] == 0
    assert 1050 in e and 1100 in e and 1000 in e
    assert np.all(np.diff(e) < 0)
    e2 = slice_edges_ft(1030, 500, 100)  # last slice thinner, ends at the ground
    assert list(e2[-3:]) == [130.0, 30.0, 0.0]


def test_two_phases_split_at_main(paper):
    prof = mean_pass(Inputs.from_dict(paper))
    assert np.all(prof.phase[prof.bottom_agl_ft >= 1000] == 1)
    assert np.all(prof.phase[prof.top_agl_ft <= 1000] == 2)
    # under main the descent is much slower
    assert prof.velocity_ms[prof.phase == 2].max() < prof.velocity_ms[prof.phase == 1].min()


def test_motor_ejection_is_all_under_main(paper):
    paper.update(apogee_ft=3000.0, main_ft=3000.0)
    inp = Inputs.from_dict(paper)
    prof = mean_pass(inp)
    assert inp.motor_ejection and np.all(prof.phase == 2)
    acd = DragModel.from_inputs(inp).phase2_m2
    rho = air_density(inp, prof.mid_amsl_ft)
    np.testing.assert_allclose(prof.velocity_ms, np.sqrt(2 * 8 * G / (rho * acd)), rtol=1e-12)
    # main above apogee is motor ejection too, and a warning says so
    paper["main_ft"] = 4000.0
    r = simulate(paper, points=10, seed=1)
    assert r.inputs.motor_ejection and any("motor ejection" in w for w in r.warnings)


def test_a_main_at_0_ft_never_opens_and_a_warning_says_so(paper):
    """A main at 0 ft AGL opens at the ground: the whole descent is the body's (no drogue
    here), at its own terminal speed, and the run says why; 30 ft is a main that opens."""
    paper.update(main_ft=0.0)
    r = simulate(paper, points=10, seed=1)
    prof = mean_pass(r.inputs)
    assert np.all(prof.phase == 1) and r.mean_pass.landing_speed_ms > 30
    assert any(w.startswith("Main chute altitude is 0 ft AGL: the main would open at the ground") for w in r.warnings)
    paper.update(main_ft=30.0)
    r = simulate(paper, points=10, seed=1)
    assert r.mean_pass.landing_speed_ms < 7 and not any("0 ft AGL" in w for w in r.warnings)
    paper.update(main_ft=0.0, main_diameter_in=0.0, drogue_diameter_in=24.0)     # no main at all: nothing to say
    assert not any("Main chute altitude is 0" in w for w in simulate(paper, points=10, seed=1).warnings)


def test_altitudes_are_offset_by_launch_site(paper):
    paper.update(launch_alt_ft=2000.0)
    prof = mean_pass(Inputs.from_dict(paper))
    assert prof.mid_amsl_ft[0] == pytest.approx(2000 + 24000 - 50)
    assert prof.mid_amsl_ft[-1] == pytest.approx(2000 + 50)


def test_landing_energy_is_half_m_v_squared(paper):
    inp = Inputs.from_dict(paper)
    prof = mean_pass(inp)
    rho = float(air_density(inp, 750))
    v = math.sqrt(2 * 8 * G / (rho * DragModel.from_inputs(inp).phase2_m2))
    assert prof.landing_speed_ms == pytest.approx(v)
    assert prof.landing_energy_j == pytest.approx(0.5 * 8 * v * v)


def rows(*r):
    return Inputs.from_dict({**_minimal(), "f214_input": list(r)}).f214_input


def _minimal():
    from driftsheet.model.inputs import paper_example
    return paper_example()


def test_direction_interpolates_through_north():
    w = WindProfile.from_rows(rows([0, 350, 0, 10], [2, 10, 0, 20]))
    assert w.heading_deg_at(1000) == pytest.approx(0.0, abs=1e-12) or w.heading_deg_at(1000) == pytest.approx(360)
    assert w.heading_deg_at(500) == pytest.approx(355.0)
    assert w.heading_deg_at(1500) == pytest.approx(5.0)
    assert w.speed_kt_at(1500) == pytest.approx(17.5)
    # and the other way round, 010 -> 350
    w2 = WindProfile.from_rows(rows([0, 10, 0, 10], [2, 350, 0, 20]))
    assert w2.heading_deg_at(500) == pytest.approx(5.0)


def test_ends_are_held_and_rows_sorted():
    w = WindProfile.from_rows(rows([10, 90, 0, 30], [1, 270, 0, 10]))
    assert w.speed_kt_at(0) == 10 and w.heading_deg_at(0) == 270
    assert w.speed_kt_at(30000) == 30 and w.heading_deg_at(30000) == 90


def test_apogee_above_wind_data_warns(paper):
    r = simulate(paper, points=10, seed=1)
    assert any("above the top of the wind data" in w for w in r.warnings)
    paper["apogee_ft"] = 20000
    assert not any("wind data" in w for w in simulate(paper, points=10, seed=1).warnings)


@pytest.mark.parametrize("lowest_kft,apogee_ft,held", [
    (5, 24_000, "the descent's lowest 4,250 ft, down to the ground"),   # 5,000 - 750 ft of site
    (18, 10_000, "the whole descent"),                                   # no row below the 10,750 ft top
    (1.7, 24_000, None),                                                  # 950 ft above the site: within 1,000 ft
])
def test_a_lowest_wind_row_high_above_the_site_warns_that_its_wind_is_held_to_the_ground(paper, lowest_kft,
                                                                                         apogee_ft, held):
    """Below the lowest row its wind is held: where that row is more than 1,000 ft above the
    site, the low descent drifts in a wind nobody gave, and the run says how much of it."""
    paper["f214_input"] = [r for r in paper["f214_input"] if r[0] > lowest_kft] + [[lowest_kft, 120, 0, 10]]
    paper["apogee_ft"] = apogee_ft
    warned = [w for w in simulate(paper, points=10, seed=1).warnings if w.startswith("The lowest wind row")]
    gap = lowest_kft * 1000 - paper["launch_alt_ft"]
    assert warned == ([] if held is None else [
        f"The lowest wind row is {lowest_kft * 1000:,.0f} ft AMSL, {gap:,.0f} ft above the launch site: its wind is "
        f"held over {held}, where no wind was given. Give the lower rows (the F214's surface and 1,000 ft winds)"])


def test_density_mismatch_warns(paper):
    paper["density0"] = 1.25  # Figure 11's misprint
    r = simulate(paper, points=10, seed=1)
    assert any("P0/(R T0)" in w for w in r.warnings)
    paper["density0"] = 1.225
    assert not any("P0/(R T0)" in w for w in simulate(paper, points=10, seed=1).warnings)


def test_vrb_heading_takes_nearest_row_and_sets_flag():
    r = rows([0, 120, 0, 4], [1, 120, 0, 10], [2, "VRB", 0, 5], [5, 90, 0, 20])
    vrb = [x for x in r if x.alt_kft == 2][0]
    assert vrb.variable and vrb.heading_vrb and vrb.heading_deg == 120  # 1 kft is nearer than 5
    r2 = rows([0, 120, 0, 4], [3, "VRB", 0, 5], [4, 200, 0, 20])
    assert [x for x in r2 if x.alt_kft == 3][0].heading_deg == 200


def test_variable_flag_applies_to_slices_nearest_the_flagged_row(paper):
    prof = mean_pass(Inputs.from_dict(paper))  # 2 kft row flagged, neighbours at 1 and 5 kft
    # nearest row to mid-altitude h is 2 kft when 1500 < h <= 3500 ft AMSL (a tie goes to the
    # lower row: the slice centred on 3500 ft is flagged, one centred on 1500 ft would not be)
    expect = (prof.mid_amsl_ft > 1500) & (prof.mid_amsl_ft <= 3500)
    assert 3500 in prof.mid_amsl_ft
    np.testing.assert_array_equal(prof.variable, expect)



def test_a_rocket_left_as_the_templates_example_is_said_to_be_the_papers(paper):
    """A new template holds the paper's rocket: a run on it is advice for that rocket, so it
    says so until any of its numbers is typed."""
    from driftsheet.model.simulate import ROCKET_KEYS
    note = [w for w in simulate(paper, points=10, seed=1).warnings if w.startswith("The rocket is")]
    assert note == ["The rocket is the template's example, the paper's (24,000 ft apogee, main at 1,000 ft, 8 kg, "
                    "a 60 in main): if it is not yours, type your own into Descent Input and Rocket Data, or import "
                    "its design with driftsheet import"]
    for key in ROCKET_KEYS:
        changed = dict(paper, **{key: paper[key] + 1.0})
        assert not [w for w in simulate(changed, points=10, seed=1).warnings if w.startswith("The rocket is")], key


def test_f214_rows_left_as_the_templates_example_are_said_to_be_the_papers_day(paper):
    """The template's F214 is the paper's Figure 7: a run on it flies the paper's day. Any row
    changed (as a fetch or a typed chart changes them) and nothing is said."""
    said = "The F214 rows are the template's example, the paper's Figure 7, not a forecast of your launch"
    assert sum(w.startswith(said) for w in simulate(paper, points=10, seed=1).warnings) == 1
    rows = [list(r) for r in paper["f214_input"]]
    rows[0][3] += 1.0   # the surface wind a knot stronger
    assert not any(w.startswith(said) for w in simulate(dict(paper, f214_input=rows), points=10, seed=1).warnings)
