"""Thruster node: body wrench in, per-thruster thrust out, through allocation and motor models.

For every wrench stamped t_k it publishes exactly one of each of these, all stamped t_k, in
this order (the simulator waits for the last one, so nothing is ever skipped or repeated):

  /auv/actuators/command        JointState, one name per thruster: `effort` = commanded thrust
                                (N); `position` = the ESC pulse width (µs) the node would send for
                                it, on the T200 curve of `thrust_curve` (1500 = stop, ±25 µs dead
                                band, 1100..1900); `velocity` empty.
  /auv/actuators/saturation     JointState, same names: `effort` = 1.0 where the commanded thrust
                                sits on a limit this step, 0.0 elsewhere (per-step flags).
  /auv/control/wrench_achieved  WrenchStamped: B · delivered thrust.
  /auv/actuators/state          JointState: `effort` = delivered thrust (N), the exact mean of each
                                motor transfer function over [t_k, t_k+1).

Exactly one step per stamp: a wrench (or, for fin-and-propeller vehicles, odometry) with another stamp than
the awaited step t_k (stale, a duplicate, injected) is refused and counted, so the motor models
advance once per control step whatever arrives.

Refusals and faults, all on /diagnostics (sim-time driven):
* a NaN/inf wrench is rejected (WARN); if no valid wrench for the step follows within the
  lockstep grace, the step runs on the last valid wrench; a NaN never reaches a motor;
* watchdog: no valid wrench for `watchdog_timeout` s of sim time (stamps, never a wall timer)
  -> commanded thrust zero and ERROR "no valid wrench for X s"; back to OK on the next valid one;
* DOFs the thruster layout cannot push alone are listed at start-up (`unactuated`), and a
  demand on one draws a WARN each step it is made.
* failed thrusters: the live `failed_thrusters` parameter (thruster names, default []) takes
  them out of the allocation (columns removed, `allocation.ReducedAllocator`; they are commanded
  0 N), `unactuated` is re-checked on the remaining columns and the change is an event on
  /diagnostics with the status values `failed_thrusters` and `unactuated`. Unknown names are
  refused. The `failure_reports` parameter (entries `name@seconds`, default [], computed by bringup
  from the scenario's `faults.thrusters[].at + reported_after`) adds each thruster to that set at
  the first wrench stamped >= seconds, by setting the parameter (so it reads back as set),
  deterministically in sim time.

Fin-and-propeller vehicles (an `nps_auv2` vehicle file, e.g. `sdv`): the same four outputs per step, but from
`fins_propeller_actuation` (fins + propeller, whose authority depends on speed). The node then also
subscribes to /auv/odometry/filtered and computes step t_k only once it holds both the wrench and
the odometry stamped t_k (surge = twist.linear.x, taken as the speed through the water; a
non-finite twist is rejected and the last good speed held). JointStates name
[rudder, stern_planes, bow_planes, propeller]: `position` = fin angle (rad, propeller 0.0),
`velocity` = shaft speed (rad/s, fins 0.0), `effort` = the propeller's net surge force (N, fins
0.0); command = commanded values, state = interval means of the actuator lags; saturation
`effort` = 1.0 for a fin on its limit or a clamped rpm. Below the fin minimum speed the status is
WARN "no fin authority below X m/s". `unactuated` lists sway, heave and roll: the fins serve only
pitch and yaw moments, the propeller surge. The `allocator` parameters do not apply.
"""

from __future__ import annotations

import math

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from auv_common import topics
from auv_common.actuation import RAD_S_PER_RPM
from auv_common.actuators import allocation_matrix
from auv_common.finite import non_finite_problem
from auv_common.lockstep import StepJoin
from auv_common.parameters import spec_table
from auv_common.registry import Registry
from auv_common.ros.conversions import time_msg, wrench_from_msg, wrench_to_msg
from auv_common.ros.diagnostics import Diagnostics
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.lockstep_port import LockstepPort
from auv_common.ros.node_main import run_node
from auv_common.ros.parameters import check_against_specs, declare_from_specs, frame_ids, guard_live_parameters
from auv_common.stamp_order import ForwardStamps
from auv_common.stamps import stamp_to_ns
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_control.allocators import ALLOCATORS, AllocationSettings, make_allocator
from auv_control.fins_propeller_actuation import FinsPropellerActuation, FinsPropellerStep
from auv_control.motor_model import MotorBank
from auv_control.parameters import THRUSTER_PARAMETERS, parse_failure_reports
from auv_control.thrust_curve import ThrustCurve
from auv_control.watchdog import Watchdog

