"""Fin-and-propeller actuation (SDV: rudder, stern/bow planes, propeller): the core and the thruster node on it.

Core figures at 6 ft/s (1.8288 m/s): rudder c_N = -969.47 N·m per rad per (m/s)², so a 200 N·m yaw
demand to starboard asks δr = 200 / (-969.47 · 1.8288²) = -0.0617 rad; zero net surge force is
500 rpm (η = 1), any positive demand there is clamped at 500 rpm.
The node test runs `auv_control.thruster_node` with vehicle:=sdv as a subprocess on loopback DDS
(the run's ROS_DOMAIN_ID) and plays both controller and estimator of the lockstep.
"""

from __future__ import annotations

import math
import signal

import numpy as np
import pytest
from conftest import RosProbe, start_node, stop_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from auv_common.ros.conversions import time_msg
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import stamp_to_ns
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_control.fins import sdv_fin_specs
from auv_control.fins_propeller_actuation import ACTUATOR_NAMES, FinsPropellerActuation
from auv_dynamics.models import make_vehicle_model
from auv_dynamics.simulator_node import actuators_from_joint_state

pytestmark = pytest.mark.node

PARAMS = load_vehicle(vehicle_file("sdv"))
DT = 0.1
U6 = 6.0 * 0.3048  # 6 ft/s
RUDDER, STERN, BOW, PROP = range(4)
YAW = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 200.0])  # FRD N > 0: to starboard


def _core() -> FinsPropellerActuation:
    return FinsPropellerActuation.from_params(PARAMS, DT)


def test_specs_come_from_the_vehicle_file_and_match_the_sdv_fins() -> None:
    core = _core()
    assert core.names == ACTUATOR_NAMES == ("rudder", "stern_planes", "bow_planes", "propeller")
    for ours, ref in zip(core.fin_specs, sdv_fin_specs(PARAMS.rho, PARAMS.length), strict=True):
        assert ours.name == ref.name and ours.limit_rad == pytest.approx(0.4)
        np.testing.assert_allclose(ours.vector, ref.vector, rtol=1e-12)
    assert core.fin_specs[RUDDER].vector[5] == pytest.approx(-969.47, rel=1e-4)
    assert core.propeller_allocator.spec.max_rpm == pytest.approx(500.0)
    assert core.min_speed == pytest.approx(0.5)


def test_no_fin_authority_below_min_speed() -> None:
    core = _core()
    step = core.step(YAW + [0, 0, 0, 0, 300.0, 0], 0.3)
    assert step.below_min_speed
    assert list(step.command[:3]) == [0.0, 0.0, 0.0]
    assert list(step.achieved[1:]) == pytest.approx([0.0] * 5)
    assert not _core().step(YAW, 0.6).below_min_speed


def test_yaw_demand_gives_negative_rudder_of_the_inverse_size() -> None:
    """SDV convention: +δr gives -N (bow to port), so a starboard yaw demand needs δr < 0."""
    step = _core().step(YAW, U6)
    assert step.command[RUDDER] == pytest.approx(200.0 / (-969.4698 * U6**2), rel=1e-5)
    assert step.command[RUDDER] == pytest.approx(-0.0617, abs=1e-4)
    assert step.command[STERN] == step.command[BOW] == 0.0


def test_bow_planes_follow_minus_stern_planes() -> None:
    core = _core()
    for _ in range(5):
        step = core.step(np.array([0.0, 0.0, 0.0, 0.0, 500.0, 0.0]), U6)
        assert step.command[STERN] != 0.0
        assert step.command[BOW] == -step.command[STERN]
        assert step.delivered[BOW] == -step.delivered[STERN]


def test_fin_limit_and_saturation_flag() -> None:
    core = _core()
    for _ in range(40):
        step = core.step(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1e5]), U6)
        assert step.command[RUDDER] == pytest.approx(-0.4)
        assert step.saturated[RUDDER] and not step.saturated[STERN]
        assert abs(step.delivered[RUDDER]) <= 0.4 + 1e-12


