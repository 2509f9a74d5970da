"""Simulated navigation sensors on the physics step grid (NED world, FRD body, SI units).

Each sensor fires at integer multiples of 1/rate, decided from the integer physics step index
(never by accumulating floats), and draws its noise from its own generator seeded from
(seed, sensor name). So a run is reproducible bit for bit, and enabling or re-rating one sensor
does not change the noise of any other.

The samples carry the variance their noise was drawn with, as a real driver would report it,
so the estimator can weight them without knowing the simulator's configuration.

Realism, all off by default (a vehicle file without these keys behaves exactly as before):
  * IMU bias: optional turn-on bias (drawn once) plus a random walk, or a first-order
    Gauss–Markov bias when a correlation time is given, for gyro and accelerometer. The bias has
    its own stream (seed, "imu.bias"), so enabling it leaves the IMU's white noise untouched.
  * DVL bottom lock: with a seabed depth, the DVL keeps lock only for altitudes within
    [min_altitude, max_altitude]. Out of range it still pings on its schedule and returns a
    DvlSample with bottom_lock=False and NaN velocity (the node must not publish it as a twist;
    it reports the loss on /diagnostics). Noise is drawn on every ping, so the noise of ping k
    never depends on the lock history.
  * DVL water track (`dvl_water`, its own section: only a vehicle that has it gets it): the same head
    measures its velocity relative to the water, C^T (nu1 - R^T v_c + omega x r) with the current v_c
    at the vehicle, with its own rate, noise and stream (seed, "dvl_water"), so the bottom-track
    samples are bit-identical with or without it. It needs water under the head: with a seabed it is
    valid only for altitudes within [min_altitude, max_altitude] (the reference layer clear of the
    bottom), and each ping is lost with probability `dropout` (stream (seed, "dvl_water.dropout")).
    An invalid ping returns a WaterTrackSample with valid=False and NaN velocity. Geometry: the DVL's.
  * Acoustic fixes (USBL): a fix measured at ping time t is delivered `delay` s later, stamped
    t; each ping is lost with probability `dropout` (stream (seed, "usbl.dropout")). sample()
    returns what is DELIVERED on the step, each sample stamped with its measurement time.
  * GPS: only at the surface (depth <= max_depth).
  * Geometry (auv_common.sensor_geometry): the DVL measures at its lever arm in its own axes,
    C^T (nu1 + omega x r); the USBL fixes the transponder at p + R r. Absent fields: at the origin.
  * Outages (the scenario's `faults.sensor_outages`, module faults): a sample measured or due for
    delivery inside a window is dropped and counted in `outage_suppressed`; its noise is drawn
    all the same, so every sample outside the window is bit-identical to a run without it.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Mapping

import numpy as np

from auv_common.config import Fields
from auv_common.frames import quat_multiply
from auv_common.geodesy import ned_to_geodetic
from auv_common.nav_types import NavState
from auv_common.rotations import rotation_matrix
from auv_common.samples import DvlSample, GpsSample, ImuSample, PressureSample, Sample, UsblSample, WaterTrackSample
from auv_common.sensor_geometry import GEOMETRY_FIELDS, SensorGeometry, sensor_geometry
from auv_common.vehicle import DEFAULT_GEODETIC_ORIGIN
from auv_dynamics.faults import FaultSchedule

# Tolerance of the firing test: n*dt*rate is a float product that must not miss an integer
# it equals in exact arithmetic (e.g. 3 * 0.1 * 10 = 2.9999999999999996).
_SCHEDULE_EPS = 1e-9


# Sensor name -> (required fields, optional fields with defaults). Order = output order in a step.
# IMU bias units: *_bias_walk in (rad/s or m/s²)/√s (the bias std after 1 s), *_turn_on_bias the
# std of the constant bias drawn at start-up, *_bias_time_constant in s (absent = pure random walk).
_SCHEMA: dict[str, tuple[tuple[str, ...], dict[str, float]]] = {
    "imu": (
        ("rate", "orientation_noise", "gyro_noise", "accel_noise"),
        {
            "gyro_bias_walk": 0.0, "accel_bias_walk": 0.0, "gyro_turn_on_bias": 0.0, "accel_turn_on_bias": 0.0,
            "gyro_bias_time_constant": math.inf, "accel_bias_time_constant": math.inf,
        },
    ),
    "dvl": (("rate", "noise"), {"min_altitude": 0.0, "max_altitude": math.inf}),
    "dvl_water": (("rate", "noise"), {"min_altitude": 0.0, "max_altitude": math.inf, "dropout": 0.0}),
    "pressure": (("rate", "noise"), {"atmospheric": 101325.0}),
    "usbl": (("rate", "noise"), {"delay": 0.0, "dropout": 0.0}),
    "gps": (("rate", "noise"), {"max_depth": 0.15}),
}
# Sensors whose lever arm / mounting rotation (auv_common.sensor_geometry) the models apply.
_GEOMETRY_SENSORS = ("dvl", "usbl")
# Admissible (minimum, maximum, strictly positive) of optional fields; unlisted ones must be > 0.
_LIMITS: dict[str, tuple[float | None, float | None, bool]] = {
    "max_depth": (None, None, False),
    "gyro_bias_walk": (0.0, None, False),
    "accel_bias_walk": (0.0, None, False),
    "gyro_turn_on_bias": (0.0, None, False),
    "accel_turn_on_bias": (0.0, None, False),
    "min_altitude": (0.0, None, False),
    "delay": (0.0, None, False),
    "dropout": (0.0, 1.0, False),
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
    """Rate, noise generator and parameters of one configured sensor, and its fixes still in flight."""

    def __init__(self, name: str, params: dict[str, float], seed: int,
                 geometry: SensorGeometry | None = None) -> None:
        self.name = name
        self.geometry = geometry or SensorGeometry()
        self.rate = params["rate"]
        self.params = params
        self.rng = sensor_rng(seed, name)
        self.pending: list[tuple[int, Sample]] = []  # (measurement step, sample) awaiting delivery


class _ImuBias:
    """Gyro and accelerometer bias: turn-on constant + random walk (or Gauss–Markov), own stream."""

    def __init__(self, params: dict[str, float], seed: int) -> None:
        self.walk = np.array([params["gyro_bias_walk"]] * 3 + [params["accel_bias_walk"]] * 3)
        self.tau = np.array([params["gyro_bias_time_constant"]] * 3 + [params["accel_bias_time_constant"]] * 3)
        turn_on = np.array([params["gyro_turn_on_bias"]] * 3 + [params["accel_turn_on_bias"]] * 3)
        self.enabled = bool(np.any(self.walk > 0.0) or np.any(turn_on > 0.0))
        self.rng = sensor_rng(seed, "imu.bias")
        self.constant = turn_on * self.rng.standard_normal(6) if self.enabled else np.zeros(6)
        self.state = np.zeros(6)
        self.last_step: int | None = None
        self._coeffs: tuple[float, np.ndarray, np.ndarray] | None = None  # (dt, φ, step std) of the last dt

    def at(self, step: int, step_dt: float) -> np.ndarray:
        """[gyro (3), accel (3)] bias at this IMU sample; advances the walk by the time since the last one."""
        if not self.enabled:
            return self.state
        if self.last_step is not None and step > self.last_step:
            phi, std = self._step_coefficients((step - self.last_step) * step_dt)
            self.state = phi * self.state + std * self.rng.standard_normal(6)
        self.last_step = step
        return self.constant + self.state

    def _step_coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact discretisation: φ = e^(−dt/τ), variance σ_w² τ (1 − φ²)/2, whose τ → ∞ limit is σ_w² dt."""
        if self._coeffs is None or self._coeffs[0] != dt:
            walk = np.isinf(self.tau)
            tau = np.where(walk, 1.0, self.tau)
            phi = np.where(walk, 1.0, np.exp(-dt / tau))
            spread = np.where(walk, dt, 0.5 * tau * (1.0 - phi * phi))
            self._coeffs = (dt, phi, self.walk * np.sqrt(spread))
        return self._coeffs[1], self._coeffs[2]


