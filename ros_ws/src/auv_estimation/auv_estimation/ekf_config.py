"""EKF tuning: process noise, initial covariance, gates and the constants of the depth/GPS maps.

Defaults suit a slow (≤ 2 m/s) AUV with an AHRS, a bottom-lock DVL, a pressure sensor and a
USBL. A parameter mapping (ROS parameters or YAML) overrides them; unknown keys and bad values
raise a ConfigError that names the field, so a typo in a tuning file cannot pass silently.
"""

from __future__ import annotations

import array
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from auv_common.config import ConfigError, Fields
from auv_common.sensor_geometry import SensorGeometry, sensor_geometry
from auv_common.vehicle import DEFAULT_GEODETIC_ORIGIN, VehicleParams

# Measurement names, used for gates and for the per-sensor counters.
MEASUREMENTS = ("attitude", "rates", "dvl", "depth", "position", "gps")
# The inertial filter's measurements: the above plus the DVL's water track (only with current states).
WATER_TRACK = "water_track"
INS_MEASUREMENTS = (*MEASUREMENTS, WATER_TRACK)

# Q is a rate (variance per second, as in robot_localization), in state order
# [N, E, D, roll, pitch, yaw, u, v, w, p, q, r]. Position and attitude follow exactly from the
# kinematics, so their terms are small (1 cm/sqrt(s)); the velocity terms are white accelerations
# of 0.1 m/s^2/sqrt(Hz) and 0.1 rad/s^2/sqrt(Hz). Much less on p, q, r and the 5-sigma gyro gate
# rejects the first samples of a sudden turn (seen with 1e-3 and a 3 deg/s rate step).
DEFAULT_PROCESS_NOISE = (1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2)

# Only seen by states no sensor has initialised yet (first measurements overwrite their block).
DEFAULT_INITIAL_COVARIANCE = (1e2, 1e2, 1e2, 1.0, 1.0, 10.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1)

DEFAULT_GATE_SIGMA = 5.0

# Sensors with a timeout (auv_common.topics.SENSOR_KEYS names); GPS is absent under water by design.
TIMEOUT_SENSORS = ("imu", "dvl", "pressure", "usbl")


@dataclass(frozen=True)
class Setting:
    """One scalar setting of the inertial filter: default, bounds, meaning (also its ROS descriptor)."""

    name: str
    default: float
    minimum: float
    maximum: float
    description: str
    exclusive_minimum: bool = False


# Settings of the inertial (error-state) filter, `ins_ekf`. Noise densities are per sqrt(second).
# The IMU's own white noise is not here: each sample carries its variance, which sets the
# velocity and attitude random walks exactly (var * sample interval). These are what the
# samples do not say: unmodelled acceleration, bias instability, and the start-up spreads.
INS_SETTINGS: tuple[Setting, ...] = (
    Setting("ins_position_noise", 1e-4, 0.0, 10.0, "Position random walk not explained by the velocity, m/sqrt(s)."),
    Setting("ins_velocity_noise", 1e-3, 0.0, 10.0, "Velocity random walk on top of the accelerometer's white "
            "noise (input hold, vibration), m/s/sqrt(s)."),
    Setting("ins_attitude_noise", 1e-4, 0.0, 1.0, "Attitude random walk on top of the gyro's white noise, "
            "rad/sqrt(s)."),
    Setting("gyro_bias_walk", 1e-4, 0.0, 1.0, "Gyro bias random walk, rad/s/sqrt(s)."),
    Setting("accel_bias_walk", 1e-3, 0.0, 10.0, "Accelerometer bias random walk, m/s^2/sqrt(s)."),
    Setting("initial_position_sigma", 10.0, 0.0, 1e5, "Position sigma before the first fix, m.", True),
    Setting("initial_velocity_sigma", 1.0, 0.0, 100.0, "Velocity sigma before the first DVL sample, m/s.", True),
    Setting("initial_attitude_sigma", 1.0, 0.0, 10.0, "Attitude sigma before the first IMU sample, rad.", True),
    Setting("initial_gyro_bias_sigma", 0.005, 0.0, 1.0, "Gyro turn-on bias sigma, rad/s.", True),
    Setting("initial_accel_bias_sigma", 0.05, 0.0, 10.0, "Accelerometer turn-on bias sigma, m/s^2.", True),
    Setting("history_window", 2.0, 0.0, 30.0, "How far back a late measurement (USBL) is fused at its own stamp "
            "by re-propagating the history, s (0: fused into the current state as if fresh)."),
    Setting("lockout_rejections", 10.0, 1.0, 1e6, "Consecutive gate rejections of one measurement after which the "
            "filter, not the sensor, is taken to be wrong: its states are re-initialised from the measurement."),
    Setting("timeout_error_factor", 5.0, 1.0, 1e3, "A sensor silent for this many times its timeout is an ERROR "
            "(after its timeout: WARN)."),
    Setting("gps_max_depth", 0.5, 0.0, 1e3, "GPS fixes are used only while the estimated depth is below this, m."),
    # Water current (states only with a water-track DVL): c_N, c_E, a random walk, or a first-order
    # Gauss-Markov process dc = -c/T dt + walk dW when the time constant T > 0.
    Setting("current_walk", 0.005, 0.0, 1.0, "Horizontal water-current random walk, m/s/sqrt(s) (the "
            "ibubble_current scenario's Gauss-Markov current moves by about 0.004)."),
    Setting("current_time_constant", 0.0, 0.0, 1e6, "Correlation time of the current states, s "
            "(0: a pure random walk)."),
    Setting("initial_current_sigma", 1.0, 0.0, 10.0, "Current sigma before the first water-track sample, m/s.",
            True),
    Setting("current_vertical_sigma", 0.005, 0.0, 1.0, "Vertical water velocity the filter does not estimate, "
            "m/s: added to the water-track noise along the NED down axis."),
)
DEFAULT_TIMEOUTS = {"imu": 0.5, "dvl": 2.0, "pressure": 1.0, "usbl": 5.0}


