"""The ascent against RocketPy's own point-mass flight (issue 41): an optional test extra
(`pip install -e '.[rocketpy]'`), never a runtime dependency; skipped where RocketPy is not
installed. RocketPy's 3-DOF mode with a large weathercock coefficient turns the body into the
relative wind at once, which is driftsheet's zero angle of attack; the same real motor file, the
same mass, Cd and rail, each program's own standard atmosphere and integrator."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

rp = pytest.importorskip("rocketpy")

from driftsheet.model.ascent import Atmosphere, Rod, constant_wind, fly   # noqa: E402
from driftsheet.model.ascent_check import ISA                             # noqa: E402
from driftsheet.model.motor import motor_ascent, read_eng                 # noqa: E402

MOTOR = Path(__file__).resolve().parents[1] / "data" / "motors" / "AeroTech_K400C.eng"
DRY, CD, RADIUS, RAIL = 2.0, 0.5, 0.033, 1.0


def rocketpy_apogee(wind_east_ms: float):
    """RocketPy's apogee (height, x east, y north, m) of the rocket in a wind blowing toward the east."""
    m = read_eng(MOTOR.read_text())
    env = rp.Environment(latitude=0, longitude=0, elevation=0)
    env.set_atmospheric_model(type="standard_atmosphere")
    if wind_east_ms:
        env.set_atmospheric_model(type="custom_atmosphere", wind_u=[(0, wind_east_ms), (30000, wind_east_ms)],
                                  wind_v=[(0, 0), (30000, 0)])
    motor = rp.PointMassMotor(thrust_source=str(MOTOR), dry_mass=m.total_kg - m.propellant_kg,
                              propellant_initial_mass=m.propellant_kg)
    rocket = rp.PointMassRocket(radius=RADIUS, mass=DRY - (m.total_kg - m.propellant_kg), center_of_mass_without_motor=0,
                                power_off_drag=CD, power_on_drag=CD, weathercock_coeff=1000.0)
    rocket.add_motor(motor, position=0)
    f = rp.Flight(rocket=rocket, environment=env, rail_length=RAIL, inclination=90, heading=0,
                  simulation_mode="3 DOF", terminate_on_apogee=True)
    return f.apogee, f.apogee_x, f.apogee_y


@pytest.mark.slow
@pytest.mark.parametrize("wind", [0.0, 8.0])
def test_the_ascent_lands_its_apogee_where_rocketpy_s_point_mass_does(wind):
    theirs = rocketpy_apogee(wind)
    m = read_eng(MOTOR.read_text())
    ap = fly(motor_ascent(m, DRY, CD, math.pi * RADIUS ** 2), Rod(RAIL), Atmosphere(**ISA),
             constant_wind(wind, 270.0))          # blowing toward the east: from the west
    assert ap.altitude_m[0] == pytest.approx(theirs[0], rel=0.01)
    assert math.hypot(ap.east_m[0] - theirs[1], ap.north_m[0] - theirs[2]) <= max(0.02 * math.hypot(*theirs[1:]), 2.0)
    if wind:
        assert ap.east_m[0] < -100 and theirs[1] < -100           # both upwind, west of the pad


#: A rocket RocketPy builds from its shape (Barrowman's CNa and CP for a von Karman nose and four
#: trapezoidal fins, tail-to-nose coordinates in m): the motor sits with its propellant's centre on
#: the dry rocket's CG, so that the CG does not move as it burns. RocketPy 1.13's default equations
#: give a CG that moves a lever arm of the wrong sign (RocketPy issue #1186, open): with the motor at
#: the tail its offsets are 5 to 12 % larger than with the sign put right.
NOSE_TIP, MOTOR_AT, DRY_CG = 1.5, 0.45, 0.6


def rocketpy_6dof(cant_deg: float = 0.0):
    """RocketPy's 6-DOF rocket of the K400C motor (its fins canted ``cant_deg``), and its motor
    file read by driftsheet."""
    m = read_eng(MOTOR.read_text())
    motor = rp.GenericMotor(thrust_source=str(MOTOR), burn_time=float(m.time_s[-1]), chamber_radius=0.027,
                            chamber_height=0.3, chamber_position=0.15, propellant_initial_mass=m.propellant_kg,
                            nozzle_radius=0.01, dry_mass=m.total_kg - m.propellant_kg, center_of_dry_mass_position=0.15,
                            dry_inertia=(0.01, 0.01, 0.0002))
    rocket = rp.Rocket(radius=RADIUS, mass=1.5, inertia=(0.25, 0.25, 0.002), power_off_drag=CD, power_on_drag=CD,
                       center_of_mass_without_motor=DRY_CG, coordinate_system_orientation="tail_to_nose")
    rocket.add_motor(motor, position=MOTOR_AT)
    rocket.add_nose(length=0.3, kind="vonKarman", position=NOSE_TIP)
    rocket.add_trapezoidal_fins(n=4, root_chord=0.12, tip_chord=0.06, span=0.08, position=0.13, cant_angle=cant_deg)
    return rocket, m


