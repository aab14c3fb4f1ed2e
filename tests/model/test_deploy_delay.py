"""The deploy delay at apogee (docs/MODEL.md "The deploy delay at apogee"): the rocket falls
from rest with nothing open for apogee_deploy_delay_s, then the first chute opens. The fall is
checked against its closed form, free fall with drag, v(t) = v_t tanh(g t / v_t) and
h(t) = (v_t² / g) ln cosh(g t / v_t), with v_t and the air worked out here from Appendix 1 and
the density law; the landing against the wind over the time the fall adds."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from driftsheet import Inputs, simulate
from driftsheet.model.descent import main_at, mean_landings, mean_pass
from driftsheet.model.failures import failure_modes
from driftsheet.model.inputs import paper_example
from driftsheet.model.wind import WindProfile
from driftsheet.units import FT, INCH, KNOT, SQIN

DELAY = 3.0
WIND_KT = 20.0        # from 270° at every height: the drift is due east, WIND_KT × the time


def flight(**changes) -> Inputs:
    """The paper's rocket with a 24 in drogue, in a uniform westerly."""
    d = dict(paper_example(), error_model="paper", drogue_diameter_in=24.0, drogue_cd=1.5,
             f214_input=[[0, 270, 0, WIND_KT], [30, 270, 0, WIND_KT]])
    d.update(changes)
    return Inputs.from_dict(d)


def rho(inp: Inputs, h_amsl_ft: float) -> float:
    """The density law (docs/MODEL.md "Density law"), written out: ρ0 (T/T0)^(g/(L R) - 1)."""
    lapse = inp.lapse_k_per_km / 1000.0
    t = inp.temp0_k - lapse * h_amsl_ft * FT
    return inp.density0 * (t / inp.temp0_k) ** (inp.gravity / (lapse * inp.gas_constant) - 1.0)


def body_vt(inp: Inputs, apogee_ft: float) -> float:
    """The body's terminal speed (m/s) at the apogee's air: body 0.7071 l d and fins
    0.7071 × 1.66 A_f, Cd 1 (Appendix 1)."""
    area = 0.7071 * inp.body_length_in * INCH * inp.body_diameter_in * INCH + 0.7071 * 1.66 * inp.fin_area_sqin * SQIN
    return math.sqrt(2 * inp.mass_kg * inp.gravity / (rho(inp, inp.launch_alt_ft + apogee_ft) * area))


def test_the_fall_from_apogee_is_free_fall_with_drag_for_the_delay():
    inp = flight(apogee_deploy_delay_s=DELAY)
    g, vt = inp.gravity, body_vt(inp, inp.apogee_ft)
    mp = mean_pass(inp)
    fall = mp.phase == 0
    k = int(fall.sum())
    assert k >= 1 and np.all(fall[:k]) and not fall[k:].any()           # the top slices, then the chutes
    depth_m = vt ** 2 / g * math.log(math.cosh(g * DELAY / vt))
    assert 0.5 * g * DELAY ** 2 > depth_m > 0.9 * 0.5 * g * DELAY ** 2   # a little under ½ g t²
    assert mp.bottom_agl_ft[k - 1] == pytest.approx(inp.apogee_ft - depth_m / FT, abs=1e-6)
    assert mp.cum_time_s[k - 1] == pytest.approx(DELAY, rel=1e-12)      # the chute opens after the delay
    for i in range(k):          # the time at each slice's foot: t = (v_t/g) arccosh(exp(g h / v_t²))
        z = (inp.apogee_ft - mp.bottom_agl_ft[i]) * FT
        assert mp.cum_time_s[i] == pytest.approx(vt / g * math.acosh(math.exp(g * z / vt ** 2)), rel=1e-10)
    # the mean speed in each slice lies between v(t) at its top and at its foot, below v_t
    v = lambda t: vt * math.tanh(g * t / vt)
    starts = np.concatenate([[0.0], mp.cum_time_s[:k - 1]])
    for i in range(k):
        assert v(starts[i]) < mp.velocity_ms[i] < v(mp.cum_time_s[i]) < vt
    # below the opening the descent is the undelayed one's: the same slices, speeds and times
    plain = mean_pass(flight())
    j = int(np.searchsorted(-plain.top_agl_ft, -mp.top_agl_ft[k + 1]))  # the first whole slice below
    np.testing.assert_array_equal(mp.top_agl_ft[k + 1:], plain.top_agl_ft[j:])
    np.testing.assert_allclose(mp.velocity_ms[k + 1:], plain.velocity_ms[j:], rtol=1e-14)
    np.testing.assert_allclose(mp.time_s[k + 1:], plain.time_s[j:], rtol=1e-14)
    assert mp.landing_speed_ms == plain.landing_speed_ms


