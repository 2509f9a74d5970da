"""Mission supervision and mission control through the whole graph (bringup's GraphRun).

* ibubble_strong_current: saturation (WARN) then the 1 m cross-track corridor (ERROR, hold) trip;
* ibubble_depth_limit: the depth monitor trips on the 2.0-2.5 m glide (limit 2.3 m), the trip is on
  /auv/mission/status and /diagnostics, the vehicle surfaces keeping its heading, the run fails;
* the default scenario trips nothing (and the DVL outage only WARNs, so its run still passes);
* ibubble_pause_resume (commands in the scenario): two same-seed lockstep runs give identical bags;
* live: a malformed replacement is refused with its reason and the original mission completes after
  a pause / resume by service; a valid replacement is flown, then python -m auv_bringup.mission_control aborts.
"""

from __future__ import annotations

import math
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from conftest import RosProbe
from rosbags.rosbag2 import Reader

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.bag import read_messages as read_topics
from auv_common.rotations import euler_from_quaternion
from auv_common.stamps import header_ns

pytestmark = pytest.mark.graph

S = 1_000_000_000
STATUS = "/auv/mission/status"


def _run(tmp: Path, name: str, **kw) -> dict:
    return GraphRun(RunOptions(name=name, runs_dir=tmp, progress=False, engine="batch", **kw)).execute()


def _status(summary: dict) -> list:
    return read_topics(Path(summary["bag"]), (STATUS,))[STATUS]


def _bag_bytes(summary: dict) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(Path(summary["bag"])) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


