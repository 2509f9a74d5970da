"""Simulated navigation sensors on the physics step grid (NED world, FRD body, SI units).

Each sensor fires at integer multiples of 1/rate, decided from the integer physics step index
(never by accumulating floats), and draws its noise from its own generator seeded from
(seed, sensor name). So a run is reproducible bit for bit, and enabling or re-rating one sensor
does not change the noise of any other.

The samples carry the variance their noise was drawn with, as a real driver would report it,
so the estimator can weight them without knowing the simulator's configuration.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from auv_dynamics.config import Fields
from auv_dynamics.frames import quat_multiply
from auv_dynamics.geodesy import ned_to_geodetic
from auv_dynamics.nav_types import NavState
from auv_dynamics.rotations import rotation_matrix
from auv_dynamics.vehicle import DEFAULT_GEODETIC_ORIGIN

# Tolerance of the firing test: n*dt*rate is a float product that must not miss an integer
# it equals in exact arithmetic (e.g. 3 * 0.1 * 10 = 2.9999999999999996).
_SCHEDULE_EPS = 1e-9


@dataclass(frozen=True, eq=False, slots=True)
class ImuSample:
    """AHRS-style IMU reading.

    quaternion: noisy attitude body FRD -> NED [w, x, y, z]. angular_velocity: rad/s, FRD.
    linear_acceleration: specific force in FRD, m/s^2 (level at rest: [0, 0, -g]).
    *_var: per-axis variances (attitude as a body-frame rotation vector, rad^2); a float means
    the same variance on every axis (what a ROS driver may report).
    """

    t: float
    quaternion: np.ndarray
    angular_velocity: np.ndarray
    linear_acceleration: np.ndarray
    orientation_var: np.ndarray | float
    gyro_var: np.ndarray | float
    accel_var: np.ndarray | float


@dataclass(frozen=True, eq=False, slots=True)
class DvlSample:
    """Bottom-track velocity over ground in FRD (m/s) with per-axis variances."""

    t: float
    velocity: np.ndarray
    var: np.ndarray | float


@dataclass(frozen=True, eq=False, slots=True)
class PressureSample:
    """Absolute pressure in Pa (atmospheric + rho g depth), variance in Pa^2."""

    t: float
    pressure_pa: float
    var: float


@dataclass(frozen=True, eq=False, slots=True)
class UsblSample:
    """Acoustic position fix of the vehicle in NED (m), per-axis variances."""

    t: float
    position_ned: np.ndarray
    var: np.ndarray


@dataclass(frozen=True, eq=False, slots=True)
class GpsSample:
    """WGS-84 fix (degrees, metres above the ellipsoid); only produced at the surface."""

    t: float
    latitude: float
    longitude: float
    altitude: float
    var_horizontal: float
    var_vertical: float = 0.0


Sample = ImuSample | DvlSample | PressureSample | UsblSample | GpsSample

# Sensor name -> (required fields, optional fields with defaults). Order = output order in a step.
_SCHEMA: dict[str, tuple[tuple[str, ...], dict[str, float]]] = {
    "imu": (("rate", "orientation_noise", "gyro_noise", "accel_noise"), {}),
    "dvl": (("rate", "noise"), {}),
    "pressure": (("rate", "noise"), {"atmospheric": 101325.0}),
    "usbl": (("rate", "noise"), {}),
    "gps": (("rate", "noise"), {"max_depth": 0.15}),
}


def sensor_rng(seed: int, name: str) -> np.random.Generator:
    """The generator of one sensor: depends only on the run seed and the sensor's name."""
    return np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(name.encode())]))


def fires(step: int, step_dt: float, rate: float) -> bool:
    """True if a tick k/rate falls in the physics step (t_{n-1}, t_n]; step 0 fires at t = 0."""
    return math.floor(step * step_dt * rate + _SCHEDULE_EPS) > math.floor((step - 1) * step_dt * rate + _SCHEDULE_EPS)


def quaternion_from_rotation_vector(phi: np.ndarray) -> np.ndarray:
    """exp(phi/2) as [w, x, y, z]: the rotation by |phi| about phi/|phi|."""
    angle = float(np.linalg.norm(phi))
    if angle < 1e-12:
        return np.array([1.0, 0.5 * phi[0], 0.5 * phi[1], 0.5 * phi[2]])
    axis = np.asarray(phi, dtype=float) / angle
    return np.concatenate([[math.cos(0.5 * angle)], math.sin(0.5 * angle) * axis])


def specific_force(state: NavState, accel_body: np.ndarray, gravity: float) -> np.ndarray:
    """Noise-free accelerometer reading in FRD.

    The accelerometer senses proper acceleration: inertial acceleration of the body minus
    gravity, in body axes. With nu1 = [u, v, w], omega = [p, q, r] and g_ned = [0, 0, g]:
        f = (d nu1/dt + omega x nu1) - R^T g_ned
    d nu1/dt is the body-frame derivative the simulator integrates; omega x nu1 turns it into the
    inertial acceleration (e.g. the centripetal term u*r in a turn). A level vehicle at rest
    reads [0, 0, -g] in FRD, i.e. +g "up" in FLU as REP-103 expects.
    """
    u, v, w, p, q, r = (float(c) for c in state.velocity_body)
    R = rotation_matrix(state.quaternion)
    omega_x_nu1 = np.array([q * w - r * v, r * u - p * w, p * v - q * u])
    return np.asarray(accel_body, dtype=float) + omega_x_nu1 - gravity * R[2, :]


class _Sensor:
    """Rate, noise generator and parameters of one configured sensor."""

    def __init__(self, name: str, params: dict[str, float], seed: int) -> None:
        self.name = name
        self.rate = params["rate"]
        self.params = params
        self.rng = sensor_rng(seed, name)