def test_the_landing_moves_by_the_wind_over_the_time_the_fall_adds():
    """In a uniform wind the drift is the wind × the descent time: the fall adds the delay and
    takes away the time the drogue would have taken over its depth (the drogue's speed
    integrated here over the heights, at the density law's air)."""
    delayed, plain = mean_pass(flight(apogee_deploy_delay_s=DELAY)), mean_pass(flight())
    for mp in (delayed, plain):
        assert mp.landing_east_m == pytest.approx(WIND_KT * KNOT * mp.descent_time_s, rel=1e-12)
        assert mp.landing_north_m == pytest.approx(0.0, abs=1e-6)
    inp = flight()
    area = (0.7071 * inp.body_length_in * INCH * inp.body_diameter_in * INCH
            + 0.7071 * 1.66 * inp.fin_area_sqin * SQIN + math.pi / 4 * (24 * INCH) ** 2 * 1.5)
    drogue_s_per_m = lambda h_ft: math.sqrt(rho(inp, inp.launch_alt_ft + h_ft) * area / (2 * inp.mass_kg * inp.gravity))
    opens_ft = delayed.bottom_agl_ft[int((delayed.phase == 0).sum()) - 1]
    under_drogue = quad(drogue_s_per_m, opens_ft, inp.apogee_ft, epsabs=0, epsrel=1e-12)[0] * FT
    added = delayed.descent_time_s - plain.descent_time_s
    assert added == pytest.approx(DELAY - under_drogue, abs=1e-3)
    assert added > 1.0                                     # the body starts from rest: slower than the drogue at first
    assert delayed.landing_east_m - plain.landing_east_m == pytest.approx(WIND_KT * KNOT * added, rel=1e-9)


def test_every_pass_and_every_failure_mode_flies_the_fall():
    """With no wind error every randomised pass lands on the mean pass; each failure mode's
    mean pass is its ordinary flight's, the fall included (the same delay, then its chutes)."""
    d = dict(apogee_deploy_delay_s=DELAY, k_random=0.0, k_variability=0.0, points=300, seed=1,
             p_main_fails_pct=2.0, p_drogue_fails_pct=1.0, p_nothing_opens_pct=1.0)
    inp = flight(**d)
    r = simulate(inp)
    mp = mean_pass(inp)
    assert (mp.phase == 0).any()
    np.testing.assert_allclose(r.east_m, mp.landing_east_m, rtol=0, atol=1e-6)
    np.testing.assert_allclose(r.north_m, mp.landing_north_m, rtol=0, atol=1e-6)
    plain = simulate(flight(**dict(d, apogee_deploy_delay_s=0.0)))
    for mode in failure_modes(inp):
        flown = next(m for m in r.modes if m.key == mode.key)
        want = mean_pass(mode.inputs)
        np.testing.assert_array_equal(flown.mean_pass.time_s, want.time_s)
        assert want.cum_time_s[int((want.phase == 0).sum()) - 1] == pytest.approx(DELAY, rel=1e-12)
        other = next(m for m in plain.modes if m.key == mode.key)
        assert flown.mean_pass.landing_east_m != other.mean_pass.landing_east_m


