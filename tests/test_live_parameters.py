"""Live parameter changes on a running graph: bad values are refused with a reason, the run goes on.

Every node declares its parameters with descriptors (description, range, read-only) from the
pure spec tables; a change is checked against its spec, and a control-law change builds the new
law before the change is accepted, so a law that refuses its gains refuses the set. An unknown
name is answered with the node's close matches; `use_sim_time` and, once started, the simulator's
`paused` are refused; every refused and accepted change is an event on /diagnostics (the bag's
audit trail).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import pytest
from conftest import RosProbe, node_name, spin_until
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_bringup.graph import GraphRun, RunOptions, ros_environment

pytestmark = pytest.mark.graph

BAD_VALUES = [
    ("controller", "pid.surge.kp", -1.0, "range"),
    ("controller", "pid.surge.kp", float("nan"), "nan"),
    ("controller", "pid.surge.kp", 1.0e9, "range"),
    ("controller", "controller", "bogus", "one of"),
    ("controller", "controller", "nn_backstepping", "needs a control rate >= 200 Hz"),
    ("controller", "control_rate", 20.0, "read-only"),
    ("thrusters", "vehicle", "jhurov", "read-only"),
    ("thrusters", "failed_thrusters", ["T9"], "T9"),
    ("thrusters", "watchdog_timeout", -0.5, "range"),
    ("estimator", "ekf.gate_sigma", 1.0, "read-only"),
    ("simulator", "seed", 7, "read-only"),
    ("planner", "mission", "other", "read-only"),
    ("simulator", "paused", True, "pause the mission through the planner's ~/pause instead"),
    ("controller", "use_sim_time", False, "'use_sim_time' is read-only while running"),
    ("estimator", "use_sim_time", False, "read-only"),
    ("controller", "pid.surge.kpp", 1.0, "'pid.surge.kpp' is not a parameter of controller; did you mean pid.surge.kp"),
]


def _set(node, executor, target: str, name: str, value) -> tuple[bool, str]:
    client = AsyncParameterClient(node, node_name(target))
    assert client.wait_for_services(timeout_sec=30.0), f"no parameter service on {target}"
    future = client.set_parameters([Parameter(name, value=value)])
    spin_until(executor, future.done, timeout=30.0)
    assert future.done(), f"{target} did not answer"
    result = future.result().results[0]
    return result.successful, result.reason


def test_bad_live_values_are_refused_with_a_reason_and_the_graph_flies_on(tmp_path) -> None:
    # Long enough that the graph is still flying whatever the machine's speed; stopped (SIGINT path)
    # once every change has been answered.
    run = GraphRun(RunOptions(name="live", sim_time=3600.0, runs_dir=tmp_path, progress=False))
    summary: dict = {}
    thread = threading.Thread(target=lambda: summary.update(run.execute()))
    thread.start()
    probe = RosProbe("live_probe")
    node, executor = probe.node, probe.executor
    answers = {}
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and run.sim_time_ns < 1_000_000_000:
            thread.join(timeout=0.1)
        for target, name, value, _expect in BAD_VALUES:
            answers[(target, name, repr(value))] = _set(node, executor, target, name, value)
        good = _set(node, executor, "controller", "pid.surge.kp", 5.0)
        # The user's path: python -m auv_bringup.param_set, refused with the node's reason, exit status 1.
        cli = subprocess.run([sys.executable, "-m", "auv_bringup.param_set", "controller", "pid.surge.kp", "-1.0"],
                             env={**ros_environment(), "ROS_DOMAIN_ID": os.environ["ROS_DOMAIN_ID"]},
                             capture_output=True, text=True, timeout=60)
        # An integer for a double parameter is sent as a float; an exponent without a dot is a float (YAML 1.2).
        integer = subprocess.run([sys.executable, "-m", "auv_bringup.param_set", "controller", "pid.surge.kp",
                                  "5"], env={**ros_environment(), "ROS_DOMAIN_ID": os.environ["ROS_DOMAIN_ID"]},
                                 capture_output=True, text=True, timeout=60)
        exponent = subprocess.run([sys.executable, "-m", "auv_bringup.param_set", "controller", "pid.surge.kp",
                                   "1e9"], env={**ros_environment(), "ROS_DOMAIN_ID": os.environ["ROS_DOMAIN_ID"]},
                                  capture_output=True, text=True, timeout=60)
        typo = subprocess.run([sys.executable, "-m", "auv_bringup.param_set", "controller", "pid.surge.kpp", "5"],
                              env={**ros_environment(), "ROS_DOMAIN_ID": os.environ["ROS_DOMAIN_ID"]},
                              capture_output=True, text=True, timeout=60)
        flying_at = run.sim_time_ns
    finally:
        run.request_stop(signal.SIGINT)
        thread.join(timeout=180)
        probe.close()
    for target, name, value, expect in BAD_VALUES:
        ok, reason = answers[(target, name, repr(value))]
        assert not ok, f"{target}.{name} = {value!r} was accepted"
        assert expect in reason, f"{target}.{name} = {value!r}: reason {reason!r} lacks {expect!r}"
    assert good == (True, "")
    assert cli.returncode == 1 and "refused" in cli.stderr and "range" in cli.stderr, cli.stderr
    assert integer.returncode == 0 and "pid.surge.kp = 5.0" in integer.stdout, integer.stderr
    assert exponent.returncode == 1 and "range" in exponent.stderr, exponent.stderr  # a double, out of range
    assert typo.returncode == 1 and "did you mean pid.surge.kp" in typo.stderr, typo.stderr
    assert summary["error"] == "stopped by SIGINT", summary["error"]
    assert not summary["crashed_nodes"] and not summary["shutdown_errors"]
    assert summary["sim_time"] * 1e9 >= flying_at > 1e9  # it flew on through every refused change
    typestore = get_typestore(Stores.ROS2_JAZZY)
    recreated = []
    audit: list[tuple[str, str]] = []
    with Reader(run.bag_dir) as reader:
        diag = [c for c in reader.connections if c.topic == "/diagnostics"]
        for conn, t, raw in reader.messages(connections=diag):
            statuses = typestore.deserialize_cdr(raw, conn.msgtype).status
            recreated += [t for s in statuses if "re-created with new parameters" in s.message]
            audit += [(s.name, s.message) for s in statuses if s.message.startswith("parameter ")]
    assert len(recreated) == 2  # the good changes only (5.0, then 5 sent as 5.0): no refused value reached the law
    # The audit trail: every refused and every accepted change, on the node that answered it.
    refused = [(name, message) for name, message in audit if name.endswith(": input rejected")]
    assert len(refused) == len(BAD_VALUES) + 2  # + param_set's -1.0 and 1e9 (its typo is refused before sending)
    for target, name, _value, expect in BAD_VALUES:
        assert any(n == f"{target}: input rejected" and m.startswith(f"parameter {name}: ") and expect in m
                   for n, m in refused), (target, name)
    accepted = [(name, message) for name, message in audit if message.endswith(" accepted")]
    assert accepted.count(("controller", "parameter pid.surge.kp = 5.0 accepted")) == 2
    assert ("simulator", "parameter paused = False accepted") in accepted  # bringup's release, in the bag too
