"""One graph per ROS domain on a host: a second bringup on a busy ROS_DOMAIN_ID is refused before it
starts anything (exit 2, one line, no run folder), while the first flies on unharmed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from auv_bringup.graph import GRAPH_LOCKS, ros_environment

pytestmark = pytest.mark.graph

BRINGUP = ("-m", "auv_bringup.bringup")


def test_second_bringup_on_a_busy_domain_exits_2_before_starting_anything(tmp_path):
    env = ros_environment()
    domain = env["ROS_DOMAIN_ID"]
    runs = tmp_path / "runs"
    first = subprocess.Popen([sys.executable, *BRINGUP, "--runs-dir", str(runs), "--name", "first", "--no-progress",
                              "--sim-time", "3000", "--engine", "processes"], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        line = first.stderr.readline()  # printed once GraphRun holds the domain, before any node starts
        assert line.startswith("bringup: run 'first'"), line
        assert (GRAPH_LOCKS / f"{domain}.lock").read_text().strip() == str(first.pid)
        started = time.monotonic()
        second = subprocess.run([sys.executable, *BRINGUP, "--runs-dir", str(runs), "--name", "second",
                                 "--no-progress", "--sim-time", "5"], env=env, capture_output=True, text=True,
                                timeout=120)
        assert second.returncode == 2, second.stderr
        assert second.stderr.count("\n") == 1 and "Traceback" not in second.stderr, second.stderr
        assert f"ROS_DOMAIN_ID {domain}" in second.stderr and f"pid {first.pid}" in second.stderr
        assert second.stdout == ""
        assert time.monotonic() - started < 60  # refused at once, not after its nodes timed out
        assert sorted(p.name for p in runs.iterdir()) == ["first"]  # nothing of the second one
        assert first.poll() is None  # the first flies on
    finally:
        first.send_signal(signal.SIGINT)
        try:
            first.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.kill(first.pid, signal.SIGKILL)
            first.wait()
    # its lock went with it: the domain is free again
    again = subprocess.run([sys.executable, "-c", "import fcntl, sys; h = open(sys.argv[1], 'a+'); "
                            "fcntl.lockf(h, fcntl.LOCK_EX | fcntl.LOCK_NB)", str(GRAPH_LOCKS / f"{domain}.lock")],
                           capture_output=True, text=True, timeout=60)
    assert again.returncode == 0, again.stderr