@pytest.mark.parametrize("apogees, main_ft", [([24_000.0, 8_050.0, 1_030.0, 700.0], 1000.0),   # the last two: the
                                              ([3_000.0, 120.0], 3000.0)])                    # fall meets the main
def test_the_limits_sweep_flies_each_apogees_own_fall_as_its_mean_pass(apogees, main_ft):
    """mean_landings (the limits' sweep) gives each apogee the mean pass of a direct run to the
    bit: its fall from its own apogee's air; where the fall reaches the main's height first the
    main opens there; a motor-ejection main (at apogee) is the chute delayed, and at 120 ft the
    fall reaches the ground first, landing at v(t)."""
    inp = flight(apogee_deploy_delay_s=DELAY, main_ft=main_ft, p_main_fails_pct=2.0)
    flights = [m.inputs for m in failure_modes(inp)]
    wind = WindProfile.from_rows(inp.f214_input)
    for f, rows in zip(flights, mean_landings(flights, wind, apogees)):
        for i, a in enumerate(apogees):
            mp = mean_pass(f.replace(apogee_ft=a, main_ft=main_at(f, a)), wind)
            n = rows.slices[i]
            np.testing.assert_array_equal(rows.time_s[i, :n], mp.time_s)
            assert (rows.east_m[i], rows.north_m[i]) == (mp.landing_east_m, mp.landing_north_m)
            fall = mp.phase == 0
            floor = main_at(f, a) if main_at(f, a) < a else 0.0
            depth_ft = body_vt(f, a) ** 2 / f.gravity * math.log(math.cosh(f.gravity * DELAY / body_vt(f, a))) / FT
            assert mp.bottom_agl_ft[fall][-1] == pytest.approx(max(a - depth_ft, floor), abs=1e-6)
            if a - depth_ft < 0:   # it lands falling: v(t) at the time it takes, (v_t/g) arccosh(exp(g h / v_t²))
                vt, g = body_vt(f, a), f.gravity
                t = vt / g * math.acosh(math.exp(g * a * FT / vt ** 2))
                assert fall.all() and mp.descent_time_s == pytest.approx(t, rel=1e-10) and t < DELAY
                assert mp.landing_speed_ms == pytest.approx(vt * math.tanh(g * t / vt), rel=1e-10)


def test_the_descent_check_without_body_drag_keeps_the_fall_before_the_chute_opens():
    """Failing first: 'without body and fin drag' (what OpenRocket does not add under a chute)
    also took the body's drag from the fall with nothing open, so the bare rocket fell near
    freely for the delay (Tube_fin_rocket: 65 s against OpenRocket's 70, where the rocket with
    its drag takes 75). The fall is the same in both; only the time under the chutes, from the
    height the first opens at, is flown without the body: here the 24 in drogue alone to the
    main, then with the main, integrated over the density law's air."""
    from driftsheet.model.design import descent_check
    inp = flight(apogee_deploy_delay_s=DELAY)
    mp = mean_pass(inp)
    k = int((mp.phase == 0).sum())
    opens_ft = mp.bottom_agl_ft[k - 1]
    assert mp.cum_time_s[k - 1] == pytest.approx(DELAY, rel=1e-12)
    drogue = math.pi / 4 * (24 * INCH) ** 2 * 1.5
    both = drogue + math.pi / 4 * (inp.main_diameter_in * INCH) ** 2 * inp.main_cd
    s_per_m = lambda area: lambda h_ft: math.sqrt(rho(inp, inp.launch_alt_ft + h_ft) * area / (2 * inp.mass_kg * inp.gravity))
    bare = (DELAY + quad(s_per_m(drogue), inp.main_ft, opens_ft, epsabs=0, epsrel=1e-12)[0] * FT
            + quad(s_per_m(both), 0.0, inp.main_ft, epsabs=0, epsrel=1e-12)[0] * FT)
    check = descent_check(inp, 100.0)
    assert check.ours_s == pytest.approx(mp.descent_time_s, rel=1e-12)
    assert check.bare_s == pytest.approx(bare, rel=2e-5)     # the slices' mid-point air against the integral