@dataclass(frozen=True)
class EkfConfig:
    """Everything the filter needs besides its measurements.

    gate_sigma: Mahalanobis threshold in sigmas per measurement name (d^2 >= gate^2 rejects).
    max_predict_step: longest Euler/RK4 sub-step of a prediction, s.
    use_imu_acceleration: drive d(u,v,w)/dt from the IMU specific force instead of holding
        the body velocity constant.
    water_density, gravity, atmospheric_pressure: pressure -> depth map.
    datum_latitude, datum_longitude: NED origin of the GPS map (must match the simulator's).
    min_variance: floor applied to reported measurement variances (robot_localization: 1e-9).
    process_model: "ins" (IMU-driven error-state filter, `ins_ekf`) or "constant_velocity" (`ekf`).
    ins: the INS_SETTINGS values; lockout: consecutive rejections before a re-initialisation, per
        measurement; timeouts: WARN after this silence, per sensor (s, 0 = none).
    dvl_geometry, usbl_geometry: lever arm and mounting of the DVL and the USBL transponder.
    current_states: estimate the horizontal water current (inertial filter), observed by the DVL's
        water track against its bottom track; on by default for a vehicle whose DVL has a water track.
    process_noise, initial_covariance, initial_state: the constant-velocity filter's 12-state tuning.
    """

    process_noise: np.ndarray = field(default_factory=lambda: np.array(DEFAULT_PROCESS_NOISE))
    initial_covariance: np.ndarray = field(default_factory=lambda: np.array(DEFAULT_INITIAL_COVARIANCE))
    initial_state: np.ndarray = field(default_factory=lambda: np.zeros(12))
    gate_sigma: dict[str, float] = field(default_factory=lambda: dict.fromkeys(INS_MEASUREMENTS, DEFAULT_GATE_SIGMA))
    max_predict_step: float = 0.05
    use_imu_acceleration: bool = False
    water_density: float = 1025.0
    gravity: float = 9.81
    atmospheric_pressure: float = 101325.0
    datum_latitude: float = DEFAULT_GEODETIC_ORIGIN[0]
    datum_longitude: float = DEFAULT_GEODETIC_ORIGIN[1]
    min_variance: float = 1e-9
    process_model: str = "ins"
    ins: dict[str, float] = field(default_factory=lambda: {st.name: st.default for st in INS_SETTINGS})
    lockout: dict[str, int] = field(default_factory=lambda: dict.fromkeys(INS_MEASUREMENTS, 10))
    timeouts: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_TIMEOUTS))
    dvl_geometry: SensorGeometry = field(default_factory=SensorGeometry)
    usbl_geometry: SensorGeometry = field(default_factory=SensorGeometry)
    current_states: bool = False

    def __post_init__(self) -> None:
        for name in ("process_noise", "initial_covariance", "initial_state"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (12,) or not np.all(np.isfinite(value)):
                raise ValueError(f"EkfConfig.{name} must be 12 finite numbers, got {value!r}")
            object.__setattr__(self, name, value)
        if np.any(self.process_noise < 0.0) or np.any(self.initial_covariance < 0.0):
            raise ValueError("EkfConfig process_noise and initial_covariance must be >= 0")
        # a mapping of the six MEASUREMENTS alone (written before the water track): its gate and lock-out default
        object.__setattr__(self, "gate_sigma", {WATER_TRACK: DEFAULT_GATE_SIGMA, **self.gate_sigma})
        object.__setattr__(self, "lockout", {WATER_TRACK: 10, **self.lockout})
        missing = set(MEASUREMENTS) - set(self.gate_sigma)
        if missing or any(not g > 0.0 for g in self.gate_sigma.values()):
            raise ValueError(f"EkfConfig.gate_sigma needs a positive gate for each of {MEASUREMENTS}")


_KEYS = (
    "process_noise",
    "initial_covariance",
    "initial_state",
    "gate_sigma",
    *(f"gate_sigma_{m}" for m in INS_MEASUREMENTS),
    "max_predict_step",
    "use_imu_acceleration",
    "water_density",
    "gravity",
    "atmospheric_pressure",
    "datum_latitude",
    "datum_longitude",
    "min_variance",
    "process_model",
    *(st.name for st in INS_SETTINGS),
    *(f"lockout_rejections_{m}" for m in INS_MEASUREMENTS),
    *(f"timeout_{k}" for k in TIMEOUT_SENSORS),
    "dvl_lever_arm",
    "dvl_mounting_rpy",
    "usbl_lever_arm",
    "estimate_current",
)


def ekf_config_from_params(
    params: Mapping[str, Any], vehicle: VehicleParams | None = None, source: str = "ekf parameters"
) -> EkfConfig:
    """EkfConfig from a flat mapping; missing keys take the defaults.

    estimate_current (bool) turns the current states off for a vehicle with a water track (no water
    track: always off, there is nothing to observe them).
    Keys: process_noise (12 rates), initial_covariance (12), initial_state (12), gate_sigma
    (all gates) and gate_sigma_<attitude|rates|dvl|depth|position|gps> (one gate), plus the
    scalar fields of EkfConfig. A flat layout maps one-to-one onto ROS 2 parameters.
    With a vehicle, water density, gravity, the surface pressure of its pressure sensor and its
    geodetic origin become the defaults, so the depth and GPS maps invert the simulator's.
    """
    if not isinstance(params, Mapping):
        raise ConfigError(source, "<root>", f"must be a mapping, got {type(params).__name__}")
    # rclpy hands double arrays over as array.array; the strict readers want lists
    plain = {k: list(v) if isinstance(v, array.array | np.ndarray) else v for k, v in params.items()}
    f = Fields(plain, source)
    for key in f.data:
        if key not in _KEYS:
            raise f.error(str(key), f"unknown parameter, expected one of {sorted(_KEYS)}")
    d = EkfConfig() if vehicle is None else _vehicle_defaults(vehicle)
    q = f.vector("process_noise", 12, list(d.process_noise))
    p0 = f.vector("initial_covariance", 12, list(d.initial_covariance))
    for name, vec in (("process_noise", q), ("initial_covariance", p0)):
        for i, value in enumerate(vec):
            if value < 0.0:
                raise f.error(f"{name}[{i}]", f"must be >= 0, got {value:g}")
    common = f.number("gate_sigma", DEFAULT_GATE_SIGMA, positive=True)
    gates = {m: f.number(f"gate_sigma_{m}", common, positive=True) for m in INS_MEASUREMENTS}
    ins = {st.name: f.number(st.name, d.ins[st.name], minimum=st.minimum, maximum=st.maximum,
                             positive=st.exclusive_minimum) for st in INS_SETTINGS}
    if ins["lockout_rejections"] != int(ins["lockout_rejections"]):
        raise f.error("lockout_rejections", f"must be a whole number, got {ins['lockout_rejections']:g}")
    lockout = {}
    for m in INS_MEASUREMENTS:
        n = f.number(f"lockout_rejections_{m}", ins["lockout_rejections"], minimum=1.0, maximum=1e6)
        if n != int(n):
            raise f.error(f"lockout_rejections_{m}", f"must be a whole number, got {n:g}")
        lockout[m] = int(n)
    timeouts = {k: f.number(f"timeout_{k}", d.timeouts[k], minimum=0.0, maximum=1e4) for k in TIMEOUT_SENSORS}
    dvl = _geometry(f, "dvl", d.dvl_geometry, with_rotation=True)
    usbl = _geometry(f, "usbl", d.usbl_geometry, with_rotation=False)
    return EkfConfig(
        process_noise=q,
        initial_covariance=p0,
        initial_state=f.vector("initial_state", 12, list(d.initial_state)),
        gate_sigma=gates,
        max_predict_step=f.number("max_predict_step", d.max_predict_step, positive=True),
        use_imu_acceleration=f.boolean("use_imu_acceleration", d.use_imu_acceleration),
        water_density=f.number("water_density", d.water_density, positive=True),
        gravity=f.number("gravity", d.gravity, positive=True),
        atmospheric_pressure=f.number("atmospheric_pressure", d.atmospheric_pressure, minimum=0.0),
        datum_latitude=f.number("datum_latitude", d.datum_latitude, minimum=-89.0, maximum=89.0),
        datum_longitude=f.number("datum_longitude", d.datum_longitude, minimum=-180.0, maximum=180.0),
        min_variance=f.number("min_variance", d.min_variance, positive=True),
        process_model=f.text("process_model", d.process_model, choices=_process_models()),
        ins=ins,
        lockout=lockout,
        timeouts=timeouts,
        dvl_geometry=dvl,
        usbl_geometry=usbl,
        current_states=f.boolean("estimate_current", d.current_states) and d.current_states,
    )


def has_water_track(sensors: object) -> bool:
    """True if a vehicle's `sensors` mapping has a DVL water track (`dvl_water`)."""
    return isinstance(sensors, Mapping) and isinstance(sensors.get("dvl_water"), Mapping)


def estimates_current(params: Mapping[str, Any], sensors: object) -> bool:
    """Whether the estimator (ekf.* params without the prefix, the flown sensors) publishes a current:
    what bringup tells the planner, so that the two agree on the lockstep input (ekf_config_from_params's
    current_states for the inertial filter)."""
    from auv_estimation.filters import NAVIGATION_FILTERS  # the filters import this module

    model = params.get("process_model", "ins")
    return (has_water_track(sensors) and params.get("estimate_current", True) is not False
            and model in NAVIGATION_FILTERS and NAVIGATION_FILTERS[model].can_estimate_current)


def _process_models() -> tuple[str, ...]:
    """The registered filters' names (filters.NAVIGATION_FILTERS), the choices of `process_model`."""
    from auv_estimation.filters import NAVIGATION_FILTERS  # the filters import this module

    return NAVIGATION_FILTERS.names()


def _geometry(f: Fields, sensor: str, default: SensorGeometry, with_rotation: bool) -> SensorGeometry:
    """A sensor's geometry from `<sensor>_lever_arm` / `<sensor>_mounting_rpy` (deg) over the vehicle's."""
    keys = [f"{sensor}_lever_arm", *([f"{sensor}_mounting_rpy"] if with_rotation else [])]
    if not any(f.has(k) for k in keys):
        return default
    section: dict[str, Any] = {"lever_arm": list(default.lever_arm)}
    for key in keys:
        if f.has(key):
            section[key.removeprefix(f"{sensor}_")] = f.raw(key)
    try:
        geometry = sensor_geometry({sensor: section}, sensor)
    except ValueError as exc:
        bad = next((k for k in keys if k.removeprefix(f"{sensor}_") + ":" in str(exc)), keys[0])
        raise f.error(bad, str(exc).split(": ", 1)[-1]) from None
    if not f.has(f"{sensor}_mounting_rpy"):
        geometry = SensorGeometry(geometry.lever_arm, default.rotation)
    return geometry


def _vehicle_defaults(vehicle: VehicleParams) -> EkfConfig:
    """Defaults taken from the vehicle description the simulator also reads."""
    atmospheric = EkfConfig.atmospheric_pressure
    pressure = vehicle.sensors.get("pressure") if isinstance(vehicle.sensors, Mapping) else None
    if isinstance(pressure, Mapping) and pressure.get("atmospheric") is not None:
        atmospheric = float(pressure["atmospheric"])  # already validated by the SensorSuite
    sensors = vehicle.sensors if isinstance(vehicle.sensors, Mapping) else {}
    ins = {st.name: st.default for st in INS_SETTINGS}
    imu = sensors.get("imu")
    if isinstance(imu, Mapping):  # the IMU's data-sheet bias figures, as the simulator uses them
        for ours, theirs in (("gyro_bias_walk", "gyro_bias_walk"), ("accel_bias_walk", "accel_bias_walk"),
                             ("initial_gyro_bias_sigma", "gyro_turn_on_bias"),
                             ("initial_accel_bias_sigma", "accel_turn_on_bias")):
            value = imu.get(theirs)
            if isinstance(value, int | float) and not isinstance(value, bool) and value > 0.0:
                ins[ours] = float(value)
    return EkfConfig(
        ins=ins,
        dvl_geometry=sensor_geometry(sensors, "dvl"),
        usbl_geometry=sensor_geometry(sensors, "usbl"),
        water_density=float(vehicle.rho),
        gravity=float(vehicle.gravity),
        atmospheric_pressure=atmospheric,
        datum_latitude=float(vehicle.geodetic_origin[0]),
        datum_longitude=float(vehicle.geodetic_origin[1]),
        current_states=has_water_track(sensors),
    )
