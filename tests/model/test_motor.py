"""The RASP .eng reader on real motor files, and a motor's ascent against Tsiolkovsky's law."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from driftsheet.errors import InputError
from driftsheet.model.ascent import Atmosphere, Rod, fly
from driftsheet.model.motor import motor_ascent, read_eng

MOTORS = Path(__file__).resolve().parents[1] / "data" / "motors"
G = 9.80665


def nar_class(impulse_ns: float) -> str:
    """The NAR/CAR impulse class: A is 1.26-2.5 N s, each letter doubles."""
    return chr(ord("A") + max(0, math.ceil(math.log2(impulse_ns / 2.5))))


@pytest.mark.parametrize("name, letter, avg_n", [("AeroTech_K400C.eng", "K", 400), ("Cesaroni_M1670.eng", "M", 1670)])
def test_real_motor_files_are_read_with_their_impulse_class_and_average_thrust(name, letter, avg_n):
    m = read_eng((MOTORS / name).read_text())
    assert m.name.startswith(letter)
    assert nar_class(m.total_impulse_ns) == letter
    assert m.time_s[0] == 0 and m.thrust_n[0] == 0 and m.thrust_n[-1] == 0
    # the designation's number is the average thrust, within the rounding makers use
    burn = m.time_s[-1] - m.time_s[np.argmax(m.thrust_n > 0.05 * m.thrust_n.max()) - 1]
    assert m.total_impulse_ns / burn == pytest.approx(avg_n, rel=0.2)
    assert m.propellant_left(0.0) == pytest.approx(m.propellant_kg)
    assert m.propellant_left(m.time_s[-1]) == pytest.approx(0.0, abs=1e-12)


def test_bad_files_are_refused_by_line():
    with pytest.raises(InputError, match="line 2"):
        read_eng("K1 54 300 P 0.5 1.0 X\n0.1 -3\n0.5 0\n")
    with pytest.raises(InputError, match="line 1.*RASP header"):
        read_eng("K1 54 300\n0.1 3\n")
    with pytest.raises(InputError, match="line 4: has time 0.2 s after 0.5 s"):
        read_eng("; c\nK1 54 300 P 0.5 1.0 X\n0.5 30\n0.2 0\n")
    two = read_eng("A1 18 70 3 0.01 0.02 X\n0.1 5\n0.5 0\nB2 18 70 3 0.01 0.02 X\n0.1 5\n0.5 0\n")
    assert two.name == "A1" and two.others == ("B2",)


def test_a_real_curve_that_ends_above_0_n_burns_out_at_its_last_point_as_openrocket_reads_it():
    """AeroTech_L2775ST-PS.eng (from its TMT certification document, as the motor databases publish
    it) ends at 14.4 N at 1.189 s: OpenRocket and RocketPy read it, the thrust stopping there, and
    so does driftsheet, saying so; its impulse is the L class its name gives."""
    m = read_eng((MOTORS / "AeroTech_L2775ST-PS.eng").read_text())
    assert m.name == "L2775ST" and nar_class(m.total_impulse_ns) == "L"
    assert m.burn_s == pytest.approx(1.18944) and m.thrust_n[-1] == pytest.approx(14.35612)
    assert m.cut_off_words() == ("its curve ends at 14.4 N at 1.189 s, not at 0 N: the thrust is taken to stop "
                                 "there, as OpenRocket and RocketPy read it")
    assert read_eng((MOTORS / "AeroTech_K400C.eng").read_text()).cut_off_words() == ""
    data = motor_ascent(m, 5.0, 0.5, 0.0045)
    assert data.burn_end_s == pytest.approx(1.18944)


def test_two_points_at_one_time_are_a_step_in_the_thrust():
    """A curve may start with two points at 0 s (0 N, then its first thrust) or repeat a time where
    the thrust jumps, as OpenRocket finds "not uncommon" in the databases' files: a step there,
    its impulse unchanged; a time that goes back is refused by line."""
    step = read_eng("H1 29 100 P 0.1 0.2 X\n0 0\n0 100\n1 100\n1 0\n")
    assert step.total_impulse_ns == pytest.approx(100.0) and step.burn_s == 1.0
    assert step.propellant_left(0.5) == pytest.approx(0.05)
    flat = Atmosphere(1.225, 1e9, 0.0, 287.04, G)
    ap = fly(motor_ascent(step, 1.0, 0.0, 0.001), Rod(1.0), flat)
    smooth = read_eng("H1 29 100 P 0.1 0.2 X\n1e-9 100\n1 100\n1.000000001 0\n")
    assert ap.altitude_m[0] == pytest.approx(fly(motor_ascent(smooth, 1.0, 0.0, 0.001), Rod(1.0), flat).altitude_m[0],
                                             rel=1e-6)


def test_a_constant_thrust_motor_climbs_as_tsiolkovsky_says():
    """Constant thrust T, propellant burning at a constant rate: v_b = c ln(m0/m1) - g t_b,
    z_b = c [(1 - k t_b) ln(1 - k t_b) / k + t_b] - g t_b²/2 (c = T/mdot, k = mdot/m0), no drag."""
    T, tb, prop, dry = 300.0, 2.0, 0.4, 2.0
    m = read_eng(f"X300 38 300 P {prop} {prop + 0.3} test\n0.0001 {T}\n{tb} {T}\n{tb + 1e-6} 0\n")
    data = motor_ascent(m, dry, 0.0, 0.01)
    m0 = dry + prop
    mdot = prop / tb
    c, k = T / mdot, mdot / m0
    v_b = c * math.log(m0 / dry) - G * tb
    z_b = c * ((1 - k * tb) * math.log(1 - k * tb) / k + tb) - 0.5 * G * tb ** 2
    flat = Atmosphere(1.225, 1e9, 0.0, 287.04, G)
    ap = fly(data, Rod(1.0), flat)
    assert ap.altitude_m[0] == pytest.approx(z_b + v_b ** 2 / (2 * G), rel=1e-3)
