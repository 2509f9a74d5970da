"""Thruster node with failed thrusters, over real ROS 2: the `failed_thrusters` parameter and the
reported thruster faults (`failure_reports`, which bringup computes from the scenario). Same probe
as test_actuation_node (the controller's side).

A 30 N surge demand on the intact iBubble is 30 / (4 cos30°) = 8.660 N on each of T1..T4; with
T3 out, T1 and T2 carry it alone, 30 / (2 cos30°) = 17.321 N each, and T4 falls to 0.
"""

from __future__ import annotations

import math

import pytest
from conftest import node_name
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from test_actuation_node import STEP_NS, Probe, _start, _stop

pytestmark = pytest.mark.node

COS30 = math.cos(math.radians(30.0))
INTACT = 30.0 / (4 * COS30)
REDUCED = 30.0 / (2 * COS30)


@pytest.fixture
def probe():
    p = Probe()
    yield p
    p.close()


def _set_failed(probe: Probe, names: list[str]):
    client = AsyncParameterClient(probe.node, node_name("thrusters"))
    assert client.wait_for_services(timeout_sec=20.0)
    future = client.set_parameters([Parameter("failed_thrusters", Parameter.Type.STRING_ARRAY, names)])
    assert probe.spin_until(future.done)
    return future.result().results[0]


def _values(probe: Probe) -> dict[str, str]:
    return {kv.key: kv.value for s in probe.diagnostics if s.name == "thrusters" for kv in s.values}


def test_a_reported_fault_and_live_failed_thrusters_redistribute_the_wrench(probe: Probe) -> None:
    # A scenario's T3 dead at 0.2 s, reported_after 0.1 s, as bringup passes it on.
    proc = _start("-p", "failure_reports:=[T3@0.3]")
    try:
        probe.connect()
        # Scheduled: told at 0.2 + 0.1 s, so the wrench stamped 0.3 s is the first one without T3.
        commands = [probe.send(k * STEP_NS, force_x=30.0) for k in range(5)]
        for c in commands[:3]:
            assert list(c.effort[:4]) == pytest.approx([INTACT] * 4, abs=1e-9)
        for c in commands[3:]:
            assert list(c.effort[:4]) == pytest.approx([REDUCED, REDUCED, 0.0, 0.0], abs=1e-9)
            assert c.effort[2] == 0.0
        assert probe.spin_until(lambda: any("failed thrusters: T3" in s.message for s in probe.diagnostics))
        event = next(s for s in probe.diagnostics if "failed thrusters: T3" in s.message)
        assert event.level == DiagnosticStatus.WARN and "unactuated DOFs: none" in event.message
        assert probe.spin_until(lambda: _values(probe).get("failed_thrusters") == "T3")

        # Live: an unknown name is refused with a reason, and the node runs on unchanged.
        refused = _set_failed(probe, ["T3", "T9"])
        assert not refused.successful and "T9" in refused.reason
        assert list(probe.send(5 * STEP_NS, force_x=30.0).effort[:4]) == pytest.approx([REDUCED, REDUCED, 0, 0])
        # Both aft thrusters out: T1 + T2 still make pure surge, but sway and yaw are lost.
        assert _set_failed(probe, ["T3", "T4"]).successful
        c = probe.send(6 * STEP_NS, force_x=30.0)
        assert list(c.effort[:4]) == pytest.approx([REDUCED, REDUCED, 0.0, 0.0], abs=1e-9)
        assert probe.spin_until(lambda: any("lost sway,yaw" in s.message for s in probe.diagnostics))
        lost = next(s for s in probe.diagnostics if "lost sway,yaw" in s.message)
        assert lost.level == DiagnosticStatus.ERROR
        # Repaired: all four share the surge again.
        assert _set_failed(probe, []).successful
        assert list(probe.send(7 * STEP_NS, force_x=30.0).effort[:4]) == pytest.approx([INTACT] * 4, abs=1e-9)
        probe.send(8 * STEP_NS, force_x=30.0)
        assert probe.spin_until(lambda: _values(probe).get("failed_thrusters") == "none")
        assert _values(probe).get("unactuated") == "none"
    finally:
        _stop(proc)


@pytest.mark.parametrize(("parameter", "value"), [("failed_thrusters", "[T9]"), ("failure_reports", "[T9@1.0]")])
def test_an_unknown_thruster_at_start_up_stops_the_node(parameter: str, value: str) -> None:
    proc = _start("-p", f"{parameter}:={value}")
    try:
        assert proc.wait(timeout=30) != 0
    finally:
        output = _stop(proc)
    assert parameter in output and "T9" in output
