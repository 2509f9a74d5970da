"""Thruster node over real ROS 2: watchdog on wrench stamps, NaN rejection, PWM and saturation flags.

The node runs as a subprocess on loopback-only DDS in the graph's namespace (conftest.start_node); a
probe node plays the controller, publishing wrenches stamped 0.0, 0.1, ... s one at a time and
collecting what comes back, on the test run's own ROS_DOMAIN_ID (conftest gives every run one).
"""

from __future__ import annotations

import math
from functools import partial
from pathlib import Path

import pytest
from conftest import RosProbe, start_node, stop_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from auv_common.ros.conversions import time_msg
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import stamp_to_ns

pytestmark = pytest.mark.node

REPO = Path(__file__).resolve().parent.parent
STEP_NS = 100_000_000
F_MAX = 36.3
_start = partial(start_node, "auv_control.thruster_node", "thrusters")
_stop = stop_node


class Probe(RosProbe):
    """The controller's side of the lockstep: publish one wrench, wait for the node's answer."""

    def __init__(self) -> None:
        super().__init__("actuation_probe")
        self.received: dict[str, list[JointState]] = {"command": [], "state": [], "saturation": []}
        self.achieved: list[WrenchStamped] = []
        self.diagnostics: list[DiagnosticStatus] = []
        for key in self.received:
            self.node.create_subscription(JointState, f"/auv/actuators/{key}", self.received[key].append, LOCKSTEP_QOS)
        self.node.create_subscription(WrenchStamped, "/auv/control/wrench_achieved", self.achieved.append,
                                      LOCKSTEP_QOS)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: self.diagnostics.extend(m.status),
                                      LOCKSTEP_QOS)
        self.pub = self.node.create_publisher(WrenchStamped, "/auv/control/wrench", LOCKSTEP_QOS)

    def connect(self) -> None:
        assert self.spin_until(lambda: self.pub.get_subscription_count() >= 1)
        for topic in ("command", "state", "saturation"):
            assert self.spin_until(lambda t=topic: self.node.count_publishers(f"/auv/actuators/{t}") >= 1)

    def send(self, t_ns: int, force_x: float = 0.0, torque_y: float = 0.0) -> JointState:
        msg = WrenchStamped()
        msg.header.stamp = time_msg(t_ns)
        msg.wrench.force.x = force_x
        msg.wrench.torque.y = torque_y
        count = len(self.received["state"])
        self.pub.publish(msg)
        assert self.spin_until(lambda: len(self.received["state"]) > count), f"no actuator state for {t_ns} ns"
        command = self.received["command"][-1]
        assert stamp_to_ns(command.header.stamp) == t_ns
        return command



@pytest.fixture
def probe():
    p = Probe()
    yield p
    p.close()


def test_watchdog_zeroes_thrust_after_half_a_second_of_nan_wrenches(probe: Probe) -> None:
    # Each NaN wrench is waited on for the lockstep grace (no valid one follows), then the step runs.
    proc = _start("-p", "lockstep.invalid_grace:=0.2")
    try:
        probe.connect()
        commands = [probe.send(0, force_x=500.0)]  # full-ahead surge: saturates T1..T4
        commands += [probe.send(k * STEP_NS, force_x=math.nan) for k in range(1, 11)]
        held, first = commands[1:5], commands[0]
        # t = 0: PWM on the T200 curve in `position`, saturation flags on their own topic.
        assert list(first.effort[:4]) == pytest.approx([F_MAX] * 4)
        assert list(first.position) == pytest.approx([1900.0] * 4 + [1500.0] * 3)
        assert list(probe.received["saturation"][0].effort) == [1.0] * 4 + [0.0] * 3
        # 0.1 .. 0.4 s: NaN rejected, last valid wrench held (age < 0.5 s).
        for c in held:
            assert list(c.effort) == pytest.approx(list(first.effort))
        # 0.5 .. 1.0 s: the watchdog has cut the thrust; nothing non-finite ever reaches a motor.
        for c in commands[5:]:
            assert list(c.effort) == [0.0] * 7
            assert list(c.position) == [1500.0] * 7
        assert all(math.isfinite(v) for c in commands for v in [*c.effort, *c.position])
        assert all(math.isfinite(v) for s in probe.received["state"] for v in s.effort)
        assert probe.spin_until(lambda: any("no valid wrench for 1 s" in s.message for s in probe.diagnostics))
        errors = [s for s in probe.diagnostics if s.level == DiagnosticStatus.ERROR]
        assert any("watchdog tripped: no valid wrench for 0.5 s" in s.message for s in errors)
        assert any("non-finite" in s.message and s.level == DiagnosticStatus.WARN for s in probe.diagnostics)
        # A valid wrench brings the thrust back, and the status back to OK.
        resumed = probe.send(11 * STEP_NS, force_x=20.0)
        assert sum(resumed.effort[:4]) > 0.0
        assert probe.spin_until(lambda: any("thrust resumed" in s.message for s in probe.diagnostics))
        # Exactly one of each output per wrench, stamped like it.
        probe.spin_until(lambda: False, timeout=0.3)
        stamps = [k * STEP_NS for k in range(12)]
        for key, msgs in probe.received.items():
            assert [stamp_to_ns(m.header.stamp) for m in msgs] == stamps, key
        assert [stamp_to_ns(m.header.stamp) for m in probe.achieved] == stamps
    finally:
        _stop(proc)


