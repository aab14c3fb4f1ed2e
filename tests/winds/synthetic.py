"""Open-Meteo answers made from a known synthetic atmosphere, shaped exactly as the forecast
and ensemble APIs document them, so that every row driftsheet writes can be checked against
the numbers that made it. Also a sounding and a CSV table of the same kind.

    python tests/winds/synthetic.py forecast 'latitude=53&longitude=-1&hourly=...'

prints the answer to such a query (what the loopback server in the tests serves).
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import sys
import urllib.parse

G, R, T0, LAPSE, P0 = 9.80665, 287.04, 288.15, 0.0065, 1013.25
#: Levels this synthetic model does not serve (they come back as nulls), as some real ones.
NOT_SERVED = {375, 325, 275}
GRID = (53.0123, -0.9877)     # the grid point the "model" answers for
ELEVATION = 120.0             # m, the model grid cell's own mean height (the answer to elevation=nan)
DEM_ELEVATION = 95.0          # m, the 90 m elevation model's height at the point (no elevation asked for)


def elevation_of(query: dict) -> float:
    """The elevation Open-Meteo answers with (and downscales the surface values to): the one
    asked for, the grid cell's own with ``elevation=nan``, else its digital elevation model's."""
    asked = query.get("elevation")
    if asked is None:
        return DEM_ELEVATION
    return ELEVATION if asked.lower() == "nan" else float(asked)


def height_m(p_hpa: float) -> float:
    """Geopotential height (m AMSL) of pressure ``p_hpa`` in a constant-lapse atmosphere."""
    return T0 / LAPSE * (1.0 - (p_hpa / P0) ** (R * LAPSE / G))


def wind(z_m: float, hour: int = 0, member: int = 0, calm_hours=()) -> tuple[float, float]:
    """(speed kt, direction FROM deg) at ``z_m`` m AMSL: stronger and veering with height, an
    hour-to-hour swing, calm hours much lighter, and a member's own offsets."""
    speed = 6.0 + 35.0 * z_m / 10_000.0 + 4.0 * math.sin(hour / 3.0)
    if hour in calm_hours:
        speed *= 0.2
    direction = (230.0 + 45.0 * z_m / 10_000.0 + 5.0 * hour) % 360.0
    if member:
        rng = _member_offsets(member)
        speed = max(0.0, speed * (1.0 + rng[0]))
        direction = (direction + rng[1]) % 360.0
    return round(speed, 3), round(direction, 3)


def _member_offsets(member: int) -> tuple[float, float]:
    # a fixed, irregular spread: about 15 % in speed and 12 degrees in direction
    a = math.sin(12.9898 * member) * 43758.5453
    b = math.sin(78.233 * member) * 12345.6789
    return 0.3 * (a - math.floor(a) - 0.5), 24.0 * (b - math.floor(b) - 0.5)


def hours_of(query: dict) -> list[_dt.datetime]:
    fmt = "%Y-%m-%dT%H:%M"
    start = _dt.datetime.strptime(query["start_hour"], fmt)
    end = _dt.datetime.strptime(query["end_hour"], fmt)
    out = []
    while start <= end:
        out.append(start)
        start += _dt.timedelta(hours=1)
    return out


