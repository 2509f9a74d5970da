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
    MEASUREMENTS,
)

ESTIMATOR_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("vehicle", "ibubble", "Vehicle description: packaged name or YAML path.", read_only=True),
    *common_parameters(),
    *frame_parameters(),
    ParamSpec("ekf.process_noise", list(DEFAULT_PROCESS_NOISE), "Process noise rates Q, state order "
              "[N E D roll pitch yaw u v w p q r], per second.", minimum=0.0, maximum=1e6, length=12, read_only=True),
    ParamSpec("ekf.initial_covariance", list(DEFAULT_INITIAL_COVARIANCE), "Initial covariance diagonal, state "
              "order.", minimum=0.0, maximum=1e12, length=12, read_only=True),
    ParamSpec("ekf.initial_state", [0.0] * 12, "Initial state, NED/FRD, state order.", minimum=-1e6, maximum=1e6,
              length=12, read_only=True),
    ParamSpec("ekf.gate_sigma", DEFAULT_GATE_SIGMA, "Mahalanobis gate of every measurement, sigmas.", minimum=0.0,
              maximum=1e3, exclusive_minimum=True, read_only=True),
    *(ParamSpec(f"ekf.gate_sigma_{m}", None, f"Gate of the {m} measurement, sigmas (unset: ekf.gate_sigma).",
                type="double", minimum=0.0, maximum=1e3, exclusive_minimum=True, read_only=True)
      for m in MEASUREMENTS),
    ParamSpec("ekf.max_predict_step", 0.05, "Longest prediction sub-step, s.", minimum=0.0, maximum=1.0,
              exclusive_minimum=True, read_only=True),
    ParamSpec("ekf.use_imu_acceleration", False, "Drive the body velocity from the IMU specific force.",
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
