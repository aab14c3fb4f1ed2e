"""Local east/north metres around the pad <-> latitude/longitude, on the WGS84 ellipsoid.

East/north are taken as an azimuthal equidistant frame about the pad: a point is
``hypot(e, n)`` metres from the pad along the geodesic whose initial azimuth is
``atan2(e, n)``. pyproj's Geod (Karney's algorithms) does the geodesy.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=1)
def wgs84():
    """The WGS84 ellipsoid's geodesics (pyproj is imported here: only where a latitude and
    longitude are needed)."""
    from pyproj import Geod
    return Geod(ellps="WGS84")


def to_latlon(lat0: float, lon0: float, east_m, north_m) -> tuple[np.ndarray, np.ndarray]:
    """Latitude and longitude (deg) of points ``east_m``/``north_m`` from (lat0, lon0)."""
    e = np.atleast_1d(np.asarray(east_m, dtype=float))
    n = np.atleast_1d(np.asarray(north_m, dtype=float))
    az = np.degrees(np.arctan2(e, n))
    lon, lat, _ = wgs84().fwd(np.full(e.shape, lon0), np.full(e.shape, lat0), az, np.hypot(e, n))
    return np.asarray(lat), np.asarray(lon)


def to_east_north(lat0: float, lon0: float, lat, lon) -> tuple[np.ndarray, np.ndarray]:
    """East and north metres from (lat0, lon0) of points at ``lat``/``lon`` (deg)."""
    lat = np.atleast_1d(np.asarray(lat, dtype=float))
    lon = np.atleast_1d(np.asarray(lon, dtype=float))
    az, _, dist = wgs84().inv(np.full(lat.shape, lon0), np.full(lat.shape, lat0), lon, lat)
    az = np.radians(np.asarray(az))
    dist = np.asarray(dist)
    return dist * np.sin(az), dist * np.cos(az)


def distance_m(lat: float, lon: float, lat2: float, lon2: float) -> float:
    """How far (m) (lat2, lon2) is from (lat, lon) along the WGS84 geodesic."""
    e, n = (float(x[0]) for x in to_east_north(lat, lon, lat2, lon2))
    return float(np.hypot(e, n))


def distance_words(lat: float, lon: float, lat2: float, lon2: float) -> str:
    """How far (lat2, lon2) is from (lat, lon) along the WGS84 geodesic, and its bearing from
    there: '8.7 km, bearing 310° true'; under 50 m, 'less than 0.1 km' (no bearing to speak of)."""
    e, n = (float(x[0]) for x in to_east_north(lat, lon, lat2, lon2))
    if np.hypot(e, n) < 50.0:
        return "less than 0.1 km"
    return f"{np.hypot(e, n) / 1000.0:,.1f} km, bearing {np.degrees(np.arctan2(e, n)) % 360:.0f}° true"
