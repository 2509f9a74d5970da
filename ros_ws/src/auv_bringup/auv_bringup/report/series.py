"""A recorded run as time-series arrays (pure: rosbags + numpy): what the report's figures and metrics read.

Positions and attitudes are converted once to NED/FRD (the cores' frames) through auv_common.frames;
wrenches stay as recorded (base_link FLU), thrusts per thruster in the recorded joint order. Every
series is in log-time (= sim-time stamp) order, times in seconds from the bag's stamps.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auv_common import actuation, frames, topics
from auv_common.bag import read_messages
from auv_common.rotations import euler_from_quaternion
from auv_common.stamps import header_ns


@dataclass
class Track:
    """Stamped NED positions and NED/FRD Euler angles (roll, pitch, yaw) of one Odometry topic."""

    t: np.ndarray
    position: np.ndarray
    euler: np.ndarray
    sigma: np.ndarray  # 1-sigma of N, E, D from the pose covariance (0 where none was sent)


@dataclass
class Status:
    """The planner's mission status per step: state, active leg, switch reasons."""

    t: np.ndarray
    state: list[str]
    leg: np.ndarray


@dataclass
class Joints:
    """One JointState topic: names and, per stamp, its three arrays as sent (auv_common.actuation.JOINT_FIELD
    says which one carries an actuator of each kind: thrust N in effort, fin angle rad in position, shaft
    speed rad/s in velocity; a saturation topic carries 0/1 flags in effort). An array a message left empty
    is zeros."""

    t: np.ndarray
    names: list[str]
    effort: np.ndarray
    position: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def values(self, name: str, kind: str) -> np.ndarray:
        """The series of one actuator in its description's unit (N, rad, rpm), or an empty array if not sent."""
        if name not in self.names:
            return np.zeros(0)
        column = getattr(self, actuation.JOINT_FIELD[kind])[:, self.names.index(name)]
        return actuation.wire_value(kind, column)


@dataclass
class Wrenches:
    t: np.ndarray
    values: np.ndarray  # (n, 6): force x, y, z (N), torque x, y, z (N m), base_link FLU


@dataclass
class RunSeries:
    truth: Track
    estimate: Track
    reference: Track
    status: Status
    wrench: Wrenches
    wrench_achieved: Wrenches
    command: Joints
    delivered: Joints
    saturation: Joints
    path_ned: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # /mission/path poses

    @property
    def sim_time(self) -> float:
        return float(self.truth.t[-1]) if self.truth.t.size else 0.0


def _track(messages: list) -> Track:
    n = len(messages)
    t = np.array([header_ns(m) / 1e9 for m in messages], dtype=float)
    poses = [m.pose for m in messages]
    xyz = np.array([(c.pose.position.x, c.pose.position.y, c.pose.position.z) for c in poses], dtype=float)
    # frames.enu_to_ned permutes and negates the rows of a (3, n) array as it does a 3-vector: the same numbers
    pos = np.ascontiguousarray(frames.enu_to_ned(xyz.reshape(n, 3).T).T)
    euler = [euler_from_quaternion(frames.quat_enu_flu_to_ned_frd(np.array(
        [c.pose.orientation.w, c.pose.orientation.x, c.pose.orientation.y, c.pose.orientation.z], dtype=float)))
        for c in poses]
    cov = np.array([c.covariance for c in poses], dtype=float).reshape(n, 36)
    # ENU (x east, y north, z up) diagonal of the 6x6 (flat 7, 0, 14) -> N, E, D variances
    sigma = np.sqrt(np.clip(cov[:, [7, 0, 14]], 0.0, None))
    return Track(t, pos, np.array(euler, dtype=float).reshape(n, 3), sigma)


def _status(messages: list) -> Status:
    t, state, leg = [], [], []
    for m in messages:
        values = {kv.key: kv.value for kv in m.status[0].values}
        t.append(header_ns(m) / 1e9)
        state.append(m.status[0].message)
        leg.append(int(values.get("leg", -1)))
    return Status(np.array(t, dtype=float), state, np.array(leg, dtype=int))


def _joints(messages: list) -> Joints:
    names = list(messages[0].name) if messages else []
    t = np.array([header_ns(m) / 1e9 for m in messages], dtype=float)
    # the decoded efforts are float64 arrays already: stacked as they are (a list of their numpy scalars is slow)
    shape = (len(messages), len(names))

    def stacked(key: str) -> np.ndarray:
        rows = [np.asarray(getattr(m, key), dtype=float) for m in messages]
        return np.array([r if r.size else np.zeros(len(names)) for r in rows], dtype=float).reshape(shape)

    return Joints(t, names, stacked("effort"), stacked("position"), stacked("velocity"))


def _wrenches(messages: list) -> Wrenches:
    t = np.array([header_ns(m) / 1e9 for m in messages], dtype=float)
    values = np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                        m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] for m in messages], dtype=float)
    return Wrenches(t, values.reshape(len(messages), 6))


def read_series(bag_dir: str | Path, namespace: str = topics.DEFAULT_NAMESPACE) -> RunSeries:
    """Every series the report draws, for the vehicle in `namespace`."""
    names = {key: topics.resolve(topic, namespace) for key, topic in (
        ("truth", topics.GROUND_TRUTH), ("estimate", topics.ESTIMATE), ("reference", topics.REFERENCE),
        ("status", topics.MISSION_STATUS), ("wrench", topics.WRENCH), ("achieved", topics.WRENCH_ACHIEVED),
        ("command", topics.ACTUATOR_COMMAND), ("delivered", topics.ACTUATOR_STATE),
        ("saturation", topics.ACTUATOR_SATURATION), ("path", topics.MISSION_PATH))}
    data = read_messages(Path(bag_dir), names.values())
    got = {key: data[topic] for key, topic in names.items()}
    path = [frames.enu_to_ned(np.array([p.pose.position.x, p.pose.position.y, p.pose.position.z], dtype=float))
            for p in (got["path"][-1].poses if got["path"] else [])]
    return RunSeries(
        truth=_track(got["truth"]), estimate=_track(got["estimate"]), reference=_track(got["reference"]),
        status=_status(got["status"]), wrench=_wrenches(got["wrench"]), wrench_achieved=_wrenches(got["achieved"]),
        command=_joints(got["command"]), delivered=_joints(got["delivered"]), saturation=_joints(got["saturation"]),
        path_ned=np.array(path, dtype=float).reshape(len(path), 3),
    )
