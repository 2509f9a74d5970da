"""The simulator node in free-running mode follows the loop: a late answer holds the world, a silent one does not.

The test plays the autopilot: it answers each step t_k (the step manifest) with an actuator state
and a guidance reference stamped t_k, as the thruster node and the planner do. With the default
`free_running.max_lead` 0 the step from t_k waits for both answers of t_k, however late they are
by scheduling; a stream silent for `free_running.max_wait` wall seconds is an outage: the world
runs on without it and says so (WARN on /diagnostics). Assertions are on stamps and their order,
never on how long anything took.
"""

from __future__ import annotations

import pytest
from conftest import start_node, stop_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from auv_common.ros.conversions import time_msg
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import stamp_to_ns
from auv_common.vehicle import load_vehicle, vehicle_file

pytestmark = pytest.mark.node

STEP_NS = 100_000_000
MAX_WAIT_S = 2.0  # long against any scheduling delay of the probe, so only the silence below is an outage


@pytest.fixture
def simulator(ros_probe):
    proc = start_node("auv_dynamics.simulator_node", "simulator", "-p", "free_running:=true",
                      "-p", "free_running.real_time_factor:=4.0", "-p", f"free_running.max_wait:={MAX_WAIT_S}",
                      "-p", "duration:=60.0")
    yield ros_probe, proc
    stop_node(proc)


def test_late_answers_hold_the_world_and_a_silent_reference_is_given_up(simulator):
    probe, proc = simulator
    node = probe.node
    names = [t.name for t in load_vehicle(vehicle_file("ibubble")).thrusters]
    steps: list[int] = []
    warnings: list[str] = []
    node.create_subscription(DiagnosticArray, "/auv/sim/step", lambda m: steps.append(stamp_to_ns(m.header.stamp)),
                             LOCKSTEP_QOS)
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: warnings.extend(
        s.message for s in m.status if s.level == DiagnosticStatus.WARN and "simulator" in s.name), LOCKSTEP_QOS)
    act_pub = node.create_publisher(JointState, "/auv/actuators/state", LOCKSTEP_QOS)
    ref_pub = node.create_publisher(Odometry, "/auv/guidance/reference", LOCKSTEP_QOS)
    answered = {"actuators": -1, "reference": -1}

    def answer(t_ns: int, actuators: bool = True, reference: bool = True) -> None:
        if actuators and t_ns > answered["actuators"]:
            act_pub.publish(JointState(header=_header(t_ns), name=names, effort=[0.0] * len(names)))
            answered["actuators"] = t_ns
        if reference and t_ns > answered["reference"]:
            ref = Odometry()
            ref.header.stamp = time_msg(t_ns)
            ref.pose.pose.orientation.w = 1.0
            ref_pub.publish(ref)
            answered["reference"] = t_ns

    def answer_until(t_end_ns: int, **which: bool) -> None:
        """Answer every step as it comes until step t_end_ns is published (that one is left unanswered)."""
        def reached() -> bool:
            assert proc.poll() is None, stop_node(proc)
            if steps and steps[-1] >= t_end_ns:
                return True
            if steps:
                answer(steps[-1], **which)
            return False
        assert probe.spin_until(reached, timeout=60.0), f"no step {t_end_ns / 1e9:.1f} s (last {steps[-1:]})"

    # Answered at once: the world runs, one step after the other.
    answer_until(2 * 10 * STEP_NS)
    assert steps == sorted(set(steps)) and steps[0] == 0

    # A late reference (actuators answered): the step from t waits for it, whatever the pacer asks for.
    t_late = steps[-1]
    answer(t_late, reference=False)
    probe.spin_until(lambda: False, timeout=MAX_WAIT_S / 4)  # shorter than max_wait: scheduling, not an outage
    assert steps[-1] == t_late, "the world ran on without the loop's answer"
    assert not any("no reference answer" in w for w in warnings)
    answer(t_late)
    answer_until(t_late + 5 * STEP_NS)

    # The reference goes silent (the actuators still answer): after max_wait wall the world runs on, WARN.
    t_silent = steps[-1]
    answer_until(t_silent + 10 * STEP_NS, reference=False)
    assert probe.spin_until(lambda: any("no reference answer" in w for w in warnings))
    warning = next(w for w in warnings if "no reference answer" in w)
    assert f"newest {(t_silent - STEP_NS) / 1e9:.3f} s" in warning  # the last reference answered
    assert "running on without waiting for it" in warning

    # Answering again, it is followed again: a late reference holds the world once more.
    answer_until(steps[-1] + 3 * STEP_NS)
    t_again = steps[-1]
    answer(t_again, reference=False)
    probe.spin_until(lambda: False, timeout=MAX_WAIT_S / 4)
    assert steps[-1] == t_again


def _header(t_ns: int):
    from std_msgs.msg import Header

    return Header(stamp=time_msg(t_ns))
