"""Sensor samples as the cores see them (NED world, FRD body, SI units), whoever produced them.

The simulator's sensor models (auv_dynamics.sensors) make them, the estimator (live or offline, from
a bag) fuses them; a sample carries the variance its noise was drawn with, as a real driver reports.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
    """Bottom-track velocity over ground in FRD (m/s) with per-axis variances.

    bottom_lock False: the ping found no bottom within range; velocity is NaN and must not be used.
    """

    t: float
    velocity: np.ndarray
    var: np.ndarray | float
    bottom_lock: bool = True


@dataclass(frozen=True, eq=False, slots=True)
class WaterTrackSample:
    """Water-track velocity: the DVL head's velocity relative to the water, in the DVL's axes (m/s).

    Bottom-track minus water-track is the current (seen through the attitude): what makes it observable.
    valid False: the ping found no usable water layer (too close to the seabed, or lost); velocity NaN.
    """

    t: float
    velocity: np.ndarray
    var: np.ndarray | float
    valid: bool = True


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


Sample = ImuSample | DvlSample | WaterTrackSample | PressureSample | UsblSample | GpsSample
