"""Figures of merit of a recorded run, read back from its bag (no rclpy needed).

Cross-track error is measured on the ground truth, not the estimate, so guidance and
estimation errors are not confused; the estimator is scored separately against the truth.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_common import frames
from auv_common.stamps import header_ns
from auv_guidance.metrics import cross_track_rms, depth_rms, position_rms
from auv_guidance.mission import Mission
from auv_guidance.track import Leg

TRUTH = "/auv/ground_truth/odometry"
ESTIMATE = "/auv/odometry/filtered"
STATUS = "/auv/mission/status"


def _ned(position) -> np.ndarray:
    return frames.enu_to_ned(np.array([position.x, position.y, position.z]))


def read_topics(bag_dir: Path, topics: tuple[str, ...]) -> dict[str, list]:
    """Decoded messages per topic, in log-time order."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, list] = defaultdict(list)
    with Reader(bag_dir) as reader:
        connections = [c for c in reader.connections if c.topic in topics]
        for conn, _t, raw in reader.messages(connections=connections):
            out[conn.topic].append(typestore.deserialize_cdr(raw, conn.msgtype))
    return out


def message_counts(bag_dir: Path) -> dict[str, int]:
    with Reader(bag_dir) as reader:
        return {c.topic: c.msgcount for c in reader.connections}


def mission_legs(mission: Mission, start_ned: np.ndarray) -> list[Leg]:
    points = [np.asarray(start_ned, float)] + [np.array([w.north, w.east, w.depth]) for w in mission.waypoints]
    return [Leg(points[i], points[i + 1]) for i in range(len(points) - 1)]


def analyse_bag(bag_dir: Path, mission: Mission, settle_distance: float | None = None) -> dict:
    data = read_topics(Path(bag_dir), (TRUTH, ESTIMATE, STATUS))
    truth = {header_ns(m): _ned(m.pose.pose.position) for m in data[TRUTH]}
    report: dict = {"message_counts": message_counts(Path(bag_dir))}
    if not truth:
        report.update(sim_time=0.0, mission_status="no data")
        return report
    stamps = sorted(truth)
    report["sim_time"] = round(stamps[-1] / 1e9, 3)

    status_by_stamp = {}
    for m in data[STATUS]:
        values = {kv.key: kv.value for kv in m.status[0].values}
        status_by_stamp[header_ns(m)] = (m.status[0].message, int(values["leg"]))
    if status_by_stamp:
        last = status_by_stamp[max(status_by_stamp)]
        report["mission_status"] = last[0]
        report["legs"] = len(mission.waypoints)
        done = [t for t, (state, _leg) in sorted(status_by_stamp.items()) if state == "completed"]
        report["mission_completed_at"] = round(done[0] / 1e9, 2) if done else None
        legs = mission_legs(mission, truth[min(status_by_stamp)])
        common = [t for t in stamps if t in status_by_stamp and status_by_stamp[t][0] == "active"]
        if common:
            positions = np.array([truth[t] for t in common])
            leg_index = np.array([status_by_stamp[t][1] for t in common])
            settle = mission.lookahead if settle_distance is None else settle_distance
            rms = float(cross_track_rms(positions, leg_index, legs, settle))
            report["cross_track_rms_straight"] = round(rms, 4) if np.isfinite(rms) else None  # None: no straight leg
    else:
        report["mission_status"] = "no status"

    estimate = {header_ns(m): _ned(m.pose.pose.position) for m in data[ESTIMATE]}
    paired = [t for t in stamps if t in estimate]
    if paired:
        est = np.array([estimate[t] for t in paired])
        tru = np.array([truth[t] for t in paired])
        report["estimator_horizontal_rms"] = round(float(position_rms(est, tru, horizontal=True)), 4)
        report["estimator_depth_rms"] = round(float(depth_rms(est, tru)), 4)
    return report