def answer(kind: str, query: dict, members: int = 0, calm_hours=(), same_members: bool = False,
           base_hour: _dt.datetime | None = None) -> dict:
    """The JSON an Open-Meteo API gives for ``query`` (parameter -> value)."""
    times = hours_of(query)
    base = base_hour or times[0]
    names = query["hourly"].split(",")
    hourly: dict = {"time": [t.strftime("%Y-%m-%dT%H:%M") for t in times]}
    units: dict = {"time": "iso8601"}
    suffixes = [""] + ([f"_member{m:02d}" for m in range(1, members)] if kind == "ensemble" else [])
    for name in names:
        for m, sfx in enumerate(suffixes):
            values = []
            for t in times:
                h = int((t - base).total_seconds() // 3600)
                values.append(value(name, h, 0 if same_members else m, calm_hours, elevation_of(query)))
            hourly[name + sfx] = values
        units[name] = unit(name)
    return {"latitude": GRID[0], "longitude": GRID[1], "generationtime_ms": 1.234, "utc_offset_seconds": 0,
            "timezone": "GMT", "timezone_abbreviation": "GMT", "elevation": elevation_of(query), "hourly_units": units,
            "hourly": hourly}


def value(name: str, hour: int, member: int, calm_hours=(), elevation: float = ELEVATION):
    if name.endswith("hPa"):
        kind, p = name.rsplit("_", 1)
        p = int(p[:-3])
        if p in NOT_SERVED:
            return None
        z = height_m(p)
        speed, direction = wind(z, hour, member, calm_hours)
        return {"wind_speed": speed, "wind_direction": direction, "geopotential_height": round(z, 1)}[kind]
    if name in ("wind_speed_10m", "wind_direction_10m"):   # downscaled to the elevation answered for
        speed, direction = wind(elevation + 10.0, hour, member, calm_hours)
        return speed if name == "wind_speed_10m" else direction
    if name == "temperature_2m":    # downscaled with the lapse rate from the grid cell's ground
        return round(9.5 - 1000 * LAPSE * (elevation - ELEVATION) / 1000, 2)
    return {"pressure_msl": 1021.3, "surface_pressure": 1007.1}.get(name)


def unit(name: str) -> str:
    if name.startswith("wind_speed"):
        return "kn"
    if name.startswith("wind_direction"):
        return "°"
    if name.startswith("geopotential_height"):
        return "m"
    return {"pressure_msl": "hPa", "surface_pressure": "hPa", "temperature_2m": "°C"}.get(name, "")


SOUNDING = """<HTML>
<TITLE>University of Wyoming - Radiosonde Data</TITLE>
<BODY BGCOLOR="white">
<H2>03354 Nottingham Watnall Observations at 12Z 14 Dec 2026</H2>
<PRE>
-----------------------------------------------------------------------------
   PRES   HGHT   TEMP   DWPT   RELH   MIXR   DRCT   SKNT   THTA   THTE   THTV
    hPa     m      C      C      %    g/kg    deg   knot     K      K      K 
-----------------------------------------------------------------------------
 1000.0    114
 1003.0     59    8.2    6.1     87   5.97    200      9  280.9  297.8  281.9
  950.0    503    5.6    3.9     89   5.32    215     21  282.7  297.9  283.6
  925.0    718    4.4    2.1     85   4.76    220     25  283.6  297.3  284.4
  900.0    938    3.0    1.2     88   4.55
  850.0   1393    0.2   -1.4     89   3.90    235     31  285.4  297.0  286.1
  700.0   2876   -8.9  -14.9     62   1.80    250     38  291.0  296.8  291.3
  500.0   5430  -25.3  -35.3     39   0.40    265     52  300.9  302.4  301.0
  300.0   8940  -49.9  -59.9     30   0.05    270     78  313.0  313.2  313.0
</PRE><H3>Station information and sounding indices</H3><PRE>
                         Station identifier: EGNX
                             Station number: 03354
                           Observation time: 261214/1200
                           Station latitude: 53.00
                          Station longitude: -1.25
                          Station elevation: 117.0
</PRE>
</BODY></HTML>
"""
#: The levels of SOUNDING that have a height, a direction and a speed.
SOUNDING_LEVELS = [(59, 200, 9), (503, 215, 21), (718, 220, 25), (1393, 235, 31), (2876, 250, 38), (5430, 265, 52),
                   (8940, 270, 78)]

CSV_TABLE = """height_ft,direction_deg,speed_kt
0,180,6
1000,190,9
2000,200,12
5000,215,18
10000,230,26
18000,245,40
24000,250,47
"""


def main() -> None:
    kind, query = sys.argv[1], dict(urllib.parse.parse_qsl(sys.argv[2]))
    print(json.dumps(answer(kind, query, members=51 if kind == "ensemble" else 0)))


if __name__ == "__main__":
    main()