def pitch_of_rocketpy(rocket, burnt_s: float):
    """RocketPy's own CNa(M) and CP(M), CG and moment of inertia about the CG (its tensor is about
    the dry CG: moved by the parallel axes) as driftsheet's Pitch (m behind the nose tip), and the
    ratio of RocketPy's damping (each surface's CNa at its own distance from the CG) to the lumped one."""
    import numpy as np
    from driftsheet.model.ascent import Pitch, PitchTable
    t = np.linspace(0.0, burnt_s + 0.5, 120)
    shift = np.array([rocket.com_to_cdm_function(x) for x in t])
    cg = NOSE_TIP - np.array([rocket.center_of_mass(x) for x in t])
    inertia = np.array([rocket.get_inertia_tensor_at_time(x)[0][0] for x in t]) - \
        np.array([rocket.total_mass(x) for x in t]) * shift ** 2
    mach = np.linspace(0.0, 0.9, 10)
    cna = np.array([rocket.total_lift_coeff_der(x) for x in mach])
    cp = NOSE_TIP - np.array([rocket.cp_position(x) for x in mach])
    lumped = cna[0] * (cp[0] - cg[0]) ** 2
    # each surface's CP (its position less its own cpz, tail-to-nose) from the CG
    each = sum(s.clalpha(0.0) * (pos.z - s.cpz - rocket.center_of_mass(0.0)) ** 2
               for s, pos in rocket.aerodynamic_surfaces)
    return Pitch(t, cg, inertia, (PitchTable(0.0, mach, cna, cp),), "RocketPy's"), each / lumped, \
        np.array([rocket.total_mass(x) for x in t]), t


@pytest.mark.slow
def test_the_pitch_dynamics_land_apogee_where_rocketpy_s_six_degrees_of_freedom_do():
    """RocketPy's 6-DOF flight of a rocket it builds from its shape, in a 5 m/s wind from the west
    (its Earth's rotation switched off: driftsheet flies none), against driftsheet's pitch dynamics
    fed RocketPy's own CNa, CP, CG, inertia, mass, thrust and Cd: within 0.2 % in height and 1 % in
    position with RocketPy's damping (each surface at its own distance), within 5 % in position with
    driftsheet's lumped damping; the instant turn puts apogee more than twice as far upwind."""
    import dataclasses
    import numpy as np
    from driftsheet.model.ascent import AscentData
    rocket, m = rocketpy_6dof()
    env = rp.Environment(gravity=9.80665, latitude=0, longitude=0, elevation=0)
    env.set_atmospheric_model(type="custom_atmosphere", wind_u=[(0, 5.0), (30000, 5.0)], wind_v=[(0, 0), (30000, 0)])
    env.earth_rotation_vector = [0.0, 0.0, 0.0]
    f = rp.Flight(rocket=rocket, environment=env, rail_length=RAIL, inclination=90, heading=0,
                  terminate_on_apogee=True)
    pitch, damping, mass, t = pitch_of_rocketpy(rocket, float(m.time_s[-1]))
    assert 2.0 < damping < 3.5                       # the nose damps too, far ahead of the CG
    assert np.ptp(pitch.cg_m) < 0.01                 # the CG does not move (see MOTOR_AT)
    base = motor_ascent(m, float(mass[-1]), CD, math.pi * RADIUS ** 2)
    data = AscentData(base.time_s, base.thrust_n, np.interp(base.time_s, t, mass), base.drag, "RocketPy's",
                      base.events_s, dataclasses.replace(pitch, damping=damping))
    wind, atm = constant_wind(5.0, 270.0), Atmosphere(**ISA)
    ours = fly(data, Rod(RAIL), atm, wind)
    lumped = fly(dataclasses.replace(data, pitch=pitch), Rod(RAIL), atm, wind)
    instant = fly(dataclasses.replace(data, pitch=None), Rod(RAIL), atm, wind)
    assert f.apogee_x < -400 and abs(f.apogee_y) < 1e-6     # upwind, west of the pad
    assert ours.altitude_m[0] == pytest.approx(f.apogee, rel=0.002)
    assert math.hypot(ours.east_m[0] - f.apogee_x, ours.north_m[0] - f.apogee_y) < 0.01 * abs(f.apogee_x)
    assert lumped.east_m[0] == pytest.approx(f.apogee_x, rel=0.05)
    assert instant.east_m[0] < 2 * f.apogee_x


@pytest.mark.slow
def test_a_rolling_rocket_s_apogee_stays_on_its_wind_s_line_in_rocketpy_s_six_degrees_of_freedom():
    """Canted fins (0.2°) roll RocketPy's rocket at up to 7 rad/s, as fast as Simulation_scripting.ork
    rolls in OpenRocket, whose rolling flight puts that apogee 14° off its wind's line: RocketPy's
    puts it within 0.1° of the line and of its unrolling flight's apogee (docs/MODEL.md "The ascent",
    "No roll"): the cross-wind offset is OpenRocket's rolling flight's, not a rolling rocket's as such."""
    import numpy as np
    got = []
    for cant in (0.0, 0.2):
        rocket, _m = rocketpy_6dof(cant)
        env = rp.Environment(gravity=9.80665, latitude=0, longitude=0, elevation=0)
        env.set_atmospheric_model(type="custom_atmosphere", wind_u=[(0, 5.0), (30000, 5.0)], wind_v=[(0, 0), (30000, 0)])
        env.earth_rotation_vector = [0.0, 0.0, 0.0]
        f = rp.Flight(rocket=rocket, environment=env, rail_length=RAIL, inclination=90, heading=0,
                      terminate_on_apogee=True)
        roll = float(np.max(np.abs(np.array(f.w3.get_source())[:, 1])))
        got.append((f.apogee_x, f.apogee_y, roll))
    (x0, y0, roll0), (x, y, roll) = got
    assert roll0 < 0.01 and 5.0 < roll < 10.0           # rolling as fast as OpenRocket's rolling design
    assert x < -400 and abs(math.degrees(math.atan2(y, -x))) < 0.1      # upwind, on the wind's line
    assert x == pytest.approx(x0, rel=0.01)
