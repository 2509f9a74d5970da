"""An explicit --vehicle over a scenario reaches every node: one short bringup run of the whole graph.

(Moved from test_bringup_inputs.py, whose refusals are checked in-process: this one needs the graph.)
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import REPO

from auv_bringup.graph import ros_environment

pytestmark = pytest.mark.graph


def _bringup(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "auv_bringup.bringup", "--runs-dir", str(tmp / "runs"), "--name", "bad",
           "--no-progress", *args]
    return subprocess.run(cmd, env=ros_environment(), capture_output=True, text=True, timeout=120)


def test_explicit_vehicle_overrides_the_scenario_for_every_node(tmp_path):
    result = _bringup(tmp_path, "--scenario", "ibubble_current", "--vehicle", "jhurov", "--name", "jhu",
                      "--sim-time", "0.5", "--no-record")
    assert result.returncode in (0, 1), result.stderr
    run = tmp_path / "runs" / "jhu"
    config = run / "config"
    jhurov = REPO / "ros_ws/src/auv_common/config/vehicles/jhurov.yaml"
    assert (config / "vehicle.yaml").read_bytes() == jhurov.read_bytes()
    scenario = yaml.safe_load((config / "scenario.yaml").read_text())
    assert scenario["vehicle"] == str((config / "vehicle.yaml").resolve())
    assert scenario["environment"]["current"]["type"] == "gauss_markov"  # the scenario's water is kept
    params = yaml.safe_load((run / "params.yaml").read_text())
    for node in ("thrusters", "estimator"):
        assert params[f"/auv/{node}"]["ros__parameters"]["vehicle"] == str((config / "vehicle.yaml").resolve())
    assert params["/auv/simulator"]["ros__parameters"]["scenario"] == str((config / "scenario.yaml").resolve())
    assert "vehicle 'jhurov'" in (run / "logs" / "simulator.log").read_text()
    summary = yaml.safe_load((run / "summary.yaml").read_text())
    assert summary["vehicle"] == "jhurov" and not summary["crashed_nodes"]
