"""A node stopped mid-take never dies by a signal of its own, and if one ever does, its log says where.

Issue 20 item 6: the thruster node once died by SIGSEGV while shutting down (summary's
shutdown_errors, no traceback to go on). Bringup's stop is SIGINT, then SIGTERM after a grace: the
stress below starts nodes that take through auv_common.ros.gid_take (ctypes into rcl) every
millisecond and stops them with SIGINT followed by SIGTERM at staggered delays, so the second signal
lands during the executor's shutdown, the node's destruction and the interpreter's finalisation.
Every child runs with faulthandler (bringup's ros_environment sets PYTHONFAULTHANDLER): a native
crash leaves every thread's Python traceback in the node's log.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from auv_bringup.graph import fatal_signal_lines, ros_environment

pytestmark = pytest.mark.graph

NODE = Path(__file__).with_name("shutdown_churn_node.py")
PARALLEL = 6  # nodes per round, each given a different SIGINT -> SIGTERM delay
ROUNDS = 2
TERM_DELAYS = (0.0, 0.02, 0.05, 0.1, 0.2, 0.4)  # s after SIGINT: before, during and after the teardown
START_TIMEOUT = 60.0  # s, generous: a busy machine
STOP_TIMEOUT = 30.0
CLEAN_EXITS = {0, -signal.SIGTERM, 130, 143}


def _start(index: int) -> subprocess.Popen:
    cmd = [sys.executable, str(NODE), "--ros-args", "-r", f"__ns:=/churn{index}"]
    return subprocess.Popen(cmd, env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _wait_taking(proc: subprocess.Popen) -> str:
    """Read the node's output until it reports taking (or ends); returns what it printed."""
    seen = []
    deadline = time.monotonic() + START_TIMEOUT
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        seen.append(line)
        if line.strip() == "taking":
            break
    return "".join(seen)


def test_faulthandler_reaches_every_node_process():
    """A child started with bringup's environment prints a Python traceback when it segfaults."""
    crash = "import ctypes\ndef take_after_free():\n    ctypes.string_at(0)\ntake_after_free()\n"
    result = subprocess.run([sys.executable, "-c", crash], env=ros_environment(), capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == -signal.SIGSEGV
    assert "Fatal Python error: Segmentation fault" in result.stderr
    assert "take_after_free" in result.stderr  # the frame that crashed is named


def test_a_fatal_signal_while_stopping_is_named_with_its_log(tmp_path: Path):
    lines = fatal_signal_lines({"thrusters": -signal.SIGSEGV, "planner": 1, "simulator": None}, tmp_path)
    assert set(lines) == {"thrusters"}
    assert "SIGSEGV" in lines["thrusters"] and str(tmp_path / "thrusters.log") in lines["thrusters"]


def test_nodes_stopped_mid_take_exit_cleanly_every_time():
    outcomes = []
    for _round in range(ROUNDS):
        procs = [_start(i) for i in range(PARALLEL)]
        try:
            for out in [_wait_taking(p) for p in procs]:
                assert "taking" in out, f"a churn node did not start taking: {out[-2000:]}"
            for p in procs:
                p.send_signal(signal.SIGINT)
            t0 = time.monotonic()
            for delay, p in sorted(zip(TERM_DELAYS, procs, strict=True), key=lambda d: d[0]):
                time.sleep(max(0.0, t0 + delay - time.monotonic()))
                if p.poll() is None:
                    p.send_signal(signal.SIGTERM)
            for p in procs:
                rest, _ = p.communicate(timeout=STOP_TIMEOUT)
                outcomes.append((p.returncode, rest))
        finally:
            for p in procs:
                if p.poll() is None:
                    p.kill()
                    p.wait()
    bad = [(code, out[-3000:]) for code, out in outcomes if code not in CLEAN_EXITS or "Fatal Python error" in out]
    assert len(outcomes) == PARALLEL * ROUNDS
    assert not bad, f"{len(bad)} of {len(outcomes)} stops did not end cleanly; first: {bad[0]}"
