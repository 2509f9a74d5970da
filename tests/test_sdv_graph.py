"""An SDV scenario through the whole ROS graph: `scripts/run_mission.sh --scenario sdv_turn_45` completes.

The scenario names its law (controller: sdv_dec) and the mission Chism's leading-track switching,
so this is the cross-track sliding-mode autopilot flying the 6-DOF SDV through simulator,
estimator, planner, controller and fin/propeller actuation, recorded and checked from the bag.
Bad combinations stop bringup before any node starts, with one line (checked in-process).
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import REPO, bringup_refusal

from auv_bringup.graph import ros_environment
from auv_common.bag import positions_ned, read_messages
from auv_guidance.mission import load_mission, mission_file
from auv_guidance.track import Leg

pytestmark = pytest.mark.graph

L = 17.4 * 0.3048


def _run(tmp: Path, name: str, *args: str, timeout: float = 900.0) -> subprocess.CompletedProcess:
    cmd = ["bash", str(REPO / "scripts/run_mission.sh"), "--runs-dir", str(tmp), "--name", name, "--no-progress",
           *args]
    return subprocess.run(cmd, env=ros_environment(), capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def turn_run(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("sdv_runs")
    result = _run(tmp, "sdv_turn_45", "--scenario", "sdv_turn_45", "--engine", "batch")
    assert result.returncode == 0, result.stderr[-3000:]
    return tmp / "sdv_turn_45"


def test_sdv_scenario_completes_through_the_graph(turn_run: Path) -> None:
    summary = yaml.safe_load((turn_run / "summary.yaml").read_text())
    assert summary["ok"] is True and summary["controller"] == "sdv_dec"
    assert summary["mission_status"] == "completed"
    messages = read_messages(turn_run / "bag", ["/auv/mission/status", "/auv/ground_truth/odometry",
                                                "/auv/actuators/command"])
    statuses = messages["/auv/mission/status"]
    reasons = {kv.value for m in statuses for kv in m.status[0].values if kv.key == "switch_reason"}
    assert "leading_track" in reasons  # Chism's monitor made the switch, in the graph too
    truth = positions_ned(messages["/auv/ground_truth/odometry"])
    done_ns = round(summary["mission_completed_at"] * 1e9)
    path = np.array([truth[t] for t in sorted(truth) if t <= done_ns])  # before the end-of-mission hold
    mission = load_mission(mission_file("sdv_turn_45"))
    corner, end = (wp.position_ned for wp in mission.waypoints)
    second = Leg(corner, end)
    start_side = math.copysign(1.0, second.cross_track(np.zeros(3)))
    after = np.array([second.cross_track(p) for p in path if second.along_track(p) > 0.0])
    overshoot = max(0.0, float(np.max(-start_side * after)))
    # 6-DOF alone: 0. Before the DEC observer was fed the fin servo's output (steering.servo_model) the
    # servo made the rudder limit-cycle here (1.0 m, 0.19 L); now 0.000 L (tests/test_sdv_graph_model.py
    # compares it with the model). The bound stays a loose safety net.
    assert overshoot < 0.3 * L
    assert np.max(np.abs(path[:, 2] - 10.0)) < 1.0  # the depth loop holds 10 m
    rudder = np.array([m.position[0] for m in messages["/auv/actuators/command"]])
    assert np.max(np.abs(rudder)) <= 0.4 + 1e-12 and np.max(np.abs(rudder)) > 0.05  # the rudder steered
    print(f"graph sdv_turn_45: completed at {summary['mission_completed_at']} s, overshoot {overshoot / L:.3f} L, "
          f"cross-track rms {summary['cross_track_rms_straight']} m")


@pytest.mark.parametrize(("args", "names"), [
    (("--scenario", "sdv_turn_45", "--controller", "pid"), ("pid", "fin-and-propeller")),
    (("--vehicle", "ibubble", "--mission", "sdv_turn_45"), ("sdv_turn_45.yaml", "'switching'", "leading_track")),
    (("--vehicle", "sdv", "--controller", "sdv_dec", "--mission", "default_survey"), ()),
])
def test_bad_sdv_combinations_stop_bringup(tmp_path: Path, args, names) -> None:
    if not names:  # a fin vehicle on a thruster mission with the SDV law is fine to start; only check it loads
        from auv_bringup.graph import GraphRun, RunOptions

        GraphRun(RunOptions(vehicle="sdv", controller="sdv_dec", mission="default_survey", runs_dir=tmp_path,
                            name="ok", progress=False))
        return
    line = bringup_refusal(tmp_path, "--name", "bad", *args)  # in-process: bringup's parser and checks
    for name in names:
        assert name in line, line


SDV_SCENARIOS = sorted(p.stem for p in (REPO / "ros_ws/src/auv_dynamics/config/scenarios").glob("sdv_*.yaml"))


def test_every_shipped_sdv_scenario_passes_bringup_checks(tmp_path: Path) -> None:
    """Law, vehicle, mission mode and monitor parameters agree for each shipped scenario (no node starts)."""
    from auv_bringup.graph import GraphRun, RunOptions

    assert len(SDV_SCENARIOS) == 13  # 12 of Chism's cases + the F7 chatter shown on purpose
    for name in SDV_SCENARIOS:
        run = GraphRun(RunOptions(scenario=name, runs_dir=tmp_path, name=name, progress=False))
        assert run.options.controller == "sdv_dec" and run.options.vehicle == "sdv"
        current = run.scenario.environment.current
        assert ("current" in name) == (current is not None and "0.6096" in repr(current))