class SensorSuite:
    """All sensors of one vehicle, sampled from the true state on every physics step."""

    def __init__(
        self,
        config: Fields | Mapping,
        seed: int,
        rho: float,
        gravity: float,
        geodetic_origin: tuple[float, float] = DEFAULT_GEODETIC_ORIGIN,
        seabed_depth: float | None = None,
        outages: FaultSchedule | None = None,
    ) -> None:
        """config: the vehicle's `sensors:` mapping; geodetic_origin: (lat, lon) deg of the NED origin (GPS);
        seabed_depth: depth (m, NED down) of a flat seabed for the DVL's altitude, None = always in range;
        outages: a fault schedule whose sensor_outages silence sensors for their windows.
        """
        if seabed_depth is not None and not (math.isfinite(seabed_depth) and seabed_depth > 0.0):
            raise ValueError(f"seabed_depth must be finite and > 0 (m), got {seabed_depth!r}")
        self.seabed_depth = None if seabed_depth is None else float(seabed_depth)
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
                section = fields.section(name)
                geometry = None
                if name in _GEOMETRY_SENSORS:
                    try:
                        geometry = sensor_geometry(fields.data, name)
                    except ValueError as exc:
                        key = next((k for k in GEOMETRY_FIELDS if f".{k}:" in str(exc)), GEOMETRY_FIELDS[0])
                        raise section.error(key, str(exc).split(": ", 1)[-1]) from None
                params = _parse_sensor(section, required, optional, GEOMETRY_FIELDS if geometry else ())
                self.sensors[name] = _Sensor(name, params, self.seed, geometry)
        for name in ("dvl", "dvl_water"):
            sensor = self.sensors.get(name)
            if sensor is not None and not sensor.params["min_altitude"] < sensor.params["max_altitude"]:
                raise fields.section(name).error("min_altitude",
                                                 f"must be < max_altitude {sensor.params['max_altitude']:g}")
        if "dvl_water" in self.sensors:  # the same transducer head as the bottom track
            self.sensors["dvl_water"].geometry = sensor_geometry(fields.data, "dvl")
        self._bias = _ImuBias(self.sensors["imu"].params, self.seed) if "imu" in self.sensors else None
        self._dropout_rng = sensor_rng(self.seed, "usbl.dropout")
        self._water_dropout_rng = sensor_rng(self.seed, "dvl_water.dropout")
        self._current = np.zeros(3)  # NED current at the vehicle on the step being sampled
        self.dropouts: dict[str, int] = {name: 0 for name in self.sensors if "dropout" in self.sensors[name].params}
        self.outages = outages if outages is not None else FaultSchedule()
        unknown = sorted({o.sensor for o in self.outages.sensor_outages} - set(self.sensors))
        if unknown:
            raise ValueError(f"outage for sensors {unknown} that are not configured ({sorted(self.sensors)})")
        self.outage_suppressed: dict[str, int] = {o.sensor: 0 for o in self.outages.sensor_outages}
        self._checked_dt: float | None = None
        self._step = 0  # physics step being sampled, for sensors whose state evolves between samples

    def imu_bias(self) -> tuple[np.ndarray, np.ndarray]:
        """True (gyro, accel) bias at the last IMU sample, FRD: ground truth for estimator tests and logs."""
        if self._bias is None:
            return np.zeros(3), np.zeros(3)
        b = self._bias.constant + self._bias.state
        return b[:3].copy(), b[3:].copy()

    @property
    def rates(self) -> dict[str, float]:
        """Configured sensors and their rates in Hz."""
        return {name: s.rate for name, s in self.sensors.items()}

    def sample(self, step: int, step_dt: float, state: NavState, accel_body: np.ndarray,
               current_ned: np.ndarray | None = None) -> list[Sample]:
        """Samples DELIVERED on physics step `step` (time step * step_dt), in fixed sensor order.

        Each is stamped with its measurement time: a delayed acoustic fix comes out `delay` s after
        its ping, stamped with the ping time, on the first step with (step − ping step)·step_dt >= delay.
        accel_body is d(nu1)/dt in FRD, the kinematic body acceleration the simulator integrates.
        A sensor fires at most once per step, so every rate must be <= 1 / step_dt.
        current_ned: the water's velocity at the vehicle (NED, m/s; None = still water), for the water track.
        """
        if step_dt != self._checked_dt:
            self._check_rates(step_dt)
        t = step * step_dt
        self._step = step
        if current_ned is not None:
            self._current = np.asarray(current_ned, dtype=float)
        elif self._current.any():
            self._current = np.zeros(3)
        out: list[Sample] = []
        silent = {name for name in self.outage_suppressed if self.outages.in_outage(name, round(t * 1e9))}
        for sensor in self.sensors.values():
            if fires(step, step_dt, sensor.rate):
                sample = getattr(self, f"_{sensor.name}")(sensor, t, state, accel_body)  # noise drawn regardless
                if sample is not None and sensor.name in silent:
                    self.outage_suppressed[sensor.name] += 1
                elif sample is not None:
                    sensor.pending.append((step, sample))
            while sensor.pending and self._due(sensor, sensor.pending[0][0], step, step_dt):
                sample = sensor.pending.pop(0)[1]
                if sensor.name in silent:  # measured before the window, due inside it
                    self.outage_suppressed[sensor.name] += 1
                else:
                    out.append(sample)
        return out

    @staticmethod
    def _due(sensor: _Sensor, measured_step: int, step: int, step_dt: float) -> bool:
        delay = sensor.params.get("delay", 0.0)
        return delay == 0.0 or (step - measured_step) * step_dt >= delay - _SCHEDULE_EPS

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
        bias = self._bias.at(self._step, self._checked_dt) if self._bias else np.zeros(6)
        omega = np.asarray(state.velocity_body[3:6], float) + bias[:3] + sg * noise[3:6]
        f = specific_force(state, accel_body, self.gravity) + bias[3:] + sa * noise[6:9]
        return ImuSample(t, q, omega, f, np.full(3, so * so), np.full(3, sg * sg), np.full(3, sa * sa))

    def _dvl(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> DvlSample:
        sigma = s.params["noise"]
        nu = np.asarray(state.velocity_body, float)
        v_head = nu[0:3] + np.cross(nu[3:6], s.geometry.lever_arm)  # velocity of the DVL head, FRD
        v = s.geometry.rotation.T @ v_head + sigma * s.rng.standard_normal(3)  # in the DVL's axes
        if not self.bottom_lock(float(state.position_ned[2])):
            return DvlSample(t, np.full(3, math.nan), np.full(3, sigma * sigma), bottom_lock=False)
        return DvlSample(t, v, np.full(3, sigma * sigma))

    def _dvl_water(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> WaterTrackSample | None:
        """Through-water velocity of the head; noise drawn on every ping, then range and dropout decide."""
        sigma = s.params["noise"]
        nu = np.asarray(state.velocity_body, float)
        relative = nu[0:3] - rotation_matrix(state.quaternion).T @ self._current  # nu1 - R^T v_c, FRD
        v = s.geometry.rotation.T @ (relative + np.cross(nu[3:6], s.geometry.lever_arm))
        v = v + sigma * s.rng.standard_normal(3)
        if s.params["dropout"] > 0.0 and self._water_dropout_rng.random() < s.params["dropout"]:
            self.dropouts["dvl_water"] += 1
            return None
        if not self._altitude_in(s, float(state.position_ned[2])):
            return WaterTrackSample(t, np.full(3, math.nan), np.full(3, sigma * sigma), valid=False)
        return WaterTrackSample(t, v, np.full(3, sigma * sigma))

    def _altitude_in(self, s: _Sensor, depth: float) -> bool:
        if self.seabed_depth is None:
            return True
        return s.params["min_altitude"] <= self.seabed_depth - depth <= s.params["max_altitude"]

    def bottom_lock(self, depth: float) -> bool:
        """True if the DVL finds the bottom from this depth: altitude within [min_altitude, max_altitude]."""
        if self.seabed_depth is None or "dvl" not in self.sensors:
            return True
        params = self.sensors["dvl"].params
        return params["min_altitude"] <= self.seabed_depth - depth <= params["max_altitude"]

    def _pressure(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> PressureSample:
        """Above the surface the port sees air, so depth is clamped at 0."""
        sigma = s.params["noise"]
        depth = max(float(state.position_ned[2]), 0.0)
        p = s.params["atmospheric"] + self.rho * self.gravity * depth + sigma * float(s.rng.standard_normal())
        return PressureSample(t, p, sigma * sigma)

    def _usbl(self, s: _Sensor, t: float, state: NavState, accel_body: np.ndarray) -> UsblSample | None:
        """The fix of the ping at t (None if the ping is lost); noise is drawn for every ping either way."""
        sigma = s.params["noise"]
        arm = rotation_matrix(state.quaternion) @ s.geometry.lever_arm  # transponder offset, NED
        pos = np.asarray(state.position_ned, float) + arm + sigma * s.rng.standard_normal(3)
        if s.params["dropout"] > 0.0 and self._dropout_rng.random() < s.params["dropout"]:
            self.dropouts["usbl"] += 1
            return None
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


def _parse_sensor(fields: Fields, required: tuple[str, ...], optional: dict[str, float],
                  extra: tuple[str, ...] = ()) -> dict[str, float]:
    """Numbers of one sensor section; unknown keys are errors so a typo cannot silently drop noise.

    extra: keys read elsewhere (the geometry), accepted here and left out of the numbers.
    """
    for key in fields.data:
        if key not in required and key not in optional and key not in extra:
            raise fields.error(str(key), f"unknown field, expected one of {sorted([*required, *optional, *extra])}")
    params: dict[str, float] = {}
    for key in required:
        params[key] = fields.number(key, positive=True) if key == "rate" else fields.number(key, minimum=0.0)
    for key, default in optional.items():
        if not fields.has(key):
            params[key] = default  # may be inf ("no limit"), which a file cannot spell
            continue
        minimum, maximum, positive = _LIMITS.get(key, (None, None, True))
        params[key] = fields.number(key, minimum=minimum, maximum=maximum, positive=positive)
    return params