def test_depth_limit_trips_surfaces_and_fails_the_run(tmp_path: Path) -> None:
    s = _run(tmp_path, "depth_limit", scenario="ibubble_depth_limit")
    assert s["error"] is None, s["error"]
    trips = s["monitor_trips"]
    assert [(t["monitor"], t["level"], t["action"]) for t in trips] == [("depth", "ERROR", "surface")]
    assert s["mission_status"] == "aborted" and s["ok"] is False and s["failed_monitors"]
    data = read_topics(Path(s["bag"]), (STATUS, "/diagnostics", "/auv/ground_truth/odometry"))
    states = {header_ns(m): m.status[0].message for m in data[STATUS]}
    t_trip = round(trips[0]["t"] * S)
    assert states[t_trip] == "surfacing" and states[t_trip - S // 10] == "active"
    events = [st.message for m in data["/diagnostics"] for st in m.status if st.name == "planner"]
    assert any(e.startswith("monitor depth tripped (surface)") for e in events)
    truth = {header_ns(m): m.pose.pose for m in data["/auv/ground_truth/odometry"]}
    depth_at_trip = -truth[t_trip].position.z
    assert depth_at_trip > 2.25  # the monitor watches the estimate (> 2.3 m); truth within its error
    final = truth[max(truth)]
    assert -final.position.z < 0.6  # surfaced (reference 0.3 m)
    q = final.orientation
    yaw_end = euler_from_quaternion([q.w, q.x, q.y, q.z])[2]
    q0 = truth[t_trip].orientation
    yaw_trip = euler_from_quaternion([q0.w, q0.x, q0.y, q0.z])[2]
    assert abs(math.remainder(yaw_end - yaw_trip, 2 * math.pi)) < math.radians(10.0)  # heading kept
    print(f"\ndepth limit: trip at {trips[0]['t']} s at {depth_at_trip:.2f} m; surfaced to {-final.position.z:.2f} m")


def test_strong_beam_current_saturates_and_leaves_the_corridor_then_holds(tmp_path: Path) -> None:
    s = _run(tmp_path, "strong", scenario="ibubble_strong_current")
    assert s["error"] is None, s["error"]
    trips = [(t["monitor"], t["level"], t["action"]) for t in s["monitor_trips"]]
    assert trips[:2] == [("saturation", "WARN", "warn"), ("cross_track", "ERROR", "hold")]
    assert s["mission_status"] == "holding" and s["ok"] is False
    t_hold = round(s["monitor_trips"][1]["t"] * S)
    data = read_topics(Path(s["bag"]), (STATUS, "/auv/guidance/reference"))
    states = {header_ns(m): m.status[0].message for m in data[STATUS]}
    assert all(state == "holding" for t, state in states.items() if t >= t_hold)
    refs = [m.pose.pose.position for m in data["/auv/guidance/reference"] if header_ns(m) >= t_hold + 5 * S]
    assert len({(p.x, p.y, p.z) for p in refs}) == 1  # one station once the surge reference has braked


def test_default_scenario_trips_no_monitor(tmp_path: Path) -> None:
    s = _run(tmp_path, "default")
    assert s["error"] is None and s["mission_status"] == "completed"
    assert s["monitor_trips"] == [] and s["ok"] is True


def test_dvl_outage_trips_the_sensor_timeout_as_a_warning(tmp_path: Path) -> None:
    s = _run(tmp_path, "dvl", scenario="ibubble_dvl_outage")
    assert s["error"] is None and s["mission_status"] == "completed"
    trips = s["monitor_trips"]
    assert [(t["monitor"], t["level"], t["action"]) for t in trips] == [("estimator", "WARN", "warn")]
    assert "no dvl measurement fused" in trips[0]["message"]
    assert 45.0 <= trips[0]["t"] <= 48.0  # 5 s timeout after the 40 s outage start, 1 Hz reports
    assert s["ok"] is True


def test_scheduled_pause_resume_is_reproducible(tmp_path: Path) -> None:
    runs = [_run(tmp_path, f"pause{i}", scenario="ibubble_pause_resume") for i in range(2)]
    for s in runs:
        assert s["error"] is None and s["mission_status"] == "completed" and s["ok"] is True
        assert s["estimator_horizontal_rms"] <= 0.5 and s["cross_track_rms_straight"] <= 0.3  # a clean stop
    states = {header_ns(m): m.status[0].message for m in _status(runs[0])}
    assert states[40 * S - S // 10] == "active" and states[40 * S] == "paused"
    assert states[60 * S - S // 10] == "paused" and states[60 * S] == "active"
    assert _bag_bytes(runs[0]) == _bag_bytes(runs[1])
    print(f"\npause/resume: completed at {runs[0]['mission_completed_at']} s")


class _Graph:
    """GraphRun.execute in a thread, so the test can act on the running graph."""

    def __init__(self, tmp: Path, name: str) -> None:
        self.run = GraphRun(RunOptions(name=name, runs_dir=tmp, progress=False, sim_time=220.0))
        self.summary: dict | None = None
        self.thread = threading.Thread(target=self._execute, daemon=True)
        self.thread.start()

    def _execute(self) -> None:
        self.summary = self.run.execute()

    def wait_sim(self, seconds: float, timeout: float = 600.0) -> None:
        deadline = time.monotonic() + timeout
        while self.run.sim_time_ns < seconds * S:
            assert self.thread.is_alive() and time.monotonic() < deadline, "graph ended or stuck"
            time.sleep(0.05)

    def result(self) -> dict:
        self.thread.join(timeout=900.0)
        assert self.summary is not None
        return self.summary


def _call(probe: RosProbe, name: str) -> str:
    return _trigger(probe, name)[1]


def _trigger(probe: RosProbe, name: str) -> tuple[bool, str]:
    from std_srvs.srv import Trigger

    client = probe.node.create_client(Trigger, f"/auv/planner/{name}")
    assert client.wait_for_service(timeout_sec=30.0)
    future = client.call_async(Trigger.Request())
    assert probe.spin_until(future.done, timeout=30.0)
    return future.result().success, future.result().message


def _path(points):
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg

    msg = PathMsg()
    msg.header.frame_id = "map"
    for x, y, z in points:
        pose = PoseStamped()
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
        msg.poses.append(pose)
    return msg


def test_live_pause_resume_and_a_refused_replacement_keep_the_original_mission(tmp_path: Path) -> None:
    from nav_msgs.msg import Path as PathMsg

    graph = _Graph(tmp_path, "live_refused")
    probe = RosProbe("live_test")
    try:
        pub = probe.node.create_publisher(PathMsg, "/auv/mission/replace", 10)
        graph.wait_sim(20.0)
        assert probe.spin_until(lambda: pub.get_subscription_count() >= 1, timeout=30.0)
        pub.publish(_path([(0.0, 5.0, -2.0), (5.0, 5.0, 1.5)]))  # z = +1.5: a way-point above the surface
        early = _trigger(probe, "resume")  # flying, not paused: refused, nothing queued
        graph.wait_sim(30.0)
        assert "queued" in _call(probe, "pause")
        twice = _trigger(probe, "pause")  # the queued pause already stops it
        graph.wait_sim(45.0)
        assert _trigger(probe, "resume")[0]
    finally:
        probe.close()
    s = graph.result()
    assert s["error"] is None, s["error"]
    assert s["mission_status"] == "completed" and s["ok"] is True
    data = read_topics(Path(s["bag"]), (STATUS, "/diagnostics"))
    refused = [st.message for m in data["/diagnostics"] for st in m.status
               if st.name == "planner" and "replacement refused" in st.message]
    assert len(refused) == 1 and "field 'waypoints[1].depth'" in refused[0]
    assert early == (False, "resume refused: mission active, not paused: nothing to resume")
    assert twice == (False, "pause refused: mission paused, not active: nothing to pause")
    rejected = [st.message for m in data["/diagnostics"] for st in m.status if st.name == "planner: input rejected"]
    assert rejected == ["~/resume: mission active, not paused: nothing to resume",
                        "~/pause: mission paused, not active: nothing to pause"]
    statuses = [(header_ns(m), m.status[0]) for m in data[STATUS]]
    assert {st.hardware_id for _, st in statuses} == {"default_survey"}  # the original mission throughout
    paused = [t for t, st in statuses if st.message == "paused"]
    assert paused and 30 * S <= paused[0] < 45 * S and paused[-1] + S // 10 >= 45 * S
    values = [{kv.key: kv.value for kv in st.values} for _, st in statuses]
    assert max(int(v["leg"]) for v in values) == int(values[-1]["legs"]) - 1  # every leg of the survey flown


def test_live_replacement_is_flown_then_mission_control_aborts(tmp_path: Path) -> None:
    graph = _Graph(tmp_path, "live_replace")
    graph.wait_sim(20.0)
    script = [sys.executable, "-m", "auv_bringup.mission_control"]
    done = subprocess.run([*script, "replace", "--point", "0", "5", "2", "--point", "-5", "5", "2"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    graph.wait_sim(120.0)  # the 2-way-point replacement completes well before
    aborted = subprocess.run([*script, "abort"], capture_output=True, text=True, timeout=120)
    assert aborted.returncode == 0, aborted.stderr
    again = subprocess.run([*script, "resume"], capture_output=True, text=True, timeout=120)
    assert again.returncode == 1 and "resume refused: mission " in again.stdout, again.stdout
    assert "an abort cannot be undone" in again.stdout, again.stdout  # surfacing or, already, aborted
    s = graph.result()
    assert s["error"] is None, s["error"]
    statuses = [(header_ns(m), m.status[0]) for m in _status(s)]
    names = [st.hardware_id for _, st in statuses]
    assert "default_survey (replaced)" in names
    replaced = [(t, st.message) for t, st in statuses if st.hardware_id == "default_survey (replaced)"]
    assert "completed" in [m for _, m in replaced]
    assert [m for _, m in replaced][-1] == "aborted"
    assert s["mission_status"] == "aborted" and s["ok"] is False
    abort_at = next(t for t, m in replaced if m == "surfacing")
    assert abort_at >= 120 * S
    # the bag holds both paths (and their markers), each stamped when it took effect
    data = read_topics(Path(s["bag"]), ("/auv/mission/path", "/auv/mission/markers"))
    paths = [(header_ns(m), [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in m.poses])
             for m in data["/auv/mission/path"]]
    assert [t for t, _ in paths] == [0, replaced[0][0]]
    assert paths[1][1] == [(0.0, 5.0, -2.0), (-5.0, 5.0, -2.0)]
    assert len(paths[0][1]) > 2
    assert [m.markers[0].header.stamp.sec for m in data["/auv/mission/markers"]] == [0, replaced[0][0] // S]
