"""Parameter specs (pure data) of the estimator node: every key `ekf_config` accepts, under `ekf.`.

Parameters without a default (None) are declared typed but unset: the EKF then takes its own
default, which for water density, gravity, surface pressure and the GPS datum comes from the
vehicle file, and for the per-sensor gates from `ekf.gate_sigma`.
"""

from __future__ import annotations

from auv_common.parameters import ParamSpec, common_parameters, frame_parameters, free_running_parameters
from auv_estimation.ekf_config import (
    DEFAULT_GATE_SIGMA,
    DEFAULT_INITIAL_COVARIANCE,
    DEFAULT_PROCESS_NOISE,
    DEFAULT_TIMEOUTS,
    INS_MEASUREMENTS,
    INS_SETTINGS,
    TIMEOUT_SENSORS,
)
from auv_estimation.filters import NAVIGATION_FILTERS

# Unset (None): the vehicle file's value (IMU bias figures, sensor geometry).
_FROM_VEHICLE = ("gyro_bias_walk", "accel_bias_walk", "initial_gyro_bias_sigma", "initial_accel_bias_sigma")

ESTIMATOR_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("vehicle", "ibubble", "Vehicle description: packaged name or YAML path.", read_only=True),
    *common_parameters(),
    *frame_parameters(),
    ParamSpec("ekf.process_model", "ins", "Process model: 'ins' (IMU-driven strapdown, error-state, bias "
              "states) or 'constant_velocity' (12-state kinematic EKF).", choices=NAVIGATION_FILTERS.names(),
              read_only=True),
    *(ParamSpec(f"ekf.{st.name}", None if st.name in _FROM_VEHICLE else st.default,
                st.description + (" Unset: the vehicle file's IMU figure, else "
                                  f"{st.default:g}." if st.name in _FROM_VEHICLE else ""),
                type="double", minimum=st.minimum, maximum=st.maximum, exclusive_minimum=st.exclusive_minimum,
                read_only=True)
      for st in INS_SETTINGS),
    *(ParamSpec(f"ekf.lockout_rejections_{m}", None, f"Lock-out count of the {m} measurement (unset: "
                "ekf.lockout_rejections).", type="double", minimum=1.0, maximum=1e6, read_only=True)
      for m in INS_MEASUREMENTS),
    *(ParamSpec(f"ekf.timeout_{k}", DEFAULT_TIMEOUTS[k], f"Silence of the {k} after which /diagnostics says "
                "WARN (ERROR after ekf.timeout_error_factor times it), s; 0: no timeout.", minimum=0.0,
                maximum=1e4, read_only=True)
      for k in TIMEOUT_SENSORS),
    ParamSpec("ekf.dvl_lever_arm", None, "DVL head position, FRD, m (unset: the vehicle file's "
              "sensors.dvl.lever_arm).", type="double_array", minimum=-100.0, maximum=100.0, length=3, read_only=True),
    ParamSpec("ekf.dvl_mounting_rpy", None, "DVL mounting rotation (ZYX, deg, DVL axes -> body; unset: the "
              "vehicle file's).", type="double_array", minimum=-360.0, maximum=360.0, length=3, read_only=True),
    ParamSpec("ekf.usbl_lever_arm", None, "USBL transponder position, FRD, m (unset: the vehicle file's).",
              type="double_array", minimum=-100.0, maximum=100.0, length=3, read_only=True),
    ParamSpec("ekf.estimate_current", True, "Estimate the horizontal water current (and publish `current`) when "
              "the vehicle's DVL has a water track (sensors.dvl_water); without one there is nothing to observe it.",
              read_only=True),
    ParamSpec("ekf.process_noise", list(DEFAULT_PROCESS_NOISE), "constant_velocity model: process noise rates "
              "Q, state order [N E D roll pitch yaw u v w p q r], per second.", minimum=0.0, maximum=1e6, length=12,
              read_only=True),
    ParamSpec("ekf.initial_covariance", list(DEFAULT_INITIAL_COVARIANCE), "constant_velocity model: initial "
              "covariance diagonal, state order.", minimum=0.0, maximum=1e12, length=12, read_only=True),
    ParamSpec("ekf.initial_state", [0.0] * 12, "constant_velocity model: initial state, NED/FRD, state order.",
              minimum=-1e6, maximum=1e6,
              length=12, read_only=True),
    ParamSpec("ekf.gate_sigma", DEFAULT_GATE_SIGMA, "Mahalanobis gate of every measurement, sigmas.", minimum=0.0,
              maximum=1e3, exclusive_minimum=True, read_only=True),
    *(ParamSpec(f"ekf.gate_sigma_{m}", None, f"Gate of the {m} measurement, sigmas (unset: ekf.gate_sigma).",
                type="double", minimum=0.0, maximum=1e3, exclusive_minimum=True, read_only=True)
      for m in INS_MEASUREMENTS),
    ParamSpec("ekf.max_predict_step", 0.05, "constant_velocity model: longest prediction sub-step, s.",
              minimum=0.0, maximum=1.0,
              exclusive_minimum=True, read_only=True),
    ParamSpec("ekf.use_imu_acceleration", False, "constant_velocity model: drive the body velocity from the IMU "
              "specific force.",
              read_only=True),
    ParamSpec("ekf.water_density", None, "Water density of the depth map, kg/m^3 (unset: the vehicle's).",
              type="double", minimum=0.0, maximum=1e4, exclusive_minimum=True, read_only=True),
    ParamSpec("ekf.gravity", None, "Gravity of the depth map, m/s^2 (unset: the vehicle's).", type="double",
              minimum=0.0, maximum=100.0, exclusive_minimum=True, read_only=True),
    ParamSpec("ekf.atmospheric_pressure", None, "Surface pressure of the depth map, Pa (unset: the vehicle's).",
              type="double", minimum=0.0, maximum=1e7, read_only=True),
    ParamSpec("ekf.datum_latitude", None, "GPS datum latitude, deg (unset: the vehicle's origin).", type="double",
              minimum=-89.0, maximum=89.0, read_only=True),
    ParamSpec("ekf.datum_longitude", None, "GPS datum longitude, deg (unset: the vehicle's origin).",
              type="double", minimum=-180.0, maximum=180.0, read_only=True),
    ParamSpec("ekf.min_variance", 1e-9, "Floor of reported measurement variances.", minimum=0.0, maximum=1.0,
              exclusive_minimum=True, read_only=True),
    *free_running_parameters(),
    ParamSpec("free_running.publish_rate", None, "Free-running: rate of the estimate, Hz (unset: control_rate).",
              type="double", minimum=0.0, maximum=1000.0, exclusive_minimum=True, read_only=True),
    ParamSpec("free_running.reorder_window", None, "Free-running: how long a sample may lag the newest one and "
              "still be fused in stamp order, s (unset: the vehicle's largest sensor delay + 0.05 s).",
              type="double", minimum=0.0, maximum=10.0, read_only=True),
)
