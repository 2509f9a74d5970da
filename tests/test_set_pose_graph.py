"""An operator's set_pose on a flying graph: a zero quaternion with a zero covariance is refused with the
field named on /diagnostics and the estimate flies on unharmed (applied, it wrecked the run: estimator
RMS 1.83 m against 0.038 m); a good pose (the truth, 10 cm sigma) is still applied.

The vehicle holds a station (`repro_ibubble_hold_2m`): a lockstep graph races ahead of the operator, so
the good pose reaches the estimator some steps after the truth it copies; on the moving survey a busy
machine made that seconds (1.07 m RMS from a stale, not a refused, pose). Holding still, a pose a few
steps old is still the truth.
"""

from __future__ import annotations

import signal
import threading
import time

import numpy as np
import pytest
from conftest import RosProbe
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.bag import positions_ned, read_messages
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import header_ns

pytestmark = pytest.mark.graph

S = 1_000_000_000


def _wait_sim(run: GraphRun, thread: threading.Thread, t_ns: int, timeout: float = 180.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and run.sim_time_ns < t_ns and thread.is_alive():
        thread.join(timeout=0.05)
    assert run.sim_time_ns >= t_ns, f"the graph did not reach {t_ns / S:g} s"


def test_a_bad_set_pose_is_refused_and_a_good_one_applies_on_a_flying_graph(tmp_path) -> None:
    run = GraphRun(RunOptions(name="set_pose", mission="repro_ibubble_hold_2m", sim_time=3600.0, runs_dir=tmp_path,
                              progress=False))
    summary: dict = {}
    thread = threading.Thread(target=lambda: summary.update(run.execute()))
    thread.start()
    probe = RosProbe("set_pose_probe")
    truth: list[Odometry] = []
    try:
        probe.node.create_subscription(Odometry, "/auv/ground_truth/odometry", truth.append, LOCKSTEP_QOS)
        pub = probe.node.create_publisher(PoseWithCovarianceStamped, "/auv/set_pose", 10)
        _wait_sim(run, thread, 10 * S)
        assert probe.spin_until(lambda: pub.get_subscription_count() >= 1 and truth, timeout=30.0)
        bad = PoseWithCovarianceStamped()
        bad.header.frame_id = "map"
        bad.pose.pose = truth[-1].pose.pose
        bad.pose.pose.orientation.x = bad.pose.pose.orientation.y = 0.0
        bad.pose.pose.orientation.z = bad.pose.pose.orientation.w = 0.0  # and the covariance all zero
        pub.publish(bad)
        bad_at = run.sim_time_ns
        _wait_sim(run, thread, bad_at + 10 * S)
        # the latest truth: drain the probe's queue until its newest sample is within 0.2 s of the graph's sim
        # time (a lockstep graph races ahead of a slow probe on a busy machine: a fixed short spin left it
        # seconds behind, and a pose seconds old is a wrong pose)
        assert probe.spin_until(lambda: run.sim_time_ns - header_ns(truth[-1]) <= S // 5, timeout=60.0)
        good = PoseWithCovarianceStamped()
        good.header.frame_id = "map"
        good.pose.pose = truth[-1].pose.pose
        for i, v in enumerate((0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4)):
            good.pose.covariance[7 * i] = v
        pub.publish(good)
        good_at = run.sim_time_ns
        _wait_sim(run, thread, good_at + 10 * S)
    finally:
        run.request_stop(signal.SIGINT)
        thread.join(timeout=180)
        probe.close()
    assert summary["error"] == "stopped by SIGINT", summary["error"]
    data = read_messages(run.bag_dir, ("/diagnostics", "/auv/odometry/filtered", "/auv/ground_truth/odometry"))
    events = [(header_ns(m), st.name, st.message) for m in data["/diagnostics"] for st in m.status[1:]
              if "set_pose" in st.message]
    refused = [e for e in events if e[1] == "estimator: input rejected"]
    applied = [e for e in events if e[1] == "estimator" and e[2].endswith(" applied")]
    assert len(refused) == 1 and refused[0][2].startswith("set_pose: pose.pose.orientation: not a unit quaternion")
    assert bad_at - S <= refused[0][0] <= good_at
    assert len(applied) == 1 and good_at - S <= applied[0][0] <= good_at + 10 * S
    estimate, true = (positions_ned(data[t]) for t in ("/auv/odometry/filtered", "/auv/ground_truth/odometry"))
    stamps = [t for t in sorted(set(estimate) & set(true)) if t >= 5 * S]
    error = np.array([estimate[t] - true[t] for t in stamps])
    horizontal = float(np.sqrt(np.mean(error[:, 0] ** 2 + error[:, 1] ** 2)))
    print(f"\nset_pose on a flying graph: estimator horizontal RMS {horizontal:.4f} m after 5 s")
    assert horizontal <= 0.15  # unharmed by the refused pose (applied it gave 1.83 m)