def test_rpm_for_surge_demand_at_6_ft_s() -> None:
    hold = _core().step(np.zeros(6), U6)
    assert hold.command[PROP] == pytest.approx(500.0, rel=1e-9) and not hold.rpm_clamped
    push = _core().step(np.array([50.0, 0, 0, 0, 0, 0]), U6)
    assert push.propeller.rpm == 500.0 and push.rpm_clamped and push.saturated[PROP]
    assert _core().propeller_allocator.spec.rpm_for(50.0, U6) > 500.0
    u4 = 4.0 * 0.3048  # below the design speed the clamp leaves room: more rpm for more force
    zero4, more4 = _core().step(np.zeros(6), u4), _core().step(np.array([50.0, 0, 0, 0, 0, 0]), u4)
    assert zero4.command[PROP] == pytest.approx(4.0 / 0.012, rel=1e-9)
    assert 4.0 / 0.012 < more4.command[PROP] < 500.0 and not more4.rpm_clamped


def test_fin_rate_limit_and_rpm_lag() -> None:
    core = _core()
    fin_positions = []
    for _ in range(11):
        core.step(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1e5]), U6)  # rudder to -0.4 rad
        fin_positions.append(core.fin_lag.y[RUDDER])
    # 0.5 rad/s rate limit: at most 0.05 rad a step, and it binds at first.
    moves = np.diff([0.0, *fin_positions])
    assert np.all(np.abs(moves) <= 0.05 + 1e-12) and moves[1] == pytest.approx(-0.05)
    # rpm: first-order 0.5 s lag, no rate limit; 11 calls = 10 intervals of 0.1 s since the command.
    assert core.rpm_lag.y[0] == pytest.approx(500.0 * (1.0 - math.exp(-2.0)), rel=1e-9)


def test_achieved_wrench_and_watchdog_cut() -> None:
    core = _core()
    step = core.step(YAW, U6)
    spec = core.propeller_allocator.spec
    assert step.achieved[0] == pytest.approx(spec.thrust(step.delivered[PROP], U6))
    assert step.achieved[5] == pytest.approx(-969.4698 * U6**2 * step.delivered[RUDDER], rel=1e-6)
    assert 0.0 < step.achieved[5] < 200.0  # lagging rudder: part of the demand this step
    cut = core.step(None, U6)
    assert list(cut.command) == [0.0] * 4 and not cut.any_saturated


# --------------------------------------------------------------------------- node


STEP_NS = 100_000_000


class Probe(RosProbe):
    """Controller + estimator side of the lockstep: wrench and odometry in, every output collected."""

    def __init__(self) -> None:
        super().__init__("fins_propeller_probe")
        self.received: dict[str, list] = {"command": [], "state": [], "saturation": [], "achieved": []}
        self.diagnostics: list[DiagnosticStatus] = []
        for key in ("command", "state", "saturation"):
            self.node.create_subscription(JointState, f"/auv/actuators/{key}", self.received[key].append,
                                          LOCKSTEP_QOS)
        self.node.create_subscription(WrenchStamped, "/auv/control/wrench_achieved", self.received["achieved"].append,
                                      LOCKSTEP_QOS)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: self.diagnostics.extend(m.status),
                                      LOCKSTEP_QOS)
        self.wrench_pub = self.node.create_publisher(WrenchStamped, "/auv/control/wrench", LOCKSTEP_QOS)
        self.odom_pub = self.node.create_publisher(Odometry, "/auv/odometry/filtered", LOCKSTEP_QOS)

    def connect(self) -> None:
        assert self.spin_until(lambda: self.wrench_pub.get_subscription_count() >= 1)
        assert self.spin_until(lambda: self.odom_pub.get_subscription_count() >= 1)
        for topic in ("command", "state", "saturation"):
            assert self.spin_until(lambda t=topic: self.node.count_publishers(f"/auv/actuators/{t}") >= 1)

    def wrench(self, t_ns: int, yaw_frd: float) -> None:
        msg = WrenchStamped()
        msg.header.stamp = time_msg(t_ns)
        msg.wrench.torque.z = -yaw_frd  # FLU z up = -FRD z
        self.wrench_pub.publish(msg)

    def odometry(self, t_ns: int, surge: float) -> None:
        msg = Odometry()
        msg.header.stamp = time_msg(t_ns)
        msg.twist.twist.linear.x = surge
        self.odom_pub.publish(msg)

    def wait_state(self, count: int) -> JointState:
        assert self.spin_until(lambda: len(self.received["state"]) >= count), f"no state #{count}"
        return self.received["state"][-1]


