"""SIGINT and SIGTERM stop bringup cleanly (children stopped, bag finalised, summary written, 130/143);
even a SIGKILLed bringup leaves no node behind (PR_SET_PDEATHSIG)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock

from auv_bringup.graph import ros_environment
from auv_common.ros.qos import LOCKSTEP_QOS

pytestmark = pytest.mark.graph

NODES = ("simulator", "thrusters", "estimator", "planner", "controller")


def _alive(pid: int) -> bool:
    """True while pid exists and is not a zombie waiting for a reaper."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return False
    return state != "Z"


def _wait(condition, timeout: float, step: float = 0.1) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(step)
    return condition()


def _start_bringup(tmp: Path, name: str, *args: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "auv_bringup.bringup", "--runs-dir", str(tmp), "--name", name,
           "--no-progress", "--sim-time", "600", *args]
    return subprocess.Popen(cmd, env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _pids(run_dir: Path) -> dict[str, int]:
    path = run_dir / "pids.yaml"
    if not path.is_file():
        return {}
    data = yaml.safe_load(path.read_text()) or {}
    return data if all(n in data for n in NODES) else {}


@pytest.fixture
def clock_probe():
    """Latest /clock of the graph under test (same domain), to know the run is really flying."""
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("signal_probe", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    latest = {"t": -1.0}
    node.create_subscription(Clock, "/clock", lambda m: latest.update(t=m.clock.sec + m.clock.nanosec * 1e-9),
                             LOCKSTEP_QOS)

    def wait_for_sim_time(t: float, proc: subprocess.Popen, timeout: float = 120.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and proc.poll() is None:
            executor.spin_once(timeout_sec=0.1)
            if latest["t"] >= t:
                return True
        return False

    yield wait_for_sim_time
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def _finish(proc: subprocess.Popen) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"bringup did not exit after the signal:\n{err}")
    return proc.returncode, out, err


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_mid_run_stops_children_finalises_bag_and_writes_summary(tmp_path, clock_probe, sig, code):
    proc = _start_bringup(tmp_path, f"sig{int(sig)}")
    run_dir = tmp_path / f"sig{int(sig)}"
    try:
        assert clock_probe(3.0, proc), "the graph never reached 3 s of sim time"
        pids = _pids(run_dir)
        assert set(NODES) <= set(pids)
        assert all(_alive(pids[n]) for n in NODES)
        proc.send_signal(sig)
        rc, _out, err = _finish(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert rc == code, err
    assert "Traceback" not in err
    assert not [n for n in NODES if _alive(pids[n])]
    bag = run_dir / "bag"
    assert (bag / "metadata.yaml").is_file()
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/auv/ground_truth/odometry"] > 10
    summary = yaml.safe_load((run_dir / "summary.yaml").read_text())
    assert summary["signal"] == signal.Signals(sig).name
    assert summary["ok"] is False
    assert summary["crashed_nodes"] == {}  # exits caused by our stop are not crashes
    assert summary["pids"] == {n: pids[n] for n in NODES}


def test_sigterm_during_start_up_stops_the_children_started_so_far(tmp_path):
    proc = _start_bringup(tmp_path, "early")
    run_dir = tmp_path / "early"
    try:
        assert _wait(lambda: _pids(run_dir) or proc.poll() is not None, 120.0)
        pids = _pids(run_dir)
        proc.send_signal(signal.SIGTERM)
        rc, _out, err = _finish(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert rc == 143, err
    assert "Traceback" not in err
    assert set(NODES) <= set(pids)
    assert not [n for n in NODES if _alive(pids[n])]
    summary = yaml.safe_load((run_dir / "summary.yaml").read_text())
    assert summary["signal"] == "SIGTERM"
    assert summary["crashed_nodes"] == {}


def test_sigkilled_bringup_leaves_no_orphan_node(tmp_path):
    proc = _start_bringup(tmp_path, "killed")
    run_dir = tmp_path / "killed"
    try:
        assert _wait(lambda: _pids(run_dir) or proc.poll() is not None, 120.0)
        pids = _pids(run_dir)
        assert set(NODES) <= set(pids)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        # PR_SET_PDEATHSIG delivers SIGTERM to every child as soon as bringup is gone
        assert _wait(lambda: not any(_alive(pids[n]) for n in NODES), 60.0), {n: _alive(pids[n]) for n in NODES}
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for n, pid in _pids(run_dir).items():  # never leave a stray node behind, even on failure
            if n in NODES and _alive(pid):
                os.kill(pid, signal.SIGKILL)
