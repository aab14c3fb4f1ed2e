"""The ascent in the Monte-Carlo passes (issue 41): a run's landings with the ascent on against
passes whose ascents are flown nonlinearly, slice by slice, through each pass's own perturbed
winds (the forecast error's deep and local parts), and descend through the same winds."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import driftsheet
from driftsheet.model.ascent import fly
from driftsheet.model.ascent_response import ProfileWinds, slice_of
from driftsheet.model.ascent_run import fly_book
from driftsheet.model.ascent_source import SIMULATION, AscentSource
from driftsheet.model.databranch import ascent_table, flown_conditions
from driftsheet.model.descent import mean_pass
from driftsheet.model.forecast_error import vector_error
from driftsheet.model.inputs import Inputs, paper_example
from driftsheet.model.montecarlo import correlation_phi
from driftsheet.model.wind import WindProfile
from driftsheet.units import FT

DESIGNS = Path(__file__).resolve().parents[2].parent / "shared" / "designs"
WESTERLY = [[0, 270, 0, 8], [1, 270, 0, 12], [2, 260, 0, 16], [5, 250, 0, 25], [10, 250, 0, 35]]


@pytest.fixture(scope="module")
def source():
    from defusedxml import ElementTree as DET
    from driftsheet.commands.import_design import design_xml
    name = "RocketSerializer--rocket_with_elliptical_fins.ork"
    el = next(DET.fromstring(design_xml(DESIGNS / name)).iter("simulation"))
    return AscentSource(SIMULATION, name, table=ascent_table(el, name), conditions=flown_conditions(el))


def book(**kw) -> Inputs:
    """The design's rocket under one chute opening at apogee, in a westerly."""
    d = paper_example()
    d.update(f214_input=WESTERLY, apogee_ft=2000.0, main_ft=20000.0, mass_kg=0.437, body_diameter_in=2.0,
             body_length_in=30.0, fin_area_sqin=4.0, main_diameter_in=24.0, main_cd=0.8, launch_alt_ft=300.0,
             ascent=True, rod_length_m=1.0, seed=7)
    d.update(kw)
    return Inputs.from_dict(d)


def test_a_westerly_puts_the_flown_apogee_upwind_and_the_results_say_it_was_flown(source):
    r = driftsheet.simulate(book(), points=2000, ascent=source)
    assert r.apogee.flown and 180 < r.apogee.bearing_deg < 360 and r.apogee.offset_m > 50
    assert 0 < r.apogee.rod_exit_aoa_deg < 15 and not any("angle of attack" in w for w in r.warnings)
    assert r.inputs.apogee_ft == pytest.approx(r.apogee.altitude_ft) and r.inputs.motor_ejection
    assert "flown in these winds" in r.apogee.describe()
    j = r.to_dict()["apogee"]
    assert j["how"] == "flown" and j["typed"]["altitude_ft"] == 2000.0 and j["offset_m"] == r.apogee.offset_m
    typed = driftsheet.simulate(book(ascent=False), points=2000, ascent=source)
    assert typed.to_dict()["apogee"] == dict(altitude_ft=2000.0, altitude_m=2000.0 * FT, offset_m=0.0,
                                             bearing_deg=0.0, how="typed")


def test_a_rocket_that_leaves_its_rod_at_a_large_angle_of_attack_is_warned_of(source):
    """In a 12 kt surface wind the design leaves its 1 m rod at 19 m/s, 18° off the airspeed: more
    than the 15° under which the normal force is fitted (the fins stall above), so the ascent's
    apogee there is the model's extrapolation, and the run says so."""
    r = driftsheet.simulate(book(f214_input=[[0, 270, 0, 12]] + WESTERLY[1:]), points=200, ascent=source)
    assert r.apogee.rod_exit_aoa_deg > 15
    said = [w for w in r.warnings if "angle of attack" in w]
    assert len(said) == 1 and f"off the rod at {r.apogee.rod_exit_ms:.1f} m/s" in said[0], r.warnings
    assert f"{r.apogee.rod_exit_aoa_deg:.0f}° of angle of attack, more than the 15°" in said[0]


def test_without_the_ascent_sheet_the_ascent_is_refused_by_name():
    with pytest.raises(driftsheet.InputError, match="no Ascent sheet"):
        driftsheet.simulate(book(), points=100)


