"""ROS sensor messages (ENU/FLU) to the cores' samples (NED/FRD), without importing rclpy.

Duck-typed on field names, so it converts live rclpy messages in the estimator node and
messages decoded from a bag by `rosbags` alike: re-running the filter offline on a recorded
run goes through exactly the same conversion as the live graph.
"""

from __future__ import annotations

import numpy as np

from auv_common import frames
from auv_common.samples import DvlSample, GpsSample, ImuSample, PressureSample, UsblSample, WaterTrackSample
from auv_common.stamps import header_ns
from auv_common.topics import SENSOR_KEYS

# Sensor keys (auv_common.topics.SENSOR_KEYS order = fusion order for equal stamps).
IMU, DVL, DVL_WATER, PRESSURE, USBL, GPS = SENSOR_KEYS


def stamp_seconds(msg) -> float:
    return header_ns(msg) / 1e9


def _vec(v) -> np.ndarray:
    return np.array([v.x, v.y, v.z], dtype=float)


def _diag3(cov) -> np.ndarray:
    """The three diagonal entries of a row-major 3x3 covariance (or the first three of a 6x6)."""
    c = np.asarray(cov, dtype=float).reshape(-1)
    n = int(round(np.sqrt(c.size)))
    return np.array([c[0], c[n + 1], c[2 * n + 2]])


def sample_from_message(sensor: str, msg) -> object:
    """The core sample for one message of a sensor ('imu', 'dvl', ...: auv_common.topics.SENSOR_KEYS)."""
    t = stamp_seconds(msg)
    if sensor == IMU:
        o = msg.orientation
        return ImuSample(
            t=t,
            quaternion=frames.quat_enu_flu_to_ned_frd(np.array([o.w, o.x, o.y, o.z])),
            angular_velocity=frames.flu_to_frd(_vec(msg.angular_velocity)),
            linear_acceleration=frames.flu_to_frd(_vec(msg.linear_acceleration)),
            orientation_var=float(_diag3(msg.orientation_covariance).max()),
            gyro_var=float(_diag3(msg.angular_velocity_covariance).max()),
            accel_var=float(_diag3(msg.linear_acceleration_covariance).max()),
        )
    if sensor == DVL:
        return DvlSample(t=t, velocity=frames.flu_to_frd(_vec(msg.twist.twist.linear)),
                                 var=float(_diag3(msg.twist.covariance).max()))
    if sensor == DVL_WATER:
        return WaterTrackSample(t=t, velocity=frames.flu_to_frd(_vec(msg.twist.twist.linear)),
                                var=float(_diag3(msg.twist.covariance).max()))
    if sensor == PRESSURE:
        return PressureSample(t=t, pressure_pa=float(msg.fluid_pressure), var=float(msg.variance))
    if sensor == USBL:
        return UsblSample(
            t=t,
            position_ned=frames.enu_to_ned(_vec(msg.pose.pose.position)),
            var=np.abs(frames.enu_to_ned(_diag3(msg.pose.covariance))),
        )
    if sensor == GPS:
        return GpsSample(
            t=t,
            latitude=float(msg.latitude),
            longitude=float(msg.longitude),
            altitude=float(msg.altitude),
            var_horizontal=float(msg.position_covariance[0]),
        )
    raise ValueError(f"not a sensor: {sensor}")
