"""Figures of merit of a recorded run, read back from its bag (no rclpy needed).

Cross-track error is measured on the ground truth, not the estimate, so guidance and
estimation errors are not confused; the estimator is scored separately against the truth.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from auv_common import topics
from auv_common.accuracy import estimate_errors
from auv_common.bag import message_counts, positions_ned, read_messages
from auv_common.events import events_from_messages
from auv_common.stamps import header_ns
from auv_guidance.leg_cross_track import cross_track_rms
from auv_guidance.mission import Mission
from auv_guidance.track import Leg


def mission_legs(mission: Mission, start_ned: np.ndarray) -> list[Leg]:
    points = [np.asarray(start_ned, float)] + [np.array([w.north, w.east, w.depth]) for w in mission.waypoints]
    return [Leg(points[i], points[i + 1]) for i in range(len(points) - 1)]


def bag_namespaces(bag_dir: Path) -> list[str]:
    """The vehicle namespaces a bag holds (the prefix of each recorded ground-truth topic), sorted.

    '/auv/ground_truth/odometry' -> 'auv'; a fleet bag gives one namespace per vehicle ('auv1', 'auv2').
    """
    suffix = "/" + topics.GROUND_TRUTH
    recorded = message_counts(Path(bag_dir))
    return sorted(t[1:-len(suffix)] for t in recorded if t.endswith(suffix) and len(t) > len(suffix))


def run_config_file(bag_dir: Path, namespace: str, name: str, fleet: bool) -> Path:
    """A file the run folder around a bag keeps of its run (config/mission.yaml, config/vehicle.yaml;
    config/<namespace>/ for a fleet run)."""
    config = Path(bag_dir).resolve().parent / "config"
    return config / namespace / name if fleet else config / name


def monitor_trips(status_messages: list) -> list[dict]:
    """The supervision trips a run's mission/status messages carry (entries after the mission's own)."""
    trips = []
    for m in status_messages:
        for st in m.status[1:]:
            if st.name.startswith("monitor "):
                values = {kv.key: kv.value for kv in st.values}
                trips.append({"t": round(header_ns(m) / 1e9, 3), "monitor": st.name.removeprefix("monitor "),
                              "level": values.get("level", ""), "action": values.get("action", ""),
                              "message": st.message})
    return trips


def run_events(bag_dir: Path) -> dict:
    """The run's events from its /diagnostics (auv_common.events): `events` (sim time order) and how many
    more there were than a summary lists (`events_not_listed`)."""
    log = events_from_messages(read_messages(Path(bag_dir), (topics.DIAGNOSTICS,))[topics.DIAGNOSTICS])
    return {"events": log.summary(), "events_not_listed": log.dropped}


def analyse_bag(bag_dir: Path, mission: Mission, settle_distance: float | None = None,
                namespace: str = topics.DEFAULT_NAMESPACE) -> dict:
    """The run's figures of merit; topics are looked up under the graph's namespace (bringup's --namespace)."""
    truth_topic, estimate_topic, status_topic = (topics.resolve(t, namespace) for t in
                                                 (topics.GROUND_TRUTH, topics.ESTIMATE, topics.MISSION_STATUS))
    data = read_messages(Path(bag_dir), (truth_topic, estimate_topic, status_topic))
    truth = positions_ned(data[truth_topic])
    report: dict = {"message_counts": message_counts(Path(bag_dir))}
    if not truth:
        report.update(sim_time=0.0, mission_status="no data")
        return report
    stamps = sorted(truth)
    report["sim_time"] = round(stamps[-1] / 1e9, 3)

    status_by_stamp = {}
    for m in data[status_topic]:
        values = {kv.key: kv.value for kv in m.status[0].values}
        if "leg" not in values:  # "waiting for a valid estimate"
            continue
        status_by_stamp[header_ns(m)] = (m.status[0].message, int(values["leg"]))
    report["monitor_trips"] = monitor_trips(data[status_topic])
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

    estimate = positions_ned(data[estimate_topic])
    errors = estimate_errors(estimate, truth)
    if errors["samples"]:
        report["estimator_horizontal_rms"] = round(errors["horizontal_rms"], 4)
        report["estimator_depth_rms"] = round(errors["depth_rms"], 4)
    return report
