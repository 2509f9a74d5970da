"""Flat-earth NED <-> WGS-84 map: exact inverse and the textbook scale of a degree."""

from __future__ import annotations

import numpy as np
import pytest

from auv_common.geodesy import geodetic_to_ned, ned_to_geodetic, radii_of_curvature

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("origin", [(0.0, 0.0), (48.3904, -4.4861), (-33.9, 151.2), (70.0, 179.999)])
def test_round_trip_below_a_millimetre_over_a_kilometre(origin):
    grid = np.linspace(-1000.0, 1000.0, 9)
    for n in grid:
        for e in grid:
            lat, lon, alt = ned_to_geodetic(n, e, 25.0, *origin)
            back = geodetic_to_ned(lat, lon, alt, *origin)
            assert np.allclose(back, (n, e, 25.0), atol=1e-3), (origin, n, e, back)


def test_scale_of_a_degree_matches_wgs84():
    """1 deg of latitude at the equator is a(1-e^2) pi/180 = 110574.3 m; of longitude 111319.5 m."""
    lat, lon, _ = ned_to_geodetic(110574.27, 111319.49, 0.0, 0.0, 0.0)
    assert lat == pytest.approx(1.0, abs=1e-6)
    assert lon == pytest.approx(1.0, abs=1e-6)
    meridian, prime = radii_of_curvature(45.0)
    # series 111132.954 - 559.822 cos 2phi + 1.175 cos 4phi m per degree of latitude, at 45 deg
    assert meridian * np.pi / 180.0 == pytest.approx(111132.954 - 1.175, abs=0.01)
    assert prime == pytest.approx(6388838.29, abs=0.05)


def test_down_is_minus_altitude_and_antimeridian_wraps():
    assert ned_to_geodetic(0.0, 0.0, 3.0, 10.0, 20.0)[2] == pytest.approx(-3.0)
    lat, lon, _ = ned_to_geodetic(0.0, 2000.0, 0.0, 0.0, 179.99)
    assert -180.0 <= lon < -179.99
    assert geodetic_to_ned(lat, lon, 0.0, 0.0, 179.99)[1] == pytest.approx(2000.0, abs=1e-6)


def test_polar_datum_is_refused():
    with pytest.raises(ValueError):
        ned_to_geodetic(0.0, 0.0, 0.0, 89.5, 0.0)
