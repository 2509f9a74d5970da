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

from auv_common import topics
from auv_common.accuracy import estimate_errors
from auv_common.bag import positions_ned, read_messages
from auv_common.finite import is_finite
from auv_common.lockstep import decode_manifest, fusion_order
from auv_common.nav_types import NavState
from auv_common.stamps import header_ns
from auv_common.topics import SENSOR_KEYS
from auv_common.vehicle import VehicleParams
from auv_estimation.ekf_config import ekf_config_from_params
from auv_estimation.filters import make_filter
from auv_estimation.sensor_messages import sample_from_message


@dataclass
class OfflineEstimate:
    stamps_ns: list[int]
    states: list[NavState]
    initialised: list[bool]


def reestimate(bag_dir: Path, vehicle: VehicleParams, ekf_params: dict | None = None,
               namespace: str = topics.DEFAULT_NAMESPACE) -> OfflineEstimate:
    """Run the filter over every recorded step; one state per step manifest.

    Each manifest lists the stamps of its samples per sensor key; the first finite recorded message
    of each (sensor, stamp) is the one fused, as the live node's lockstep join keeps it. Topics are
    looked up under the graph's namespace (bringup's --namespace).
    """
    sensor_topics = {key: topics.resolve(topics.SENSOR_TOPICS[key], namespace) for key in SENSOR_KEYS}
    step_topic = topics.resolve(topics.SIM_STEP, namespace)
    data = read_messages(Path(bag_dir), (*sensor_topics.values(), step_topic))
    ekf = make_filter(ekf_config_from_params(ekf_params or {}, vehicle, source="offline ekf parameters"))
    by_stamp: dict[tuple[str, int], object] = {}
    for key, topic in sensor_topics.items():
        for msg in data[topic]:
            if is_finite(msg):
                by_stamp.setdefault((key, header_ns(msg)), msg)
    result = OfflineEstimate([], [], [])
    manifests: dict[int, object] = {}
    for manifest in data[step_topic]:
        manifests.setdefault(header_ns(manifest), manifest)
    for t_ns, manifest in sorted(manifests.items()):
        listed = decode_manifest({kv.key: kv.value for kv in manifest.status[0].values}, SENSOR_KEYS)
        samples = [sample_from_message(key, by_stamp[(key, t)])
                   for t, _rank, key in fusion_order(listed, SENSOR_KEYS) if (key, t) in by_stamp]
        ekf.process(samples)
        ekf.predict_to(t_ns / 1e9)
        result.stamps_ns.append(t_ns)
        result.states.append(ekf.nav_state())
        result.initialised.append(ekf.initialised)
    return result


def truth_positions(bag_dir: Path, namespace: str = topics.DEFAULT_NAMESPACE) -> dict[int, np.ndarray]:
    topic = topics.resolve(topics.GROUND_TRUTH, namespace)
    return positions_ned(read_messages(Path(bag_dir), (topic,))[topic])


def recorded_estimate_positions(bag_dir: Path, namespace: str = topics.DEFAULT_NAMESPACE) -> dict[int, np.ndarray]:
    topic = topics.resolve(topics.ESTIMATE, namespace)
    return positions_ned(read_messages(Path(bag_dir), (topic,))[topic])


def errors_against_truth(estimate: OfflineEstimate, truth: dict[int, np.ndarray]) -> dict[str, float]:
    """Horizontal and depth RMS of an offline estimate (initialised steps) against the recorded ground truth."""
    positions = {t: s.position_ned for t, s, ok in zip(estimate.stamps_ns, estimate.states, estimate.initialised,
                                                       strict=True) if ok}
    return estimate_errors(positions, truth)