class SensorSuite:
    """All sensors of one vehicle, sampled from the true state on every physics step."""

    def __init__(
        self,
        config: Fields | Mapping,
        seed: int,
        rho: float,
        gravity: float,
        geodetic_origin: tuple[float, float] = DEFAULT_GEODETIC_ORIGIN,
    ) -> None:
        """config: the vehicle's `sensors:` mapping; geodetic_origin: (lat, lon) deg of the NED origin (GPS)."""
        fields = config if isinstance(config, Fields) else Fields(config, "<sensors>", "sensors")
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        if not (math.isfinite(rho) and rho > 0.0 and math.isfinite(gravity) and gravity > 0.0):
            raise ValueError(f"rho and gravity must be finite and > 0, got {rho!r}, {gravity!r}")
        self.seed = int(seed)
        self.rho = float(rho)
        self.gravity = float(gravity)
        self.geodetic_origin = (float(geodetic_origin[0]), float(geodetic_origin[1]))
        self.sensors: dict[str, _Sensor] = {}
        for name in fields.data:
            if name not in _SCHEMA:
                raise fields.error(str(name), f"unknown sensor, expected one of {sorted(_SCHEMA)}")
        for name, (required, optional) in _SCHEMA.items():
            if fields.has(name):
                self.sensors[name] = _Sensor(name, _parse_sensor(fields.section(name), required, optional), self.seed)
        self._checked_dt: float | None = None

    @property
    def rates(self) -> dict[str, float]:
        """Configured sensors and their rates in Hz."""
        return {name: s.rate for name, s in self.sensors.items()}

    def sample(self, step: int, step_dt: float, state: NavState, accel_body: np.ndarray) -> list[Sample]:
        """Samples of the sensors that fire on physics step `step` (time step * step_dt), in fixed order.

        accel_body is d(nu1)/dt in FRD, the kinematic body acceleration the simulator integrates.
        A sensor fires at most once per step, so every rate must be <= 1 / step_dt.
        """
        if step_dt != self._checked_dt:
            self._check_rates(step_dt)
        t = step * step_dt
        out: list[Sample] = []
        for sensor in self.sensors.values():
            if fires(step, step_dt, sensor.rate):
                sample = getattr(self, f"_{sensor.name}")(sensor, t, state, accel_body)
                if sample is not None:
                    out.append(sample)
        return out

    def _check_rates(self, step_dt: float) -> None:
        if not (math.isfinite(step_dt) and step_dt > 0.0):
            raise ValueError(f"physics step must be finite and > 0, got {step_dt!r}")
        for s in self.sensors.values():
            if s.rate * step_dt > 1.0 + _SCHEDULE_EPS:
                raise ValueError(f"sensor '{s.name}' rate {s.rate:g} Hz exceeds the physics rate {1.0 / step_dt:g} Hz")
        self._checked_dt = step_dt

    def _imu(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> ImuSample:
        so, sg, sa = s.params["orientation_noise"], s.params["gyro_noise"], s.params["accel_noise"]
        noise = s.rng.standard_normal(9)
        q = quat_multiply(np.asarray(state.quaternion, float), quaternion_from_rotation_vector(so * noise[0:3]))
        q = q / np.linalg.norm(q)
        omega = np.asarray(state.velocity_body[3:6], float) + sg * noise[3:6]
        f = specific_force(state, accel_body, self.gravity) + sa * noise[6:9]
        return ImuSample(t, q, omega, f, np.full(3, so * so), np.full(3, sg * sg), np.full(3, sa * sa))

    def _dvl(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> DvlSample:
        sigma = s.params["noise"]
        v = np.asarray(state.velocity_body[0:3], float) + sigma * s.rng.standard_normal(3)
        return DvlSample(t, v, np.full(3, sigma * sigma))

    def _pressure(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> PressureSample:
        """Above the surface the port sees air, so depth is clamped at 0."""
        sigma = s.params["noise"]
        depth = max(float(state.position_ned[2]), 0.0)
        p = s.params["atmospheric"] + self.rho * self.gravity * depth + sigma * float(s.rng.standard_normal())
        return PressureSample(t, p, sigma * sigma)

    def _usbl(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> UsblSample:
        sigma = s.params["noise"]
        pos = np.asarray(state.position_ned, float) + sigma * s.rng.standard_normal(3)
        return UsblSample(t, pos, np.full(3, sigma * sigma))

    def _gps(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> GpsSample | None:
        """No fix once the antenna is submerged (depth > max_depth); no noise drawn then."""
        n, e, d = (float(c) for c in state.position_ned)
        if d > s.params["max_depth"]:
            return None
        sigma = s.params["noise"]
        dn, de, dd = sigma * s.rng.standard_normal(3)
        lat, lon, alt = ned_to_geodetic(n + dn, e + de, d + dd, *self.geodetic_origin)
        return GpsSample(t, lat, lon, alt, sigma * sigma, sigma * sigma)


def _parse_sensor(fields: Fields, required: tuple[str, ...], optional: dict[str, float]) -> dict[str, float]:
    """Numbers of one sensor section; unknown keys are errors so a typo cannot silently drop noise."""
    for key in fields.data:
        if key not in required and key not in optional:
            raise fields.error(str(key), f"unknown field, expected one of {sorted([*required, *optional])}")
    params: dict[str, float] = {}
    for key in required:
        params[key] = fields.number(key, positive=True) if key == "rate" else fields.number(key, minimum=0.0)
    for key, default in optional.items():
        if key == "max_depth":
            params[key] = fields.number(key, default)
        else:
            params[key] = fields.number(key, default, positive=True)
    return params
