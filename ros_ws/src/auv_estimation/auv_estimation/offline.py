"""Re-run the EKF core on a recorded bag, step for step as the live estimator node does.

Tuning an estimator on recorded data needs the filter to see exactly what it saw live: the
same samples, grouped by the simulator's step manifests, fused in the same order. With the
recorded parameters this reproduces the live `/auv/odometry/filtered` to the last bit; with
other parameters it shows what they would have given on the same data.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_common import frames
from auv_common.lockstep import decode_manifest, fusion_order
from auv_common.nav_types import NavState
from auv_common.stamps import header_ns
from auv_common.vehicle import VehicleParams
from auv_estimation.ekf import Ekf
from auv_estimation.ekf_config import ekf_config_from_params
from auv_estimation.sensor_messages import SENSOR_TOPICS, sample_from_message

STEP_TOPIC = "/auv/sim/step"
TRUTH_TOPIC = "/auv/ground_truth/odometry"
ESTIMATE_TOPIC = "/auv/odometry/filtered"




@dataclass
class OfflineEstimate:
    stamps_ns: list[int]
    states: list[NavState]
    initialised: list[bool]


def read_messages(bag_dir: Path, topics: tuple[str, ...]) -> dict[str, list]:
    """Decoded messages per topic, each in its recorded (publication) order."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, list] = {t: [] for t in topics}
    with Reader(bag_dir) as reader:
        connections = [c for c in reader.connections if c.topic in topics]
        for conn, _t, raw in reader.messages(connections=connections):
            out[conn.topic].append(typestore.deserialize_cdr(raw, conn.msgtype))
    return out


def reestimate(bag_dir: Path, vehicle: VehicleParams, ekf_params: dict | None = None) -> OfflineEstimate:
    """Run the filter over every recorded step; one state per step manifest.

    Each manifest lists the stamps of its samples; the first finite recorded message of each
    (topic, stamp) is the one fused, as the live node's lockstep join keeps it.
    """
    data = read_messages(Path(bag_dir), (*SENSOR_TOPICS, STEP_TOPIC))
    ekf = Ekf(ekf_config_from_params(ekf_params or {}, vehicle, source="offline ekf parameters"))
    by_stamp: dict[tuple[str, int], object] = {}
    for topic in SENSOR_TOPICS:
        for msg in data[topic]:
            if _finite(msg):
                by_stamp.setdefault((topic, header_ns(msg)), msg)
    result = OfflineEstimate([], [], [])
    manifests: dict[int, object] = {}
    for manifest in data[STEP_TOPIC]:
        manifests.setdefault(header_ns(manifest), manifest)
    for t_ns, manifest in sorted(manifests.items()):
        listed = decode_manifest({kv.key: kv.value for kv in manifest.status[0].values}, SENSOR_TOPICS)
        samples = [sample_from_message(topic, by_stamp[(topic, t)])
                   for t, _rank, topic in fusion_order(listed, SENSOR_TOPICS) if (topic, t) in by_stamp]
        ekf.process(samples)
        ekf.predict_to(t_ns / 1e9)
        result.stamps_ns.append(t_ns)
        result.states.append(ekf.nav_state())
        result.initialised.append(ekf.initialised)
    return result


def _finite(msg) -> bool:
    """Same refusal rule as the node: any non-finite number drops the message."""
    stack = [msg]
    while stack:
        item = stack.pop()
        for name in getattr(item, "__dataclass_fields__", {}):
            value = getattr(item, name)
            if isinstance(value, float) and not np.isfinite(value):
                return False
            if isinstance(value, np.ndarray) and value.dtype.kind == "f" and not np.all(np.isfinite(value)):
                return False
            if hasattr(value, "__dataclass_fields__"):
                stack.append(value)
    return True


def truth_positions(bag_dir: Path) -> dict[int, np.ndarray]:
    data = read_messages(Path(bag_dir), (TRUTH_TOPIC,))
    return {header_ns(m): frames.enu_to_ned(_xyz(m.pose.pose.position)) for m in data[TRUTH_TOPIC]}


def recorded_estimate_positions(bag_dir: Path) -> dict[int, np.ndarray]:
    data = read_messages(Path(bag_dir), (ESTIMATE_TOPIC,))
    return {header_ns(m): frames.enu_to_ned(_xyz(m.pose.pose.position)) for m in data[ESTIMATE_TOPIC]}


def _xyz(p) -> np.ndarray:
    return np.array([p.x, p.y, p.z], dtype=float)


def errors_against_truth(estimate: OfflineEstimate, truth: dict[int, np.ndarray]) -> dict[str, float]:
    """Horizontal and depth RMS of an offline estimate against the recorded ground truth."""
    pairs = [(s.position_ned, truth[t]) for t, s, ok in zip(estimate.stamps_ns, estimate.states,
                                                             estimate.initialised, strict=True) if ok and t in truth]
    est = np.array([p[0] for p in pairs])
    tru = np.array([p[1] for p in pairs])
    horizontal = float(np.sqrt(np.mean(np.sum((est[:, :2] - tru[:, :2]) ** 2, axis=1))))
    depth = float(np.sqrt(np.mean((est[:, 2] - tru[:, 2]) ** 2)))
    return {"horizontal_rms": horizontal, "depth_rms": depth, "samples": len(pairs)}