def test_thruster_node_drives_the_sdv_in_lockstep_with_wrench_and_odometry() -> None:
    proc = start_node("auv_control.thruster_node", "thrusters", "-p", "vehicle:=sdv")
    probe = Probe()
    model = make_vehicle_model(PARAMS)
    try:
        probe.connect()
        n_steps = 6
        for k in range(n_steps):
            t = k * STEP_NS
            if k % 2:  # both arrival orders
                probe.odometry(t, U6)
                probe.wrench(t, 200.0)
            else:
                probe.wrench(t, 200.0)
                # A wrench alone must not make a step: the node waits for the odometry of t_k.
                assert not probe.spin_until(lambda k=k: len(probe.received["state"]) > k, timeout=0.3)
                probe.odometry(t, U6)
            probe.wait_state(k + 1)
        # Non-finite odometry: rejected, last speed held (same rudder command as before).
        probe.odometry(n_steps * STEP_NS, math.nan)
        probe.wrench(n_steps * STEP_NS, 200.0)
        probe.wait_state(n_steps + 1)
        # Slow: no fin authority, WARN on /diagnostics.
        probe.odometry((n_steps + 1) * STEP_NS, 0.2)
        probe.wrench((n_steps + 1) * STEP_NS, 200.0)
        probe.wait_state(n_steps + 2)
        probe.spin_until(lambda: False, timeout=0.5)

        stamps = [k * STEP_NS for k in range(n_steps + 2)]
        for key, msgs in probe.received.items():
            assert [stamp_to_ns(m.header.stamp) for m in msgs] == stamps, key
        commands, states = probe.received["command"], probe.received["state"]
        for msg in [*commands, *states, *probe.received["saturation"]]:
            assert list(msg.name) == list(ACTUATOR_NAMES)
        for msg in [*commands, *states]:
            assert len(msg.position) == len(msg.velocity) == len(msg.effort) == 4
            assert msg.position[PROP] == 0.0 and list(msg.velocity[:3]) == [0.0] * 3
        rudder = [c.position[RUDDER] for c in commands]
        assert rudder[:n_steps + 1] == pytest.approx([200.0 / (-969.4698 * U6**2)] * (n_steps + 1), rel=1e-5)
        assert rudder[-1] == 0.0
        assert commands[0].velocity[PROP] == pytest.approx(500.0 * 2.0 * math.pi / 60.0, rel=1e-9)
        assert all(s.position[RUDDER] < 0.0 for s in states[:n_steps + 1])
        assert states[n_steps - 1].position[STERN] == 0.0 and states[n_steps - 1].position[BOW] == 0.0
        assert probe.received["achieved"][1].wrench.torque.z < 0.0  # FLU: a starboard (FRD +N) yaw moment
        vector, problem = actuators_from_joint_state(model, states[-2])
        assert vector is not None, problem
        assert vector[RUDDER] < 0.0 and 0.0 < vector[PROP] <= 500.0
        assert probe.spin_until(lambda: any(
            s.level == DiagnosticStatus.WARN and "no fin authority below 0.5 m/s" in s.message
            for s in probe.diagnostics))
        assert any("/auv/odometry/filtered" in s.message and "non-finite" in s.message for s in probe.diagnostics)
    finally:
        probe.close()
        stop_node(proc)
        out = proc.stdout.read().decode(errors="replace") if proc.stdout else ""
    assert proc.returncode in (0, -signal.SIGINT), out
