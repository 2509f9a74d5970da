"""The run report (report.html + metrics.json) and the viewer topics (/tf, mission markers) of a recorded run.

One 40 s lockstep run (two leg switches, straight legs flown) is recorded with the report on; every
metric is then recomputed here from the raw bag messages (rosbags Reader, ENU as on the wire, own
geometry), not through the report's code, and every figure is checked to be a real picture.
"""

from __future__ import annotations

import base64
import io
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from bag_figures import thruster_figures
from conftest import REPO
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_bringup.graph import GraphRun, RunOptions, ros_environment

pytestmark = pytest.mark.graph

SIM_TIME = 40.0
MISSION = REPO / "ros_ws/src/auv_guidance/config/missions/default_survey.yaml"
LAYOUT = REPO / "ros_ws/src/auv_common/config/foxglove/auv_layout.json"
FIGURES = ("plan_view", "depth", "track_errors", "estimator_error", "attitude", "wrench", "thrusters")
RUN_FIGURES = {"run", "vehicle", "mission", "controller", "seed", "mode", "ok", "error", "wall_time",
               "real_time_factor"}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    runs = tmp_path_factory.mktemp("report_runs")
    summary = GraphRun(RunOptions(name="report", sim_time=SIM_TIME, runs_dir=runs, progress=False,
                                  report=True, engine="batch")).execute()
    assert summary["error"] is None, summary["error"]
    return summary, runs / "report"


def _raw(bag: Path) -> dict[str, list]:
    """Every message of the bag decoded with the Jazzy type store, per topic, with its log time."""
    store = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, list] = {}
    with Reader(bag) as reader:
        for conn, t, data in reader.messages():
            out.setdefault(conn.topic, []).append((t, store.deserialize_cdr(data, conn.msgtype)))
    return out


def _ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _xyz(msg) -> np.ndarray:
    p = msg.pose.pose.position
    return np.array([p.x, p.y, p.z])


def _rms(values) -> float:
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values**2)))


def _expected_metrics(bag: Path) -> dict:
    """The report's figures, computed straight from the wire messages (map ENU, z up)."""
    raw = _raw(bag)
    truth = {_ns(m): _xyz(m) for _t, m in raw["/auv/ground_truth/odometry"]}
    est_msgs = {_ns(m): m for _t, m in raw["/auv/odometry/filtered"]}
    ref = {_ns(m): _xyz(m) for _t, m in raw["/auv/guidance/reference"]}
    status = [(_ns(m), m.status[0].message, int({kv.key: kv.value for kv in m.status[0].values}["leg"]))
              for _t, m in raw["/auv/mission/status"]]
    mission = yaml.safe_load(MISSION.read_text())
    start = truth[status[0][0]]
    points = [start[:2]] + [np.array([w["x"], w["y"]]) for w in mission["waypoints"]]
    legs = []
    for a, b in zip(points[:-1], points[1:], strict=True):
        length = float(np.hypot(*(b - a)))
        d = (b - a) / length if length > 0 else np.array([0.0, 1.0])
        legs.append((a, d, np.array([d[1], -d[0]]), length))  # start, direction, right normal, length
    straight, cross_all, along_all, depth_all = [], [], [], []
    for t, state, leg in status:
        if state != "active" or t not in truth:
            continue
        a, d, right, length = legs[leg]
        p = truth[t]
        if leg >= 1 and length > 0 and mission["lookahead"] <= d @ (p[:2] - a) <= length:
            straight.append(right @ (p[:2] - a))
        if t in ref:
            depth_all.append(-(p[2] - ref[t][2]))
            if leg >= 1:
                cross_all.append(right @ (p[:2] - a))
                along_all.append(d @ (ref[t][:2] - p[:2]))
    horizontal, vertical, inside = [], [], []
    for t, m in est_msgs.items():
        if t not in truth:
            continue
        e = _xyz(m) - truth[t]
        horizontal.append(np.hypot(e[0], e[1]))
        vertical.append(e[2])
        sigma = np.sqrt(np.array(m.pose.covariance)[[0, 7, 14]])
        if np.all(sigma > 0):
            inside.append(bool(np.all(np.abs(e) <= 3 * sigma)))
    thrusters = thruster_figures(*([m for _t, m in raw[f"/auv/{topic}"]] for topic in (
        "actuators/saturation", "actuators/state", "control/wrench", "control/wrench_achieved")))
    completed = [t for t, state, _leg in status if state == "completed"]
    trips = []  # supervision trips: the status entries named "monitor <name>" after the mission's own
    for _t, m in raw["/auv/mission/status"]:
        for st in m.status[1:]:
            if st.name.startswith("monitor "):
                kv = {v.key: v.value for v in st.values}
                trips.append({"t": round(_ns(m) / 1e9, 3), "monitor": st.name[len("monitor "):],
                              "level": kv.get("level", ""), "action": kv.get("action", ""), "message": st.message})
    return {
        "sim_time": max(truth) / 1e9,
        "mission_status": status[-1][1],
        "legs": len(mission["waypoints"]),
        "mission_completed_at": round(completed[0] / 1e9, 2) if completed else None,
        "cross_track_rms_straight": _rms(straight),
        "estimator_horizontal_rms": _rms(horizontal),
        "estimator_depth_rms": _rms(vertical),
        "cross_track_max_abs": float(np.max(np.abs(cross_all))),
        "along_track_rms": _rms(along_all),
        "depth_tracking_rms": _rms(depth_all),
        "estimator_within_3sigma": float(np.mean(inside)),
        **thrusters,
        "message_counts": {topic: len(messages) for topic, messages in raw.items()},
        "monitor_trips": trips,
        "events": _expected_events(raw["/diagnostics"]),
        "events_not_listed": 0,
    }


