"""The batch engine flies the multi-process graph's run: the same bag, byte for byte, and the same summary.

Each case runs twice with the same scenario and seed, once as five processes over DDS and once on
the batch engine (the same nodes in bringup's process on an in-process bus). bag.mcap and
metadata.yaml must be equal byte for byte, and so must every figure of the summary that is not a
wall-clock time or a process id. The cases span what the bus must carry like DDS: the default
survey, an SDV turn with leading-track switching, a thruster failure with a DVL outage, scheduled
law swaps, a paused and resumed mission, and a fleet of two vehicles on one simulator.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from auv_bringup.graph import GraphRun, RunOptions

pytestmark = pytest.mark.graph

# Summary keys that describe how the run was executed, not what it computed.
EXECUTION_KEYS = {"run", "engine", "exit_codes", "release_wall_time", "release_since_process_start", "stop_signals",
                  "pids", "config", "wall_time", "wall_time_total", "real_time_factor", "bag", "report",
                  "shutdown_errors", "crashed_nodes"}
ROBUST_FILTER_ON_IBUBBLE = {"robust_filter.kp.x": 0.4, "robust_filter.kp.y": 0.4, "robust_filter.kp.z": 0.4,
                            "robust_filter.level.kp": 10.0, "robust_filter.level.kd": 5.0}


def _scenario(tmp: Path, name: str, **fields) -> str:
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"name": name, "description": f"batch engine case {name}", "vehicle": "ibubble",
                                    "mission": "default_survey", "seed": 1, **fields}))
    return str(path)


def _cases(tmp: Path) -> dict[str, dict]:
    return {
        "default_survey": {"sim_time": 30.0},
        "sdv_leading_track": {"scenario": "sdv_turn_45", "sim_time": 60.0},
        "thruster_failure_dvl_outage": {"scenario": _scenario(
            tmp, "faults", duration=40.0,
            faults={"thrusters": [{"thruster": "T3", "mode": "dead", "at": 12.0, "reported_after": 0.0}],
                    "sensor_outages": [{"sensor": "dvl", "start": 15.0, "end": 30.0}]})},
        "law_swap": {"scenario": _scenario(tmp, "swap", duration=30.0,
                                           control={"law_schedule": ["roc@10", "robust_filter@20"]}),
                     "extra_parameters": {"controller": dict(ROBUST_FILTER_ON_IBUBBLE)}},
        "pause_resume": {"scenario": _scenario(tmp, "pause", duration=30.0,
                                               commands=[{"command": "pause", "at": 8.0},
                                                         {"command": "resume", "at": 16.0}])},
        "fleet": {"fleet": "ibubble_jhurov", "sim_time": 20.0},
    }


def _fly(tmp: Path, case: str, engine: str) -> dict:
    options = RunOptions(name=f"{case}_{engine}", runs_dir=tmp, progress=False, engine=engine,
                         **_cases(tmp)[case])
    return GraphRun(options).execute()


@pytest.mark.parametrize("case", ["default_survey", "sdv_leading_track", "thruster_failure_dvl_outage", "law_swap",
                                  "pause_resume", "fleet"])
def test_batch_bag_is_byte_identical_to_the_multi_process_graph(tmp_path, case):
    graph = _fly(tmp_path, case, "processes")
    batch = _fly(tmp_path, case, "batch")
    assert graph["error"] is None and batch["error"] is None, (graph["error"], batch["error"])
    assert batch["engine"] == "batch" and graph["engine"] == "processes"
    assert sum(graph["message_counts"].values()) > 100
    for name in ("bag.mcap", "metadata.yaml"):
        ours, theirs = (Path(s["bag"]) / name for s in (batch, graph))
        assert ours.read_bytes() == theirs.read_bytes(), f"{case}: {name} differs between the engines"
    computed = {k: v for k, v in batch.items() if k not in EXECUTION_KEYS}
    assert computed == {k: v for k, v in graph.items() if k not in EXECUTION_KEYS}


def test_batch_run_names_a_crashed_node_and_keeps_the_bag(tmp_path, monkeypatch):
    """A node's exception on the bus is that node's crash: exit figures name it, the bag up to it is kept."""
    from auv_control.controller_node import ControllerNode

    original = ControllerNode._compute

    def failing(self):  # noqa: ANN001, ANN202
        if self.join.expected_ns >= 5_000_000_000:
            raise RuntimeError("law blew up")
        original(self)

    monkeypatch.setattr(ControllerNode, "_compute", failing)
    summary = GraphRun(RunOptions(name="crash", runs_dir=tmp_path, progress=False, engine="batch",
                                  sim_time=20.0)).execute()
    assert summary["ok"] is False
    assert summary["crashed_nodes"] == {"controller": 1}
    assert summary["exit_codes"] == {"simulator": 0, "thrusters": 0, "estimator": 0, "planner": 0, "controller": 1}
    assert "controller" in summary["error"] and "law blew up" in summary["error"]
    assert 4.9 <= summary["sim_time"] <= 5.1
    assert "law blew up" in (tmp_path / "crash" / "logs" / "controller.log").read_text()


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_a_batch_run_between_deliveries_with_a_finalised_bag(tmp_path, sig, code):
    """bringup --engine batch stopped by SIGINT/SIGTERM: 130/143, summary names the signal, the bag is readable."""
    from rosbags.rosbag2 import Reader

    from auv_bringup.graph import ros_environment

    cmd = [sys.executable, "-m", "auv_bringup.bringup", "--engine", "batch", "--runs-dir", str(tmp_path),
           "--name", "stop", "--no-progress", "--no-report", "--sim-time", "100000"]
    proc = subprocess.Popen(cmd, env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    bag = tmp_path / "stop" / "bag" / "bag.mcap"
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline and (not bag.is_file() or bag.stat().st_size < 200_000):
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        time.sleep(0.1)
    proc.send_signal(sig)
    _out, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err[-2000:]
    summary = yaml.safe_load((tmp_path / "stop" / "summary.yaml").read_text())
    assert summary["signal"] == signal.Signals(sig).name and summary["error"] == f"stopped by {summary['signal']}"
    assert 0.0 < summary["sim_time"] < 100000.0
    with Reader(tmp_path / "stop" / "bag") as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/clock"] >= 10 and counts["/auv/odometry/filtered"] >= 10