def slice_by_slice(inp: Inputs, source, passes: int, seed: int):
    """Landings (east, north m from the mean pass's apogee) of passes that draw every slice's
    forecast error e_i = d + l_i (l an AR(1) down the slices), fly their ascents nonlinearly in
    the winds plus those errors, and descend from their own apogees through the same winds."""
    wind = WindProfile.from_rows(inp.f214_input)
    flown, asc, _point = fly_book(inp, source, wind)
    prof = mean_pass(flown, wind)
    err = vector_error(flown)
    rng = np.random.default_rng(seed)
    phi = correlation_phi(prof.mid_amsl_ft, err.length_ft)
    deep = rng.standard_normal((2, passes)) * err.sigma_deep_ms / math.sqrt(2)
    local = np.empty((2, prof.n, passes))
    local[:, 0] = rng.standard_normal((2, passes))
    for i in range(1, prof.n):
        local[:, i] = phi[i] * local[:, i - 1] + math.sqrt(1 - phi[i] ** 2) * rng.standard_normal((2, passes))
    e = deep[:, None, :] + local * err.sigma_local_ms / math.sqrt(2)          # 2 x slices x passes
    ap = fly(asc.data, asc.rod, asc.atmosphere,
             ProfileWinds([wind], flown.launch_alt_ft, prof.bottom_agl_ft * FT, e[0], e[1]), passes)
    th = np.radians(prof.wind_from_deg)
    w = -prof.wind_speed_ms * np.array([np.sin(th), np.cos(th)])               # 2 x slices, the air's velocity
    drift = (w[:, :, None] + e) * prof.time_s[None, :, None]
    extra = (ap.altitude_m - asc.apogee.altitude_m[0]) / prof.velocity_ms[0]   # s more (or less) under the top slice
    east = drift[0].sum(0) + extra * (w[0, 0] + e[0, 0]) + ap.east_m - asc.apogee.east_m[0]
    north = drift[1].sum(0) + extra * (w[1, 0] + e[1, 0]) + ap.north_m - asc.apogee.north_m[0]
    return east, north


def test_the_run_s_scatter_matches_ascents_and_descents_flown_slice_by_slice(source):
    """The run draws its passes from the first-order answer of the ascent to the errors; passes
    flown nonlinearly through their own perturbed winds give the same mean and covariance."""
    inp = book()
    r = driftsheet.simulate(inp, points=40_000, ascent=source)
    ce, cn = slice_by_slice(inp, source, 2000, seed=3)
    for a, b in ((r.east_m, ce), (r.north_m, cn)):
        se = math.sqrt(a.var() / a.size + b.var() / b.size)
        assert abs(a.mean() - b.mean()) < 4 * se
        assert b.var() == pytest.approx(a.var(), rel=4 * math.sqrt(2 / b.size))
    cov_run, cov_check = np.cov(r.east_m, r.north_m)[0, 1], np.cov(ce, cn)[0, 1]
    se = math.sqrt((ce.var() * cn.var() + cov_check ** 2) / ce.size)
    assert abs(cov_run - cov_check) < 4 * se
    # and the ascent moves the scatter: without it (the apogee fixed) the spread is another
    fixed = driftsheet.simulate(inp.replace(ascent=False), points=40_000)
    assert abs(r.east_m.std() / fixed.east_m.std() - 1) > 0.05


def test_the_tilt_breaks_a_tie_of_p_outside_by_the_smallest_tilt_then_the_deepest_mean_landing(source, monkeypatch):
    """Rods whose full runs tie (none of their passes outside) are told apart by the tilt, then by
    how deep inside the range their mean lands: in a westerly, the rod leaning west (270°) over
    those leaning north, east or south, whatever order they were tried in."""
    from types import SimpleNamespace
    import driftsheet.model.tilt as T
    from driftsheet.model.geo import to_east_north
    from driftsheet.model.rso import boundary_from_inputs
    monkeypatch.setattr(T, "TILT_STEPS", 1)
    monkeypatch.setattr(T, "BEARING_STEP_DEG", 90.0)
    monkeypatch.setattr(T, "FULL_RUNS", 4)
    inp = book(range_radius_m=20_000.0, tilt_max_deg=20.0)
    tie = lambda i: SimpleNamespace(p=0.0 if i.rod_tilt_deg else 0.5, ci_low=0.0, ci_high=0.002 if i.rod_tilt_deg else 0.6,
                                    verdict="GO", points=1000)
    found = T.search(inp, source, WindProfile.from_rows(inp.f214_input), boundary_from_inputs(inp, to_east_north), tie)
    assert [t.run for t in found.trials] == [True] * 5
    deepest = max(found.trials[1:], key=lambda t: t.margin_m)
    assert deepest.bearing_deg == 270.0 and found.best is deepest


def test_slices_hold_their_heights():
    bottoms = np.array([200.0, 100.0, 0.0])            # three slices from 300 m down
    z = np.array([350.0, 300.0, 250.0, 200.0, 150.0, 100.0, 50.0, 0.0, -1.0])
    assert slice_of(bottoms, z).tolist() == [0, 0, 0, 1, 1, 2, 2, 2, 2]


def test_the_template_s_rocket_is_still_said_to_be_the_example_when_its_apogee_is_flown():
    from driftsheet.model.ascent_source import MOTOR
    from driftsheet.model.motor import read_eng
    motor = read_eng((Path(__file__).resolve().parents[1] / "data" / "motors" / "Cesaroni_M1670.eng").read_text())
    d = paper_example()
    d.update(ascent=True, ascent_cd=0.5, error_model="paper")   # the mean ascent alone: every pass starts there
    r = driftsheet.simulate(d, points=200, seed=1, ascent=AscentSource(MOTOR, "M1670.eng", motor=motor))
    assert r.apogee.flown and any(w.startswith("The rocket is the template's example") for w in r.warnings)
    assert any("under the paper's error model every pass starts from that apogee" in w for w in r.warnings)
