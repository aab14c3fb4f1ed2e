"""The ascent flown in an OpenRocket simulation's own conditions, beside that simulation's stored
apogee (docs/MODEL.md "The ascent against OpenRocket").

The conditions are the simulation's: the wind it recorded (its Wind velocity against time, which
holds OpenRocket's turbulence, from its Wind direction or its average's bearing), or its average
wind where the branch records none; its rod's length, angle and direction, its launch altitude, and the
International Standard Atmosphere its "isa" model flies (288.15 K and 1.225 kg/m³ at sea level,
6.5 K/km, R = 287.05 J/(kg K)), not the book's. The acceptance: apogee height within 5 % of
OpenRocket's, and its position within 20 % of OpenRocket's offset from the pad or 50 m, whichever
is larger. A simulation whose chute opens before apogee, or that runs extensions (air brakes,
roll control), did not fly a free ascent to its apogee: it is shown and not judged.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .ascent import DYNAMIC, Atmosphere, Rod, Winds, constant_wind, fly
from .ascent_source import AscentSource
from .databranch import ascent_data

#: OpenRocket's "isa" atmosphere: the ICAO standard (sea level 288.15 K, 1.225 kg/m³, 6.5 K/km).
ISA = dict(rho0=1.225, temp0_k=288.15, lapse_k_per_m=0.0065, gas_constant=287.05, gravity=9.80665)
#: OpenRocket writes its Wind direction column to 3 decimals (rad): within that of the average's, it is the average's.
WIND_DIGITS_RAD = 0.0006
#: A rocket rolling faster than this (rad/s) in its simulation is said to: driftsheet flies no roll.
ROLL_NOTE_RAD_S = 0.5
ALT_TOL = 0.05       # of OpenRocket's apogee height
POS_TOL = 0.20       # of OpenRocket's offset from the pad
POS_FLOOR_M = 50.0   # or this, whichever is larger


@dataclass(frozen=True)
class Comparison:
    """driftsheet's apogee (m above the site, east and north of the pad) in a simulation's own
    conditions beside the simulation's; distances in m."""

    source: str
    altitude_m: float
    east_m: float
    north_m: float
    or_altitude_m: float
    or_east_m: float | None
    or_north_m: float | None
    or_offset_m: float
    conditions: str
    not_judged: str = ""     # why the simulation's apogee is not a free ascent's ("" where it is)
    note: str = ""           # what the simulation flew that driftsheet does not (it rolls)

    @property
    def offset_m(self) -> float:
        return math.hypot(self.east_m, self.north_m)

    @property
    def altitude_diff(self) -> float:
        """(ours - OpenRocket's) / OpenRocket's apogee height."""
        return self.altitude_m / self.or_altitude_m - 1.0

    @property
    def position_miss_m(self) -> float:
        """How far our apogee lies from OpenRocket's (m); where the file gives no east and north
        (before OpenRocket 1.x's East/North columns), the difference of the offsets."""
        if self.or_east_m is None or self.or_north_m is None:
            return abs(self.offset_m - self.or_offset_m)
        return math.hypot(self.east_m - self.or_east_m, self.north_m - self.or_north_m)

    @property
    def allowed_m(self) -> float:
        return max(POS_TOL * self.or_offset_m, POS_FLOOR_M)

    @property
    def altitude_ok(self) -> bool:
        return abs(self.altitude_diff) <= ALT_TOL

    @property
    def position_ok(self) -> bool:
        return self.position_miss_m <= self.allowed_m

    @property
    def verdict(self) -> str:
        if self.not_judged:
            return "not judged"
        return "within" if self.altitude_ok and self.position_ok else "outside"

    def to_dict(self) -> dict:
        return dict(source=self.source, conditions=self.conditions, altitude_m=self.altitude_m, east_m=self.east_m,
                    north_m=self.north_m, offset_m=self.offset_m,
                    openrocket=dict(altitude_m=self.or_altitude_m, east_m=self.or_east_m, north_m=self.or_north_m,
                                    offset_m=self.or_offset_m),
                    altitude_diff_pct=100 * self.altitude_diff, position_miss_m=self.position_miss_m,
                    position_allowed_m=self.allowed_m, altitude_ok=self.altitude_ok, position_ok=self.position_ok,
                    verdict=self.verdict, not_judged=self.not_judged or None, note=self.note or None)


def not_free(source: AscentSource) -> str:
    """Why a simulation's apogee is not that of a free ascent, or ""."""
    table, c = source.simulation()
    apogee = next((t for k, t in table.events if k == "apogee"), math.inf)
    early = [t for k, t in table.events if k == "recoverydevicedeployment" and t < apogee - 1e-3]
    if early:
        return f"a recovery device opens at {early[0]:.2f} s, before apogee at {apogee:.2f} s"
    if c.extensions:
        return f"it runs {c.extensions} simulation extension(s) (air brakes, roll control)"
    if c.wind_model != "average":
        return f"it flies OpenRocket's {c.wind_model} wind, not a constant one"
    return ""


