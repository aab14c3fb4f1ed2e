"""The ascent model (docs/MODEL.md "The ascent") against closed forms, symmetry, its limits and the
weathercocking an OpenRocket flight of a real design shows."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from driftsheet.model.ascent import (AscentData, AscentError, Atmosphere, DragTable, Pitch, PitchTable, Rod, calm,
                                     constant_wind, fly)

DESIGNS = Path(__file__).resolve().parents[2].parent / "shared" / "designs"
G = 9.80665
#: An atmosphere of (nearly) constant density: isothermal at 10^9 K, so rho varies by 1e-8 over 10 km.
FLAT = Atmosphere(1.225, 1e9, 0.0, 287.04, G)
ISA = Atmosphere(1.225, 288.15, 0.0065, 287.05, G)


def body(cn_alpha: float = 10.0, margin_m: float = 0.1, inertia: float = 0.2) -> Pitch:
    """A body of constant CNa (per rad), its CP ``margin_m`` behind its CG, and a constant moment of inertia."""
    return Pitch(np.array([0.0, 1.0]), np.full(2, 0.5), np.full(2, inertia),
                 (PitchTable(0.0, np.array([0.0, 5.0]), np.full(2, cn_alpha), np.full(2, 0.5 + margin_m)),))


def motor(thrust: float, burn: float, mass: float, cd: float = 0.0, area: float = 0.01,
          pitch: Pitch | None = None) -> AscentData:
    """A constant thrust ``thrust`` N for ``burn`` s, a constant mass, a constant Cd; the body's
    pitch flown where ``pitch`` is given."""
    t = np.array([0.0, burn, burn + 1e-6, burn + 1.0])
    return AscentData(t, np.array([thrust, thrust, 0.0, 0.0]), np.full(4, mass),
                      (DragTable(0.0, np.array([0.0, 5.0]), np.array([cd, cd]), area),), events_s=(burn,),
                      pitch=pitch)


@pytest.mark.parametrize("pitch", [None, body()], ids=["instant", "dynamic"])
def test_no_drag_vertical_apogee_is_the_closed_form(pitch):
    """No drag, constant thrust and mass: z_b = a tb²/2, v_b = a tb, apogee z_b + v_b²/(2g);
    in calm air off a vertical rod the body never turns, so its pitch changes nothing."""
    T, tb, m = 100.0, 2.0, 2.0
    a = T / m - G
    expect = 0.5 * a * tb ** 2 + (a * tb) ** 2 / (2 * G)
    ap = fly(motor(T, tb, m, pitch=pitch), Rod(1.0), FLAT)
    assert ap.altitude_m[0] == pytest.approx(expect, rel=1e-4)
    assert ap.time_s[0] == pytest.approx(tb + a * tb / G, rel=1e-4)
    assert abs(ap.east_m[0]) < 1e-9 and abs(ap.north_m[0]) < 1e-9


@pytest.mark.parametrize("pitch", [None, body()], ids=["instant", "dynamic"])
def test_quadratic_drag_vertical_apogee_is_the_closed_form(pitch):
    """Constant density, constant Cd: m dv/dt = T - m g - k v² in the burn, then the coast's
    h = m/(2k) ln(1 + k v_b²/(m g)), k = rho Cd A / 2 (the body's pitch flown or not)."""
    T, tb, m, cd, area = 200.0, 1.5, 3.0, 0.6, 0.01
    k = 0.5 * 1.225 * cd * area
    f = T - m * G
    v_b = math.sqrt(f / k) * math.tanh(tb * math.sqrt(k * f) / m)
    z_b = m / k * math.log(math.cosh(tb * math.sqrt(k * f) / m))
    expect = z_b + m / (2 * k) * math.log(1 + k * v_b ** 2 / (m * G))
    ap = fly(motor(T, tb, m, cd, area, pitch), Rod(1.0), FLAT)
    assert ap.altitude_m[0] == pytest.approx(expect, rel=2e-4)


def test_the_pitch_oscillates_at_its_restoring_moment_s_frequency_and_decays_at_its_damping(monkeypatch):
    """A crosswind that starts mid-coast (3 m/s from the west, no drag, air of constant density)
    tilts the airspeed by w/V; the body then swings about it as the linear pitch oscillator
    a'' + c a' + w_n² a = 0 with w_n² = (K + C Z) / I, K = q A CNa d the restoring moment per
    radian, C = 1/2 rho |v_a| A CNa d² the damping, Z = q A CNa / (m |v_a|) the turn of the path
    the normal force gives, c = Z + C / I. Every half period between the angle of attack's zero
    crossings is pi / sqrt(w_n² - c²/4) at its middle's speed within 0.1 % (sqrt(K / I) alone is
    17 rad/s here), and the swings decay at c/2 (less the slow growth of a falling frequency,
    d ln w / 2 dt) within 2 %."""
    import driftsheet.model.ascent as A
    monkeypatch.setattr(A, "PITCH_STEP", 0.5)
    m, area, cna, d, inertia, rho, w, starts = 2.0, 0.005, 10.0, 0.1, 0.2, 1.225, 3.0, 1.0
    data = motor(600.0, 0.5, m, 0.0, area, body(cna, d, inertia))

    def winds(z, now):
        return np.full_like(z, w if now >= starts else 0.0), np.zeros_like(z)

    track = fly(data, Rod(1.0), FLAT, winds, keep_track=True).track
    t, aoa, climb = track["t"], track["aoa_e"], np.gradient(track["z"], track["t"])
    after = t > starts
    t, aoa, climb = t[after], aoa[after], climb[after]
    assert aoa[0] == pytest.approx(w / climb[0], rel=0.05)          # the airspeed tilted by w / V
    i = np.nonzero(np.sign(aoa[1:]) != np.sign(aoa[:-1]))[0][:8]
    zeros = t[i] - aoa[i] * (t[i + 1] - t[i]) / (aoa[i + 1] - aoa[i])

    def rates(when):
        airspeed = math.hypot(np.interp(when, t, climb), w)
        q = 0.5 * rho * airspeed ** 2
        K, C, Z = q * area * cna * d, 0.5 * rho * airspeed * area * cna * d * d, q * area * cna / (m * airspeed)
        c = Z + C / inertia
        return math.sqrt((K + C * Z) / inertia - c * c / 4), c / 2

    middles = 0.5 * (zeros[1:] + zeros[:-1])
    predicted = np.array([math.pi / rates(x)[0] for x in middles])
    np.testing.assert_allclose(np.diff(zeros), predicted, rtol=1e-3)
    peaks = [np.max(np.abs(aoa[(t > a) & (t < b)])) for a, b in zip(zeros[:-1], zeros[1:])]
    decay = -np.polyfit(middles, np.log(peaks), 1)[0]
    freq = np.array([rates(x)[0] for x in middles])
    expect = np.mean([rates(x)[1] for x in middles]) + 0.5 * np.polyfit(middles, np.log(freq), 1)[0]
    assert decay == pytest.approx(expect, rel=0.02)


def test_the_rocket_waits_on_the_pad_until_the_thrust_beats_its_weight():
    with pytest.raises(AscentError, match="never lifts"):
        fly(motor(10.0, 2.0, 2.0), Rod(1.0), FLAT)


def test_calm_air_and_a_vertical_rod_put_apogee_over_the_pad():
    data = real_design()
    ap = fly(data, Rod(1.0), ISA, calm)
    assert ap.offset_m[0] < 1.0


def test_the_rocket_leaves_its_rod_at_the_closed_form_s_speed_and_angle_of_attack():
    """No drag, constant thrust and mass up a vertical rod of length L: it leaves at
    v = sqrt(2 (T/m - g) L), and a cross wind w puts its airspeed atan(w / v) off its axis there."""
    ap = fly(motor(100.0, 2.0, 2.0), Rod(1.5), FLAT, constant_wind(6.0, 270.0))
    v = math.sqrt(2 * (100.0 / 2.0 - G) * 1.5)
    assert ap.rod_exit_ms[0] == pytest.approx(v, rel=3e-4)         # the exit found inside a 0.01 s step
    assert ap.rod_exit_aoa_deg[0] == pytest.approx(math.degrees(math.atan(6.0 / ap.rod_exit_ms[0])), rel=1e-9)
    assert ap.rod_exit_aoa_deg[0] == pytest.approx(math.degrees(math.atan(6.0 / v)), rel=3e-4)
    assert fly(motor(100.0, 2.0, 2.0), Rod(1.5), FLAT).rod_exit_aoa_deg[0] == pytest.approx(0.0, abs=1e-9)


def test_a_tilted_rod_in_calm_air_puts_apogee_the_way_the_rod_leans():
    ap = fly(motor(100.0, 2.0, 2.0, 0.5), Rod(1.0, 10.0, 45.0), FLAT)
    assert ap.offset_m[0] > 10.0
    assert ap.bearing_deg[0] == pytest.approx(45.0, abs=1e-6)


def real_source(name: str = "RocketSerializer--rocket_with_elliptical_fins.ork"):
    """The first simulation with thrust of a real OpenRocket design, as driftsheet ascent reads it."""
    from driftsheet.commands.ascent import design_sources
    return design_sources(DESIGNS / name, first=True)[0]


def real_design(name: str = "RocketSerializer--rocket_with_elliptical_fins.ork"):
    """The ascent tables of a real OpenRocket design's first simulation, with the body's pitch."""
    from driftsheet.model.databranch import ascent_data
    src = real_source(name)
    return ascent_data(src.table, src.conditions.length_m)


def test_a_stable_fast_burner_weathercocks_upwind_and_further_in_a_stronger_wind():
    """A west wind (from 270°) puts apogee west of the pad, and a stronger one further west:
    as OpenRocket's own flight of this design (2 m/s from the east) puts its apogee 33 m east
    of the pad, upwind."""
    data = real_design()
    speeds = np.array([0.0, 2.0, 5.0, 8.0])

    def winds(z, _t):   # one pass a wind speed, from the west
        return speeds.copy(), np.zeros_like(z)

    ap = fly(data, Rod(1.0), ISA, winds, passes=speeds.size)
    assert ap.east_m[0] == pytest.approx(0.0, abs=1.0)
    assert np.all(ap.east_m[1:] < -10.0)             # west of the pad
    assert np.all(np.diff(ap.east_m) < 0)            # further west in a stronger wind
    assert np.all(np.abs(ap.north_m) < 1e-6)
    assert np.all(np.diff(ap.altitude_m) < 0)        # the turn upwind costs height


def test_passes_fly_independently_and_the_steps_are_fine_enough():
    """A pass in a batch lands where it lands alone (exactly along the airspeed; flying the
    pitch, the batch's steps follow its fastest pass, so to the integration's accuracy); halving
    every step moves apogee by under 0.01 %."""
    import driftsheet.model.ascent as A
    data = real_design()
    speeds = np.array([3.0, 5.0])
    for d, rel in ((dataclasses.replace(data, pitch=None), 1e-12), (data, 1e-5)):
        alone = fly(d, Rod(1.0), ISA, constant_wind(5.0, 270.0))
        both = fly(d, Rod(1.0), ISA, lambda z, _t: (speeds.copy(), np.zeros_like(z)), passes=2)
        assert both.altitude_m[1] == pytest.approx(alone.altitude_m[0], rel=rel)
        assert both.east_m[1] == pytest.approx(alone.east_m[0], rel=10 * rel)
        saved = A.DT_ROD_S, A.DT_BURN_S, A.DT_COAST_S, A.PITCH_STEP
        try:
            A.DT_ROD_S, A.DT_BURN_S, A.DT_COAST_S, A.PITCH_STEP = (x / 2 for x in saved)
            fine = fly(d, Rod(1.0), ISA, constant_wind(5.0, 270.0))
        finally:
            A.DT_ROD_S, A.DT_BURN_S, A.DT_COAST_S, A.PITCH_STEP = saved
        assert fine.altitude_m[0] == pytest.approx(alone.altitude_m[0], rel=1e-4)
        assert fine.east_m[0] == pytest.approx(alone.east_m[0], rel=1e-3)


def test_the_speed_of_sound_is_the_book_atmosphere_s():
    a = ISA.sound_speed(np.array([0.0, 1000.0]))
    assert a == pytest.approx(np.sqrt(1.4 * 287.05 * np.array([288.15, 281.65])))


def test_passes_off_their_own_rods_fly_as_each_alone():
    """Each pass off its own rod (they leave them at different steps): as that rod alone, to the
    integration's accuracy (the batch's fine steps on the rod cover its slowest rod)."""
    data = real_design()
    rods = [Rod(1.0), Rod(2.5, 10.0, 270.0), Rod(1.5, 5.0, 90.0)]
    wind = constant_wind(4.0, 270.0)
    both = fly(data, rods, ISA, wind, passes=3)
    for i, r in enumerate(rods):
        alone = fly(data, r, ISA, wind)
        assert both.altitude_m[i] == pytest.approx(alone.altitude_m[0], rel=1e-5)
        assert both.east_m[i] == pytest.approx(alone.east_m[0], rel=1e-3, abs=1e-3)
        assert both.rod_exit_ms[i] == pytest.approx(alone.rod_exit_ms[0], rel=1e-5)
    assert both.east_m[1] < both.east_m[0] < both.east_m[2]   # leaning west, upright, leaning east (in a westerly)


def test_the_flight_follows_openrocket_s_recorded_track():
    """Flown in its simulation's own conditions (its recorded wind, rod, ISA air), the body's
    pitch dynamics put the rocket where OpenRocket's six degrees of freedom put it, row by row:
    height within 1 %, and east of the pad (into its easterly wind: the rocket weathercocks)
    within 2 m of OpenRocket's at every moment. The instant turn (zero angle of attack) puts it
    twice as far upwind."""
    from driftsheet.commands.import_design import design_root
    from driftsheet.model.ascent_check import ISA as OR_ISA, recorded_wind
    from driftsheet.model.databranch import ascent_data, branch_rows
    src = real_source()
    t = src.table
    types, rows, _ev = branch_rows(next(design_root(DESIGNS / "RocketSerializer--rocket_with_elliptical_fins.ork")
                                        .iter("simulation")))
    col = {k: i for i, k in enumerate(types)}
    apogee = t.time_s[-1]
    ours = {}
    for pitch in (True, False):
        ap = fly(ascent_data(t, src.conditions.length_m, pitch), Rod(1.0), Atmosphere(site_m=0.0, **OR_ISA),
                 recorded_wind(src), keep_track=True)
        ours[pitch] = ap.track
    rows = rows[(rows[:, col["Time"]] > 0.3) & (rows[:, col["Time"]] < apogee)]
    when, height, east = rows[:, col["Time"]], rows[:, col["Altitude"]], rows[:, col["Position East of launch"]]
    track = ours[True]
    np.testing.assert_allclose(np.interp(when, track["t"], track["z"]), height, rtol=0.01, atol=0.3)
    np.testing.assert_allclose(np.interp(when, track["t"], track["e"]), east, atol=2.0)
    instant = np.interp(when[-1], ours[False]["t"], ours[False]["e"])
    assert instant > 2 * east[-1]


def test_a_body_that_cannot_turn_drifts_downwind_and_one_that_turns_at_once_flies_the_instant_turn():
    """The normal force pushes the rocket the way the air crosses it: a body too heavy to turn
    (its moment of inertia 10^4 times) is carried downwind; as its moment of inertia falls the
    apogee moves upwind toward the instant turn's, monotonically."""
    data = real_design("openrocket--A_simple_model_rocket.ork")
    wind = constant_wind(5.0, 270.0)                     # from the west: upwind is west, east < 0
    instant = fly(dataclasses.replace(data, pitch=None), Rod(1.0), ISA, wind).east_m[0]
    east = []
    for scale in (1e4, 1.0, 0.1, 0.01):
        pitch = dataclasses.replace(data.pitch, inertia_kgm2=data.pitch.inertia_kgm2 * scale)
        east.append(fly(dataclasses.replace(data, pitch=pitch), Rod(1.0), ISA, wind).east_m[0])
    assert east[0] > 1.0 and instant < -1.0              # downwind, and the instant turn's upwind
    assert np.all(np.diff(east) < 0) and east[-1] > instant
    assert east[-1] - instant < 0.3 * (east[1] - instant)


def test_a_wind_from_any_bearing_puts_apogee_toward_that_bearing_alike():
    """The model has no preferred direction: winds of one speed from four bearings (one batch)
    put apogee at the same distance toward each bearing the wind comes from."""
    data = real_design()
    bearings = np.array([0.0, 90.0, 200.0, 315.0])
    th = np.radians(bearings)

    def winds(z, _t):
        return -5.0 * np.sin(th), -5.0 * np.cos(th)

    ap = fly(data, Rod(1.0), ISA, winds, passes=4)
    np.testing.assert_allclose(ap.bearing_deg, bearings, atol=1e-6)
    np.testing.assert_allclose(ap.offset_m, ap.offset_m[0], rtol=1e-9)
    np.testing.assert_allclose(ap.altitude_m, ap.altitude_m[0], rtol=1e-9)