def _expected_events(diagnostics: list) -> list[dict]:
    """(t, node, level) of every event: statuses after a message's first, and each node's own level changes
    not explained by an event of its own in the same message (auv_common/events.py's rules, recomputed)."""
    names = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
    levels: dict[str, int] = {}
    out = []
    for _t, m in diagnostics:
        t = round(_ns(m) / 1e9, 3)
        own, rest = m.status[0], m.status[1:]
        before, levels[own.name] = levels.get(own.name), own.level
        if before is not None and before != own.level and not any(st.hardware_id == own.name for st in rest):
            out.append({"t": t, "node": own.name, "level": names[own.level]})
        out += [{"t": t, "node": st.hardware_id, "level": names[st.level]} for st in rest]
    return out


def _check_metrics(metrics: dict, expected: dict) -> None:
    for key, value in expected.items():
        if key == "events":  # the messages' wording is events.py's; when, who and how bad are checked here
            assert [{k: e[k] for k in ("t", "node", "level")} for e in metrics[key]] == value
        elif isinstance(value, float):
            assert metrics[key] == pytest.approx(value, abs=1e-4), key  # the report rounds to 4 decimals
        else:
            assert metrics[key] == value, key


def test_every_metric_equals_an_independent_computation_from_the_bag(run):
    summary, run_dir = run
    metrics = json.loads((run_dir / "metrics.json").read_text())
    expected = _expected_metrics(run_dir / "bag")
    assert set(metrics) == set(expected) | RUN_FIGURES, "a metric the test does not recompute"
    _check_metrics(metrics, expected)
    # the run flew the case the figures are about: two leg switches, straight legs, a live estimator
    assert metrics["sim_time"] == pytest.approx(SIM_TIME)
    assert metrics["cross_track_rms_straight"] is not None and metrics["along_track_rms"] > 0.0
    assert 0.0 < metrics["estimator_within_3sigma"] <= 1.0
    # the summary quotes the same figures, and points at the page
    for key in expected:
        if key != "message_counts":
            assert summary[key] == metrics[key], key
    assert summary["report"] == str(run_dir / "report.html")
    assert metrics["wall_time"] == summary["wall_time"] and metrics["ok"] == summary["ok"]


def _png_images(page: str) -> list[bytes]:
    return [base64.b64decode(m) for m in re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)]


def test_report_page_is_self_contained_and_every_figure_is_a_real_picture(run):
    from matplotlib.image import imread

    _summary, run_dir = run
    page = (run_dir / "report.html").read_text()
    assert "<script" not in page and "http://" not in page and "https://" not in page
    for stem in FIGURES:
        assert f'<figure id="{stem}">' in page, stem
    images = _png_images(page)
    assert len(images) == len(FIGURES)
    for stem, png in zip(FIGURES, images, strict=True):
        assert png.startswith(b"\x89PNG\r\n\x1a\n"), stem
        assert len(png) > 20_000, f"{stem}: {len(png)} bytes is too small for a drawn figure"
        pixels = imread(io.BytesIO(png))[:, :, :3]
        assert pixels.shape[0] >= 300 and pixels.shape[1] >= 600, stem
        assert pixels.std() > 0.05, f"{stem}: almost uniform"
        coloured = np.mean(np.ptp(pixels, axis=2) > 0.2)  # traces are coloured; axes and text are grey
        assert coloured > 0.002, f"{stem}: no coloured trace ({coloured:.4f} of the pixels)"


