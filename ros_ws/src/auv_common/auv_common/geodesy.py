"""Flat-earth local tangent plane: NED metres about a datum <-> WGS-84 latitude/longitude.

An AUV mission spans a few kilometres, so linearising the ellipsoid at the datum (meridian and
prime-vertical radii of curvature there) costs centimetres at most, while keeping the simulator's
GPS and the estimator's GPS update exact inverses of each other: both must use this module and
the same datum.
"""

from __future__ import annotations

import math

WGS84_A = 6378137.0  # semi-major axis, m
WGS84_F = 1.0 / 298.257223563  # flattening
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)  # first eccentricity squared

# Above this |latitude| the east scale 1/(R_N cos lat) degenerates; no AUV mission goes there.
_MAX_DATUM_LATITUDE_DEG = 89.0


def radii_of_curvature(latitude_deg: float) -> tuple[float, float]:
    """(meridian radius M, prime-vertical radius N) in metres at a geodetic latitude."""
    s = math.sin(math.radians(latitude_deg))
    w2 = 1.0 - WGS84_E2 * s * s
    prime_vertical = WGS84_A / math.sqrt(w2)
    meridian = WGS84_A * (1.0 - WGS84_E2) / (w2 * math.sqrt(w2))
    return meridian, prime_vertical


def _scales(origin_lat: float) -> tuple[float, float]:
    """Metres per degree of latitude and of longitude at the datum."""
    if not math.isfinite(origin_lat) or abs(origin_lat) > _MAX_DATUM_LATITUDE_DEG:
        raise ValueError(f"datum latitude must be finite and within ±{_MAX_DATUM_LATITUDE_DEG}°, got {origin_lat}")
    meridian, prime_vertical = radii_of_curvature(origin_lat)
    per_deg = math.pi / 180.0
    return meridian * per_deg, prime_vertical * math.cos(math.radians(origin_lat)) * per_deg


def ned_to_geodetic(
    n: float, e: float, d: float, origin_lat: float, origin_lon: float, origin_alt: float = 0.0
) -> tuple[float, float, float]:
    """(latitude deg, longitude deg, altitude m above the ellipsoid) of a NED point about the datum."""
    m_per_lat, m_per_lon = _scales(origin_lat)
    lon = origin_lon + e / m_per_lon
    lon = (lon + 180.0) % 360.0 - 180.0
    return origin_lat + n / m_per_lat, lon, origin_alt - d


def geodetic_to_ned(
    lat: float, lon: float, alt: float, origin_lat: float, origin_lon: float, origin_alt: float = 0.0
) -> tuple[float, float, float]:
    """(N, E, D) in metres of a geodetic point about the datum; inverse of ned_to_geodetic."""
    m_per_lat, m_per_lon = _scales(origin_lat)
    dlon = (lon - origin_lon + 180.0) % 360.0 - 180.0  # shortest way across the antimeridian
    return (lat - origin_lat) * m_per_lat, dlon * m_per_lon, origin_alt - alt
