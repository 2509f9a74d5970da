"""Synthetic sensor streams for the free-running tests: a straight run through the real SensorSuite.

Samples come out exactly as the simulator delivers them (physics step by physics step, a delayed
USBL stamped with its ping time), grouped by control step as the lockstep manifests group them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler
from auv_common.samples import DvlSample, GpsSample, ImuSample, PressureSample, UsblSample
from auv_common.topics import SENSOR_KEYS
from auv_dynamics.sensors import SensorSuite
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf
from auv_estimation.sensor_messages import DVL, GPS, IMU, PRESSURE, USBL

TOPIC_OF = {ImuSample: IMU, DvlSample: DVL, PressureSample: PRESSURE, UsblSample: USBL, GpsSample: GPS}
RANK = {topic: i for i, topic in enumerate(SENSOR_KEYS)}
PHYSICS_NS = 10_000_000  # 100 Hz
SUBSTEPS = 10  # control 10 Hz
STEP_NS = PHYSICS_NS * SUBSTEPS
SPEED = 0.5
HEADING = math.radians(30.0)
DEPTH = 2.0


@dataclass(frozen=True)
class Delivered:
    """One sample: its stamp, topic, the instant the simulator delivered it, its control step."""

    stamp_ns: int
    topic: str
    delivered_ns: int
    step: int
    sample: object


def truth(t: float) -> NavState:
    pos = np.array([SPEED * t * math.cos(HEADING), SPEED * t * math.sin(HEADING), DEPTH])
    return NavState(position_ned=pos, quaternion=quaternion_from_euler(0.0, 0.0, HEADING),
                    velocity_body=np.array([SPEED, 0, 0, 0, 0, 0], dtype=float))


def straight_run(duration_s: float, usbl_delay: float = 0.05, seed: int = 3) -> list[Delivered]:
    """Every sample of a straight run, in delivery order (step 0 = the samples at t = 0)."""
    config = {
        "imu": {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02},
        "dvl": {"rate": 5.0, "noise": 0.003},
        "pressure": {"rate": 10.0, "noise": 50.0, "atmospheric": 101325.0},
        "usbl": {"rate": 1.0, "noise": 0.15, "delay": usbl_delay},
    }
    suite = SensorSuite(config, seed, 1025.0, 9.81, (48.39, -4.49))
    dt = PHYSICS_NS / 1e9
    out = []
    for n in range(round(duration_s * 1e9 / PHYSICS_NS) + 1):
        step = -(-n // SUBSTEPS)  # physics step n belongs to control step ceil(n / SUBSTEPS)
        for s in suite.sample(n, dt, truth(n * dt), np.zeros(3)):
            stamp = round(s.t * 1e9)  # the message stamp; the node's sample carries it as stamp / 1e9
            sample = dataclasses.replace(s, t=stamp / 1e9)
            out.append(Delivered(stamp, TOPIC_OF[type(s)], n * PHYSICS_NS, step, sample))
    return out


def lockstep_order(stream: list[Delivered]) -> list[Delivered]:
    """The order the lockstep estimator fuses them: step by step, each sorted by (stamp, topic rank)."""
    return sorted(stream, key=lambda d: (d.step, d.stamp_ns, RANK[d.topic]))


def lockstep_estimates(stream: list[Delivered], ekf: ConstantVelocityEkf) -> dict[int, np.ndarray]:
    """The lockstep estimator's state at each step stamp t_k (what the node publishes)."""
    out = {}
    by_step: dict[int, list[Delivered]] = {}
    for d in stream:
        by_step.setdefault(d.step, []).append(d)
    for k in range(max(by_step) + 1):
        batch = sorted(by_step.get(k, []), key=lambda d: (d.stamp_ns, RANK[d.topic]))
        ekf.process([d.sample for d in batch])
        ekf.predict_to(k * STEP_NS / 1e9)
        out[k * STEP_NS] = ekf.state()
    return out