def recorded_wind(source: AscentSource) -> Winds | None:
    """The wind the simulation recorded against time (its Wind velocity, toward its Wind
    direction's or its average's bearing: OpenRocket's turbulence varies the speed), or None."""
    t, c = source.simulation()
    speed = t.column("wind_ms")
    if speed is None or np.count_nonzero(np.isfinite(speed)) < 2:
        return None
    ok = np.isfinite(speed)
    times, speed = t.time_s[ok], speed[ok]
    average = math.radians(c.wind_from_deg)
    frm = t.column("wind_from_rad")
    if frm is None or np.nanmax(np.abs((frm - average + math.pi) % (2 * math.pi) - math.pi)) <= WIND_DIGITS_RAD:
        frm = np.full(times.size, average)     # its average's bearing, which the column gives to 3 decimals
    else:
        frm = np.interp(times, t.time_s[np.isfinite(frm)], frm[np.isfinite(frm)])
    east, north = -speed * np.sin(frm), -speed * np.cos(frm)     # the air moves toward the bearing + 180°

    def winds(z, now):
        return np.full_like(z, np.interp(now, times, east)), np.full_like(z, np.interp(now, times, north))
    return winds


def as_simulated(source: AscentSource, weathercock: str = DYNAMIC) -> Comparison:
    """The ascent of ``source`` (a simulation's tables) in that simulation's own conditions."""
    table, c = source.simulation()
    atm = Atmosphere(site_m=c.launch_alt_m, **ISA)
    wind = recorded_wind(source)
    data = ascent_data(table, c.length_m, weathercock == DYNAMIC, c.rod_angle_deg)
    ap = fly(data, Rod(c.rod_length_m, c.rod_angle_deg, c.rod_direction_deg), atm,
             wind or constant_wind(c.wind_ms, c.wind_from_deg))
    offset = (math.hypot(c.east_m, c.north_m) if c.east_m is not None and c.north_m is not None else c.lateral_m)
    words = (f"{'its recorded wind, averaging ' if wind else ''}{c.wind_ms:g} m/s from {c.wind_from_deg:03.0f}°, "
             f"a {c.rod_length_m:g} m rod at {c.rod_angle_deg:g}° toward {c.rod_direction_deg:03.0f}°, "
             f"site {c.launch_alt_m:g} m, ISA, {weathercock} weathercocking")
    return Comparison(table.source, float(ap.altitude_m[0]), float(ap.east_m[0]), float(ap.north_m[0]),
                      c.apogee_m, c.east_m, c.north_m, offset or 0.0, words, not_free(source), roll_note(source))


def fastest_roll(source: AscentSource) -> float:
    """The simulation's fastest roll rate before apogee (rad/s; 0 where its branch records none)."""
    roll = source.simulation()[0].column("roll_rate")
    return float(np.nanmax(np.abs(roll))) if roll is not None else 0.0


def rolls_words(rate: float) -> str:
    return f"rolls at up to {rate:.1f} rad/s, and driftsheet flies no roll"


def roll_note(source: AscentSource) -> str:
    """What the simulation's roll is, where it rolls faster than ROLL_NOTE_RAD_S, or ""."""
    fastest = fastest_roll(source)
    return f"it {rolls_words(fastest)}" if fastest > ROLL_NOTE_RAD_S else ""


#: An apogee this far (m) from the pad or more has a bearing worth giving against its wind's.
OFF_LINE_MIN_M = 10.0


def roll_warning(source: AscentSource) -> str:
    """Where the simulation's rocket rolls (canted fins): that it does, that driftsheet's ascent
    flies no roll, and how far off its wind's line OpenRocket's rolling flight put its apogee
    (driftsheet's lies on the line, as RocketPy's rolling flights do: docs/MODEL.md "The ascent");
    "" where it does not roll."""
    fastest = fastest_roll(source)
    if fastest <= ROLL_NOTE_RAD_S:
        return ""
    table, c = source.simulation()
    words = f"the rocket of {table.source} {rolls_words(fastest)}"
    if c.east_m is None or c.north_m is None or c.wind_ms <= 0:
        return words
    offset = math.hypot(c.east_m, c.north_m)
    if offset < OFF_LINE_MIN_M:
        return words
    off = (math.degrees(math.atan2(c.east_m, c.north_m)) - c.wind_from_deg + 180.0) % 360.0 - 180.0
    return (f"{words}: OpenRocket's rolling flight put its apogee {abs(off):.0f}° off its wind's line "
            f"({offset * abs(math.sin(math.radians(off))):.0f} m across a {offset:.0f} m offset), where the ascent's "
            f'lies on it (as RocketPy\'s rolling flights do; docs/MODEL.md "The ascent")')
