"""A run's ascent: with ``ascent`` = yes, apogee and its offset flown in the book's winds from the
Ascent sheet's tables replace the typed ones; the apogee point, flown or typed, as the results
give it (docs/MODEL.md "The ascent in the Monte-Carlo passes")."""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError
from ..units import FT
from .ascent import AOA_FITTED_DEG, Apogee, AscentData, AscentError, Atmosphere, Rod
from .ascent_response import book_ascent
from .ascent_check import roll_warning
from .ascent_source import SIMULATION, AscentSource, ascent_data, atmosphere_of, rod_of
from .inputs import Inputs
from .wind import WindProfile

FLOWN, TYPED = "flown", "typed"


@dataclass(frozen=True)
class ApogeePoint:
    """Where the descent starts: apogee's height (ft above the site), its offset from the pad (m)
    and its bearing (° true), and whether it was ``flown`` (the ascent) or ``typed``. Flown, it
    also names its tables, the rod and what the book had typed."""

    altitude_ft: float
    offset_m: float
    bearing_deg: float
    how: str = TYPED
    tables: str = ""
    rod: str = ""
    typed: tuple[float, float, float] | None = None   # (apogee ft, offset m, bearing °) as the book has them
    time_s: float | None = None
    rod_exit_ms: float | None = None
    rod_exit_aoa_deg: float | None = None   # the angle of attack leaving the rod (the cross wind over the speed)

    @property
    def flown(self) -> bool:
        return self.how == FLOWN

    def describe(self) -> str:
        """The apogee point in words, saying how it came."""
        where = (f"{self.altitude_ft:,.0f} ft above the site, {self.offset_m:,.0f} m from the pad at "
                 f"{self.bearing_deg:03.0f}°")
        t = self.typed
        if not self.flown or t is None:   # a flown point has what the book typed
            return f"{where}, as typed"
        return (f"{where}, flown in these winds from {self.tables} ({self.rod}; the book's typed {t[0]:,.0f} ft, "
                f"{t[1]:,.0f} m at {t[2]:03.0f}° not used)")

    def to_dict(self) -> dict:
        out = dict(altitude_ft=self.altitude_ft, altitude_m=self.altitude_ft * FT, offset_m=self.offset_m,
                   bearing_deg=self.bearing_deg, how=self.how)
        if self.flown and self.typed is not None:
            out.update(tables=self.tables, rod=self.rod, time_s=self.time_s, rod_exit_ms=self.rod_exit_ms,
                       rod_exit_aoa_deg=self.rod_exit_aoa_deg,
                       typed=dict(zip(("altitude_ft", "offset_m", "bearing_deg"), self.typed)))
        return out


def typed_point(inp: Inputs) -> ApogeePoint:
    return ApogeePoint(inp.apogee_ft, inp.apogee_offset_m, inp.apogee_offset_bearing_deg)


@dataclass(frozen=True)
class BookAscent:
    """What a run's ascent flies: its tables, rod and atmosphere, and the mean pass's apogee."""

    source: AscentSource
    data: AscentData
    rod: Rod
    atmosphere: Atmosphere
    apogee: Apogee


def rod_words(rod: Rod) -> str:
    return (f"a {rod.length_m:g} m rod, vertical" if rod.tilt_deg == 0 else
            f"a {rod.length_m:g} m rod tilted {rod.tilt_deg:g}° toward {rod.bearing_deg:03.0f}°")


def fly_book(inp: Inputs, source: AscentSource | None, wind: WindProfile) -> tuple[Inputs, BookAscent, ApogeePoint]:
    """The inputs the descent flies with the ascent on (apogee and offset flown, a motor-ejection
    main kept at apogee), what the ascent flew, and the apogee point."""
    if source is None:
        raise InputError("ascent", "is yes, but the book has no Ascent sheet",
                         "no, or the ascent's tables first: driftsheet import DESIGN.ork BOOK (a simulation with its "
                         "data) or driftsheet import MOTOR.eng BOOK")
    data = ascent_data(source, inp)
    rod, atm = rod_of(inp), atmosphere_of(inp)
    try:
        ap = book_ascent(data, rod, atm, wind, inp.launch_alt_ft)
    except AscentError as e:
        raise InputError("ascent", f"is yes, but the ascent of {source.describe()} cannot be flown: {e}",
                         "tables of a rocket that lifts off and reaches apogee (check mass_kg and the Ascent sheet)"
                         ) from None
    z_ft = float(ap.altitude_m[0]) / FT
    east, north = float(ap.east_m[0]), float(ap.north_m[0])
    offset, bearing = math.hypot(east, north), math.degrees(math.atan2(east, north)) % 360.0

    changes = dict(apogee_ft=z_ft, apogee_offset_m=offset, apogee_offset_bearing_deg=bearing)
    if inp.motor_ejection:
        changes["main_ft"] = z_ft
    if inp.slice_ft > z_ft:
        raise InputError("slice_ft", f"is {inp.slice_ft:g} ft, more than the flown apogee ({z_ft:,.0f} ft)",
                         f"a slice thinner than {z_ft:,.0f} ft")
    flown = inp.replace(**changes)
    point = ApogeePoint(z_ft, offset, bearing, FLOWN, source.describe(), rod_words(rod),
                        (inp.apogee_ft, inp.apogee_offset_m, inp.apogee_offset_bearing_deg), float(ap.time_s[0]),
                        float(ap.rod_exit_ms[0]), float(ap.rod_exit_aoa_deg[0]) if ap.rod_exit_aoa_deg is not None else None)
    return flown, BookAscent(source, data, rod, atm, ap), point


def ascent_warnings(ascent: BookAscent) -> list[str]:
    """What a run flying ``ascent`` must say of it: where the mean pass leaves the rod at an angle
    of attack above AOA_FITTED_DEG (a cross wind too strong for its speed there), that its apogee
    is the model's extrapolation; where the simulation's rocket rolls, that the ascent flies no
    roll (:func:`ascent_check.roll_warning`)."""
    out = []
    ap = ascent.apogee
    if ap.rod_exit_aoa_deg is not None and float(ap.rod_exit_aoa_deg[0]) > AOA_FITTED_DEG:
        out.append(f"The ascent: the rocket comes off the rod at {float(ap.rod_exit_ms[0]):.1f} m/s "
                   f"({rod_words(ascent.rod)}) in a cross wind that gives it {float(ap.rod_exit_aoa_deg[0]):.0f}° of angle of "
                   f"attack, more than the {AOA_FITTED_DEG:g}° up to which its normal force is taken as linear "
                   f"(the fins stall beyond): its turn into the wind, and the apogee flown, are the model's "
                   f'extrapolation there (docs/MODEL.md "The ascent"); a rocket faster off the rod (a longer rod, '
                   f"more thrust) leaves it at a smaller angle")
    if ascent.source.kind == SIMULATION:
        rolls = roll_warning(ascent.source)
        if rolls:
            out.append(f"The ascent: {rolls}")
    return out
