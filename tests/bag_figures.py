"""Report figures recomputed straight from wire messages, for the report tests (test_run_report.py,
test_report_actuation.py): the test side's own arithmetic, never the report's code."""

from __future__ import annotations

import math

import numpy as np


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def rms(values) -> float:
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values**2)))


def thruster_figures(saturation: list, state: list, wrench: list, achieved: list) -> dict:
    """Saturation share, wrench force/torque error RMS (commanded vs achieved at the same stamp) and mean
    |delivered thrust|, from the JointState and WrenchStamped messages of one run."""
    commanded = {stamp_ns(m): m.wrench for m in wrench}
    force, torque = [], []
    for m in achieved:
        c = commanded.get(stamp_ns(m))
        if c is not None:
            force.append(math.dist((c.force.x, c.force.y, c.force.z), (m.wrench.force.x, m.wrench.force.y,
                                                                       m.wrench.force.z)))
            torque.append(math.dist((c.torque.x, c.torque.y, c.torque.z), (m.wrench.torque.x, m.wrench.torque.y,
                                                                           m.wrench.torque.z)))
    return {
        "saturation_fraction": float(np.mean([any(v > 0.5 for v in m.effort) for m in saturation])),
        "wrench_force_error_rms": rms(force),
        "wrench_torque_error_rms": rms(torque),
        "mean_abs_thrust": float(np.mean(np.abs([m.effort for m in state]))),
    }
