"""Fault scenarios through the whole five-node graph, recorded and read back from the bag.

(a) ibubble_thruster_failure: T3 (aft port, horizontal) dies at 30 s and the thruster node knows
    at once: with every setting at its default the survey completes within the foundation's bounds.
(a') ibubble_thruster_failure_late_report: the same fault at 36 s (early on the second leg), told at
    36.5 s. Until then the
    allocator still counts on T3, so the plant sees an unbalanced yaw moment (T3 carried ~13 N at
    0.528 m arm: ~7 N·m on 3.19 kg·m² of yaw inertia incl. added mass). That yaw kick is far
    outside the constant-velocity EKF's rate process noise (0.1 rad/s²/√Hz): that filter gated out
    every IMU sample from the report on and lost the heading (it needed ekf.process_noise r = 1.0). The
    inertial filter (default) takes the gyro as an input, so the kick is simply integrated: the
    run here uses every estimator setting at its default.
(b) ibubble_dvl_outage: the DVL is silent 40-100 s; the estimator dead-reckons on IMU + 1 Hz USBL,
    its error grows within its reported 3 sigma and both recover once the DVL is back.

Figures are printed (pytest -s) for the report: cross-track RMS, completion time, error levels.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.bag import read_messages as read_topics
from auv_common.stamps import header_ns

pytestmark = pytest.mark.graph

S = 1_000_000_000


def _values(status) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def test_a_dead_horizontal_thruster_reported_at_once_the_survey_completes_on_defaults(tmp_path: Path) -> None:
    options = RunOptions(name="thruster_failure", scenario="ibubble_thruster_failure", sim_time=160.0,
                         runs_dir=tmp_path, progress=False, engine="batch")
    s = GraphRun(options).execute()
    assert s["error"] is None, s["error"]
    assert s["mission_status"] == "completed" and s["ok"] is True
    assert s["cross_track_rms_straight"] <= 0.3
    assert s["estimator_horizontal_rms"] <= 0.5
    print(f"\nthruster failure (reported at once): cross-track RMS {s['cross_track_rms_straight']} m, "
          f"completed at {s['mission_completed_at']} s, estimator RMS {s['estimator_horizontal_rms']} m")
    data = read_topics(Path(s["bag"]), ("/auv/actuators/command",))
    t3 = list(data["/auv/actuators/command"][0].name).index("T3")
    command = {header_ns(m): m.effort[t3] for m in data["/auv/actuators/command"]}
    assert command[29_900_000_000] > 1.0  # T3 was working before
    assert all(v == 0.0 for t, v in command.items() if t >= 30 * S)


def test_a_dead_horizontal_thruster_reported_late_the_survey_still_completes(tmp_path: Path) -> None:
    options = RunOptions(name="thruster_failure_late", scenario="ibubble_thruster_failure_late_report",
                         sim_time=160.0, runs_dir=tmp_path, progress=False, engine="batch")
    s = GraphRun(options).execute()
    assert s["error"] is None, s["error"]
    assert s["mission_status"] == "completed" and s["ok"] is True
    assert s["cross_track_rms_straight"] <= 0.3
    print(f"\nthruster failure: cross-track RMS {s['cross_track_rms_straight']} m, "
          f"completed at {s['mission_completed_at']} s, estimator RMS {s['estimator_horizontal_rms']} m")

    data = read_topics(Path(s["bag"]), ("/auv/actuators/command", "/auv/actuators/state",
                                        "/auv/ground_truth/odometry", "/diagnostics"))
    names = list(data["/auv/actuators/command"][0].name)
    t3 = names.index("T3")
    command = {header_ns(m): m.effort[t3] for m in data["/auv/actuators/command"]}
    delivered = {header_ns(m): m.effort[t3] for m in data["/auv/actuators/state"]}
    # 36-36.5 s: not yet told, the node still commands T3 (more and more, to hold the heading) ...
    assert all(command[k * S // 10] > 10.0 for k in range(360, 365))
    # ... from the report on it commands exactly 0 N, and the motor model has decayed to ~0 in 0.2 s
    assert all(v == 0.0 for t, v in command.items() if t >= 36.5 * S)
    assert max(abs(v) for t, v in delivered.items() if t >= 36.7 * S) < 1e-6
    # The plant lost T3 at 36 s: the yaw rate kicks from < 3 °/s to > 30 °/s in the half second
    # the autopilot does not know (ground truth, base_link FLU).
    yaw_rate = {header_ns(m): abs(math.degrees(m.twist.twist.angular.z)) for m in data["/auv/ground_truth/odometry"]}
    assert max(v for t, v in yaw_rate.items() if 35 * S < t <= 36 * S) < 5.0
    assert max(v for t, v in yaw_rate.items() if 36 * S < t <= 37 * S) > 20.0
    # the simulator's own status (the first of its messages; events follow it) says what the plant has
    sim = {header_ns(m): _values(m.status[0]) for m in data["/diagnostics"] if m.status[0].name == "simulator"}
    assert sim[35 * S]["thruster_faults"] == "none" and sim[36 * S]["thruster_faults"] == "T3:dead"
    injected = [st.message for m in data["/diagnostics"] for st in m.status[1:] if header_ns(m) == 36 * S]
    assert any(text.startswith("injected fault: thruster T3 dead") for text in injected), injected
    node = [(header_ns(m), st) for m in data["/diagnostics"] for st in m.status if st.name == "thrusters"]
    event = [(t, st) for t, st in node if st.message.startswith("failed thrusters: T3")]
    assert event and event[0][0] == 36.5 * S
    assert _values(node[-1][1])["failed_thrusters"] == "T3" and _values(node[-1][1])["unactuated"] == "none"


def _window(t: np.ndarray, values: np.ndarray, start: float, end: float) -> np.ndarray:
    return values[(t >= start) & (t < end)]


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x * x)))


def test_a_dvl_outage_grows_the_estimator_error_which_recovers_after(tmp_path: Path) -> None:
    start, end = 40.0, 100.0
    s = GraphRun(RunOptions(name="dvl_outage", scenario="ibubble_dvl_outage", sim_time=160.0,
                            runs_dir=tmp_path, progress=False, engine="batch")).execute()
    assert s["error"] is None, s["error"]
    assert s["mission_status"] == "completed" and s["ok"] is True

    data = read_topics(Path(s["bag"]), ("/auv/dvl/twist", "/auv/ground_truth/odometry",
                                        "/auv/odometry/filtered", "/diagnostics"))
    dvl = [header_ns(m) / S for m in data["/auv/dvl/twist"]]
    assert not [t for t in dvl if start <= t < end]
    assert len(dvl) == 801 - 300  # 5 Hz for 160 s (t = 0 included) less the 60 s window
    assert min(t for t in dvl if t >= start) == pytest.approx(end)
    sim = [_values(st) for m in data["/diagnostics"] for st in m.status if st.name == "simulator"]
    assert sim[-1]["dvl_outage_suppressed"] == "300"

    truth = {header_ns(m): m.pose.pose.position for m in data["/auv/ground_truth/odometry"]}
    estimate = {header_ns(m): m.pose for m in data["/auv/odometry/filtered"]}
    stamps = sorted(set(truth) & set(estimate))
    t = np.array(stamps) / S
    error = np.array([math.hypot(estimate[k].pose.position.x - truth[k].x, estimate[k].pose.position.y - truth[k].y)
                      for k in stamps])
    sigma = np.array([math.sqrt(estimate[k].covariance[0] + estimate[k].covariance[7]) for k in stamps])
    before = _rms(_window(t, error, start - 15.0, start))  # settled at depth on the survey legs
    during = _window(t, error, start, end)
    after = _rms(_window(t, error, end + 25.0, end + 30.0))  # within 30 s of the DVL's return
    ratio = _window(t, error, start, end) / (3.0 * _window(t, sigma, start, end))
    print(f"\nDVL outage: horizontal error RMS before {before:.3f} m, during {_rms(during):.3f} m "
          f"(peak {during.max():.3f} m), {end + 25:g}-{end + 30:g} s {after:.3f} m; "
          f"error / 3 sigma during: max {ratio.max():.2f}, mean {ratio.mean():.2f}")
    assert _rms(during) > 2.0 * before and during.max() > 3.0 * before  # the error grows ...
    assert ratio.max() <= 1.0  # ... within the reported 3 sigma
    assert after < 2.0 * before and after < 0.5 * during.max()