THRUSTER_SPECS = spec_table(THRUSTER_PARAMETERS)
DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
TOPIC_WRENCH = topics.WRENCH
TOPIC_COMMAND = topics.ACTUATOR_COMMAND
TOPIC_SATURATION = topics.ACTUATOR_SATURATION
TOPIC_STATE = topics.ACTUATOR_STATE
TOPIC_ACHIEVED = topics.WRENCH_ACHIEVED
TOPIC_ODOM = topics.ESTIMATE
FINS_PROPELLER_UNACTUATED = [1, 2, 3]  # sway, heave, roll: the fin allocator weights pitch and yaw only


def _valid_timeout(value: object) -> bool:
    return isinstance(value, float) and math.isfinite(value) and value > 0.0


class ThrusterNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("thrusters")
        declare_from_specs(self, THRUSTER_PARAMETERS)
        self.base_frame = frame_ids(self)[1]
        self.failed = [str(name) for name in self.get_parameter("failed_thrusters").value]

        self.vehicle = load_vehicle(vehicle_file(self.get_parameter("vehicle").value))
        ACTUATION_BACKENDS.get_factory(self.vehicle.actuation)(self)

    def _init_thrusters(self) -> None:
        """Thrusters: allocation over the working ones, motor models, the wrench alone as input."""
        self.thrusters_can_fail = True
        thrusters = self.vehicle.thrusters
        self.names = [t.name for t in thrusters]
        if self._refuse_failed(self.failed):
            raise ValueError(f"parameter 'failed_thrusters': {self._refuse_failed(self.failed)}")
        self.scheduled_faults = self._scheduled_faults()
        self.B = allocation_matrix(thrusters)
        self.f_min = np.array([t.min_thrust for t in thrusters])
        self.f_max = np.array([t.max_thrust for t in thrusters])
        allocator = self.get_parameter("allocator").value
        if allocator not in ALLOCATORS:
            raise ValueError(f"parameter 'allocator': {ALLOCATORS.unknown(allocator)}")
        self.allocator = self._make_allocator(allocator)
        dt = 1.0 / float(self.get_parameter("control_rate").value)
        self.motors = MotorBank([t.motor_num for t in thrusters], [t.motor_den for t in thrusters], dt)
        self.curve = ThrustCurve(max_thrust=self.f_max, min_thrust=self.f_min)
        timeout = self._init_watchdog()

        self.last_wrench = np.zeros(6)
        self.unactuated = self.allocator.unactuated
        self.diagnostics = Diagnostics(self)
        self._init_lockstep((TOPIC_WRENCH,), self._step)
        self.diagnostics.set_status(
            DiagnosticStatus.OK,
            "ready",
            allocator=allocator,
            thrusters=len(self.names),
            unactuated=",".join(DOF_NAMES[i] for i in self.unactuated) or "none",
            failed_thrusters=",".join(self.failed) or "none",
            watchdog_timeout=float(timeout),
        )

    def _init_lockstep(self, inputs: tuple[str, ...], step) -> None:
        """Outputs and inputs on the lockstep QoS; `step(t_ns, inputs)` answers each awaited step once."""
        self.port = LockstepPort(self, self.diagnostics)
        self.join = StepJoin(inputs, self.port.step_ns)
        self._step_handler = step
        self.command_pub = self.port.publisher(JointState, TOPIC_COMMAND)
        self.saturation_pub = self.port.publisher(JointState, TOPIC_SATURATION)
        self.achieved_pub = self.port.publisher(WrenchStamped, TOPIC_ACHIEVED)
        self.state_pub = self.port.publisher(JointState, TOPIC_STATE)
        if self.get_parameter("free_running").value:
            self._init_free_running(inputs)
            return
        self.port.subscription(WrenchStamped, TOPIC_WRENCH, lambda m: self._on_input(TOPIC_WRENCH, m))
        if TOPIC_ODOM in inputs:
            self.port.subscription(Odometry, TOPIC_ODOM, lambda m: self._on_input(TOPIC_ODOM, m))
        self.port.waiting_for = lambda: (f"step {self.join.expected_ns / 1e9:.3f} s: "
                                         f"{', '.join(map(self.port.resolve, self.join.missing())) or 'nothing'}")

    def _on_input(self, topic: str, msg) -> None:
        # Fin-and-propeller odometry: only the twist matters here (surge speed for the fin authority).
        problem = non_finite_problem(msg.twist.twist if topic == TOPIC_ODOM else msg)
        stamp = stamp_to_ns(msg.header.stamp)
        self.port.offer(topic, stamp, msg, lambda: self.join.offer(topic, stamp, msg, problem))
        self.port.settle(self.join, self._answer)

    def _answer(self) -> None:
        t_ns, inputs = self.join.take()
        self._step_handler(t_ns, inputs)

    def _init_free_running(self, inputs: tuple[str, ...]) -> None:
        """Free-running: one step (motor models advanced one control period) per wrench with a newer stamp.

        Fin-and-propeller vehicles take the surge speed from the latest valid odometry, whatever its stamp.
        """
        self.wrenches_in = ForwardStamps(self.port.resolve(TOPIC_WRENCH))
        self.latest_odometry: Odometry | None = None
        self.port.subscription(WrenchStamped, TOPIC_WRENCH, self._on_wrench_free)
        if TOPIC_ODOM in inputs:
            self.port.subscription(Odometry, TOPIC_ODOM, self._on_odometry_free)
        self.port.waiting_for = lambda: "nothing (free-running: a step per wrench)"

    def _on_wrench_free(self, msg: WrenchStamped) -> None:
        t_ns = stamp_to_ns(msg.header.stamp)
        reason = self.wrenches_in.offer(t_ns, non_finite_problem(msg))
        if reason:
            self.port.refuse(TOPIC_WRENCH, reason)
            return
        odom, self.latest_odometry = self.latest_odometry, None
        self._step_handler(t_ns, {TOPIC_WRENCH: msg, TOPIC_ODOM: odom})

    def _on_odometry_free(self, msg: Odometry) -> None:
        problem = non_finite_problem(msg.twist.twist)
        if problem:
            self.port.refuse(TOPIC_ODOM, problem)
            return
        self.latest_odometry = msg

    def _init_watchdog(self) -> float:
        """Watchdog and parameter callbacks, shared by the thruster and the fin-and-propeller paths."""
        timeout = self.get_parameter("watchdog_timeout").value
        if not _valid_timeout(timeout):
            raise ValueError(f"parameter 'watchdog_timeout' must be a float > 0 (s), got {timeout!r}")
        self.watchdog = Watchdog(timeout)
        self.watchdog_tripped = False
        guard_live_parameters(self, self._validate)
        self.add_post_set_parameters_callback(self._apply)
        return float(timeout)

    def _init_fins_propeller(self) -> None:
        """Fins + propeller: the fin-and-propeller core, the same outputs, plus the odometry for the speed."""
        self.thrusters_can_fail = False
        dt = 1.0 / float(self.get_parameter("control_rate").value)
        self.actuation = FinsPropellerActuation.from_params(self.vehicle, dt)
        self.names = list(self.actuation.names)
        if self._refuse_failed(self.failed):
            raise ValueError(f"parameter 'failed_thrusters': {self._refuse_failed(self.failed)}")
        timeout = self._init_watchdog()

        self.last_wrench = np.zeros(6)
        self.unactuated = list(FINS_PROPELLER_UNACTUATED)
        self.surge = 0.0  # last good surge speed (m/s); before any odometry: no fin authority
        self.below_min_speed = False
        self.diagnostics = Diagnostics(self)
        self._init_lockstep((TOPIC_WRENCH, TOPIC_ODOM), self._fins_propeller_step)
        self.diagnostics.set_status(
            DiagnosticStatus.OK,
            "ready",
            allocator="fins+propeller",
            actuators=",".join(self.names),
            unactuated=",".join(DOF_NAMES[i] for i in self.unactuated),
            fin_min_speed=self.actuation.min_speed,
            watchdog_timeout=float(timeout),
        )

    def _make_allocator(self, kind: str):
        """The allocator over the working thrusters (all of them unless `failed_thrusters` says otherwise)."""
        settings = AllocationSettings(dof_weights=tuple(float(w) for w in self.get_parameter("dof_weights").value),
                                      priority_first=tuple(int(i) for i in self.get_parameter("priority_first").value))
        failed = [self.names.index(n) for n in self.failed]
        return make_allocator(kind, self.B, self.f_min, self.f_max, settings, failed)

    def _refuse_failed(self, names) -> str:
        """Why this failed-thruster set is refused ("" if it is fine)."""
        if names and not self.thrusters_can_fail:
            return "a fin-and-propeller vehicle has no thrusters to fail"
        unknown = [n for n in names if n not in self.names]
        return f"unknown thrusters {unknown}, known: {self.names}" if unknown else ""

    def _scheduled_faults(self) -> list[tuple[int, str]]:
        """(sim time ns, thruster) at which this node is told of a failure (`failure_reports`), in time order."""
        reports = parse_failure_reports(self.get_parameter("failure_reports").value or [])
        problem = self._refuse_failed([name for _t, name in reports])
        if problem:
            raise ValueError(f"parameter 'failure_reports': {problem}")
        return reports

    def _apply_scheduled_faults(self, t_ns: int) -> None:
        """At the first wrench stamped >= at + reported_after, fail the thruster as the parameter would."""
        due = [name for when, name in self.scheduled_faults if when <= t_ns]
        if not due:
            return
        self.scheduled_faults = [(when, name) for when, name in self.scheduled_faults if when > t_ns]
        failed = [*self.failed, *(n for n in due if n not in self.failed)]
        result = self.set_parameters([Parameter("failed_thrusters", Parameter.Type.STRING_ARRAY, failed)])[0]
        if not result.successful:  # cannot happen for names checked at start-up; say so if it does
            self.diagnostics.event(DiagnosticStatus.ERROR, f"scheduled thruster failure {due} refused: {result.reason}")

    def _set_failed(self, names: list[str]) -> None:
        """Rebuild the allocator without these thrusters and report what the vehicle can still do."""
        before = list(self.unactuated)
        self.failed = list(dict.fromkeys(names))
        self.allocator = self._make_allocator(self.get_parameter("allocator").value)
        self.unactuated = self.allocator.unactuated
        lost = [DOF_NAMES[i] for i in self.unactuated if i not in before]
        failed = ",".join(self.failed) or "none"
        unactuated = ",".join(DOF_NAMES[i] for i in self.unactuated) or "none"
        level = DiagnosticStatus.ERROR if lost else DiagnosticStatus.WARN if self.failed else DiagnosticStatus.OK
        self.diagnostics.event(level, f"failed thrusters: {failed}; unactuated DOFs: {unactuated}"
                               + (f" (lost {','.join(lost)})" if lost else ""))
        self.diagnostics.update_values(failed_thrusters=failed, unactuated=unactuated)

    def _validate(self, params) -> SetParametersResult:
        result = check_against_specs(THRUSTER_SPECS, params)
        if not result.successful:
            return result
        for p in params:
            if p.name == "failed_thrusters" and self._refuse_failed(p.value):
                return SetParametersResult(successful=False, reason=self._refuse_failed(p.value))
        return SetParametersResult(successful=True)

    def _apply(self, params) -> None:
        for p in params:
            if p.name == "watchdog_timeout":
                last = self.watchdog.last_valid_ns
                self.watchdog = Watchdog(p.value)
                self.watchdog.last_valid_ns = last
                self.diagnostics.update_values(watchdog_timeout=float(p.value))
            if p.name == "failed_thrusters":
                self._set_failed(list(p.value))

    def _joint_state(self, t_ns: int, effort: np.ndarray, position: np.ndarray | None = None) -> JointState:
        msg = JointState()
        msg.header.stamp = time_msg(t_ns)
        msg.header.frame_id = self.base_frame
        msg.name = list(self.names)
        msg.effort = [float(v) for v in effort]
        if position is not None:
            msg.position = [float(v) for v in position]
        return msg

    def _demand(self, msg: WrenchStamped | None, t_ns: int) -> np.ndarray | None:
        """The wrench to allocate (last valid one held when `msg` is None: none came valid for the
        step), or None when the watchdog cuts thrust."""
        if msg is not None:
            self.last_wrench = wrench_from_msg(msg)
        state = self.watchdog.update(t_ns, valid=msg is not None)
        if state.tripped:
            self.diagnostics.set_status(DiagnosticStatus.ERROR, f"watchdog: {state.message}")
            if not self.watchdog_tripped:
                self.diagnostics.event(DiagnosticStatus.ERROR, f"watchdog tripped: {state.message}")
        elif self.watchdog_tripped:
            self.diagnostics.set_status(DiagnosticStatus.OK, "running")
            self.diagnostics.event(DiagnosticStatus.OK, "watchdog: valid wrench again; thrust resumed")
        self.watchdog_tripped = state.tripped
        self.diagnostics.update_values(watchdog_age=-1.0 if state.age_s is None else state.age_s)
        if state.tripped:
            return None
        asked = [DOF_NAMES[i] for i in self.unactuated if abs(self.last_wrench[i]) > 1e-9]
        if asked:
            self.diagnostics.reject(TOPIC_WRENCH, f"demand on unactuated DOF {asked} cannot be delivered")
        return self.last_wrench

    def _step(self, t_ns: int, inputs: dict) -> None:
        self._apply_scheduled_faults(t_ns)
        demand = self._demand(inputs[TOPIC_WRENCH], t_ns)
        if demand is None:
            command = np.zeros(len(self.names))
        else:
            command = np.asarray(self.allocator.thrust(demand), dtype=float)
        delivered = self.motors.interval_mean_step(command)
        saturated = (command >= self.f_max - 1e-9) | (command <= self.f_min + 1e-9)
        self.command_pub.publish(self._joint_state(t_ns, command, position=self.curve.pwm(command)))
        self.saturation_pub.publish(self._joint_state(t_ns, saturated.astype(float)))
        self.achieved_pub.publish(wrench_to_msg(self.B @ delivered, t_ns, self.base_frame))
        self.state_pub.publish(self._joint_state(t_ns, delivered))
        self.diagnostics.update_values(
            saturated_thrusters=int(np.count_nonzero(saturated)),
            saturated=",".join(n for n, s in zip(self.names, saturated, strict=True) if s) or "none",
            allocation_fallbacks=int(self.allocator.fallbacks),
        )
        self.diagnostics.tick(t_ns)


    # ------------------------------------------------------------------ fin-and-propeller vehicles

    def _fins_propeller_joint_state(self, t_ns: int, values: np.ndarray, net_force: float) -> JointState:
        msg = JointState()
        msg.header.stamp = time_msg(t_ns)
        msg.header.frame_id = self.base_frame
        msg.name = list(self.names)
        msg.position = [float(v) for v in values[:-1]] + [0.0]
        msg.velocity = [0.0] * (len(self.names) - 1) + [float(values[-1]) * RAD_S_PER_RPM]
        msg.effort = [0.0] * (len(self.names) - 1) + [float(net_force)]
        return msg

    def _fins_propeller_step(self, t_ns: int, inputs: dict) -> None:
        odom = inputs[TOPIC_ODOM]
        if odom is not None:
            self.surge = float(odom.twist.twist.linear.x)
        demand = self._demand(inputs[TOPIC_WRENCH], t_ns)
        step = self.actuation.step(demand, self.surge)
        spec = self.actuation.propeller_allocator.spec
        sat = JointState()
        sat.header.stamp = time_msg(t_ns)
        sat.header.frame_id = self.base_frame
        sat.name = list(self.names)
        sat.effort = [float(v) for v in step.saturated]
        self.command_pub.publish(
            self._fins_propeller_joint_state(t_ns, step.command, spec.thrust(float(step.command[-1]), self.surge))
        )
        self.saturation_pub.publish(sat)
        self.achieved_pub.publish(wrench_to_msg(step.achieved, t_ns, self.base_frame))
        self.state_pub.publish(
            self._fins_propeller_joint_state(t_ns, step.delivered, spec.thrust(float(step.delivered[-1]), self.surge))
        )
        self._report_fins_propeller(step)
        self.diagnostics.tick(t_ns)

    def _report_fins_propeller(self, step: FinsPropellerStep) -> None:
        if not self.watchdog_tripped:
            message = f"no fin authority below {self.actuation.min_speed:g} m/s"
            if step.below_min_speed:
                self.diagnostics.set_status(DiagnosticStatus.WARN, message)
                if not self.below_min_speed:
                    self.diagnostics.event(DiagnosticStatus.WARN, f"{message} (surge {self.surge:.3g} m/s)")
            elif self.below_min_speed:
                self.diagnostics.set_status(DiagnosticStatus.OK, "running")
            self.below_min_speed = step.below_min_speed
        self.diagnostics.update_values(
            surge_speed=self.surge,
            below_min_speed=step.below_min_speed,
            rpm_clamped=step.rpm_clamped,
            saturated=",".join(n for n, s in zip(self.names, step.saturated, strict=True) if s) or "none",
        )


# The vehicle description's `actuation` -> how this node sets itself up for it (auv_common.registry).
ACTUATION_BACKENDS: Registry = Registry("actuation back-end", {
    "thrusters": ThrusterNode._init_thrusters,
    "fins_propeller": ThrusterNode._init_fins_propeller,
})


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(ThrusterNode, args))


if __name__ == "__main__":
    main()