def test_demand_on_an_unactuated_dof_is_warned(probe: Probe, tmp_path: Path) -> None:
    """Without T7 pitch cannot be pushed alone: start-up lists it, a pitch demand draws a WARN."""
    source = (REPO / "ros_ws/src/auv_common/config/vehicles/ibubble.yaml").read_text()
    lines = [line for line in source.splitlines() if not line.lstrip().startswith("- {name: T7")]
    vehicle = tmp_path / "six_thrusters.yaml"
    vehicle.write_text("\n".join(lines) + "\n")
    proc = _start("-p", f"vehicle:={vehicle}")
    try:
        probe.connect()
        probe.send(0)
        probe.send(STEP_NS, torque_y=2.0)
        assert probe.spin_until(lambda: any("unactuated DOF" in s.message for s in probe.diagnostics))
        warn = next(s for s in probe.diagnostics if "unactuated DOF" in s.message)
        assert warn.level == DiagnosticStatus.WARN and "pitch" in warn.message
        values = {kv.key: kv.value for s in probe.diagnostics for kv in s.values}
        assert values.get("unactuated") == "heave,pitch"
    finally:
        _stop(proc)


def test_an_exact_re_delivery_is_dropped_silently_a_different_stale_wrench_is_counted(probe: Probe) -> None:
    """Transient-local history sent again after a re-match is the same message: the node drops it
    without a /diagnostics count (clean bags stay identical); a stale wrench with other content is
    refused and counted. Neither steps the motors."""
    proc = _start()
    try:
        probe.connect()
        first = WrenchStamped()
        first.header.stamp = time_msg(0)
        first.wrench.force.x = 20.0
        probe.pub.publish(first)
        assert probe.spin_until(lambda: len(probe.received["state"]) >= 1)
        probe.pub.publish(first)  # an exact copy of the accepted wrench: a re-delivery
        forged = WrenchStamped()
        forged.header.stamp = time_msg(0)
        forged.wrench.force.x = -20.0  # same stamp, other content: stale and foreign
        probe.pub.publish(forged)
        probe.send(STEP_NS, force_x=20.0)
        probe.send(2 * STEP_NS, force_x=20.0)
        assert probe.spin_until(lambda: any("stale stamp" in s.message for s in probe.diagnostics))
        rejected = [s for s in probe.diagnostics if s.name.endswith("input rejected")]
        assert len(rejected) == 1 and "stale stamp 0.000 s" in rejected[0].message
        assert [stamp_to_ns(m.header.stamp) for m in probe.received["state"]] == [0, STEP_NS, 2 * STEP_NS]
    finally:
        _stop(proc)


def test_bad_watchdog_timeout_stops_start_up() -> None:
    proc = _start("-p", "watchdog_timeout:=-1.0")
    try:
        assert proc.wait(timeout=30) == 2
    finally:
        output = _stop(proc)
    assert "watchdog_timeout" in output