def test_tf_in_the_bag_deserialises_and_matches_the_ground_truth_and_the_estimate(run):
    _summary, run_dir = run
    raw = _raw(run_dir / "bag")
    transforms: dict[tuple[int, str], object] = {}
    assert len(raw["/tf"]) == round(SIM_TIME * 10) + 1  # one message per step, holding both transforms
    for t_log, message in raw["/tf"]:
        assert [tf.child_frame_id for tf in message.transforms] == ["base_link", "base_link_estimated"]
        for tf in message.transforms:
            assert tf.header.frame_id == "map"
            assert _ns(tf) == t_log
            transforms[(_ns(tf), tf.child_frame_id)] = tf.transform
    for topic, child in (("/auv/ground_truth/odometry", "base_link"), ("/auv/odometry/filtered",
                                                                        "base_link_estimated")):
        odometry = raw[topic]
        assert len(odometry) == round(SIM_TIME * 10) + 1
        for _t, m in odometry:
            tf = transforms.pop((_ns(m), child))
            p, q = m.pose.pose.position, m.pose.pose.orientation
            assert (tf.translation.x, tf.translation.y, tf.translation.z) == (p.x, p.y, p.z)
            assert (tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w) == (q.x, q.y, q.z, q.w)
    assert not transforms, "a /tf transform with no odometry behind it"


def test_mission_markers_draw_the_recorded_path(run):
    _summary, run_dir = run
    raw = _raw(run_dir / "bag")
    ((_t, path),) = raw["/auv/mission/path"]
    ((_t, markers),) = raw["/auv/mission/markers"]
    waypoints = [(s.pose.position.x, s.pose.position.y, s.pose.position.z) for s in path.poses]
    line = markers.markers[0]
    assert line.type == 4 and line.header.frame_id == "map"  # LINE_STRIP
    assert [(p.x, p.y, p.z) for p in line.points] == waypoints
    spheres = [m for m in markers.markers if m.type == 2]
    assert [(m.pose.position.x, m.pose.position.y, m.pose.position.z) for m in spheres] == waypoints
    assert [m.text for m in markers.markers if m.type == 9] == [f"WP{i}" for i in range(1, len(waypoints) + 1)]


def test_foxglove_layout_shows_topics_and_frames_the_bag_has(run):
    _summary, run_dir = run
    layout = json.loads(LAYOUT.read_text())
    raw = _raw(run_dir / "bag")
    children = {tf.child_frame_id for _t, m in raw["/tf"] for tf in m.transforms}
    panels = layout["configById"]
    scene = next(c for key, c in panels.items() if key.startswith("3D!"))
    assert scene["followTf"] in children
    assert set(scene["topics"]) <= set(raw)
    plotted = {p["value"].split(".")[0] for key, c in panels.items() if key.startswith("Plot!") for p in c["paths"]}
    assert plotted <= set(raw) and len(plotted) >= 3
    ids = set(re.findall(r'"([^"]+![^"]+)"', json.dumps(layout["layout"])))
    assert ids == set(panels)  # every panel is placed, none missing


def test_report_script_rewrites_the_same_metrics_from_the_bag_alone(run, tmp_path):
    _summary, run_dir = run
    out = tmp_path / "again"
    result = subprocess.run([sys.executable, "-m", "auv_bringup.report_cli", str(run_dir / "bag"), "--out", str(out),
                             "--json"], env=ros_environment(), capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    printed = json.loads(result.stdout)
    written = json.loads((out / "metrics.json").read_text())
    assert printed == written
    _check_metrics(written, _expected_metrics(run_dir / "bag"))
    assert len(_png_images((out / "report.html").read_text())) == len(FIGURES)

    table = subprocess.run([sys.executable, "-m", "auv_bringup.report_cli", str(run_dir / "bag"), "--out",
                            str(tmp_path / "table")], env=ros_environment(), capture_output=True, text=True,
                           timeout=120)
    assert table.returncode == 0, table.stderr
    assert re.search(r"^cross-track RMS \(straight legs\)\s+\d", table.stdout, re.M)
    assert not table.stdout.lstrip().startswith("{")


def test_report_script_refuses_a_folder_that_is_no_bag(tmp_path):
    result = subprocess.run([sys.executable, "-m", "auv_bringup.report_cli", str(tmp_path)], env=ros_environment(),
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and str(tmp_path) in result.stderr


def test_summary_table_is_short_and_readable():
    from auv_bringup.report.table import summary_table

    summary = {"run": "r1", "mission_status": "completed", "sim_time": 160.0, "cross_track_rms_straight": 0.0412,
               "error": None, "crashed_nodes": {}, "ok": True, "message_counts": {"/clock": 3}, "exit_codes": {}}
    lines = summary_table(summary).splitlines()
    assert lines == ["run                              r1", "mission status                   completed",
                     "sim time                         160 s", "cross-track RMS (straight legs)  0.0412 m",
                     "ok                               yes"]
