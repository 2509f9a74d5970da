"""Controller node: runs the control law named by the `controller` parameter.

For each step t_k it waits for the filtered odometry, the guidance reference and the active leg
(`guidance/leg`, whose course the cross-track laws steer on: auv_common.wire) stamped t_k (and, with
`current_input`, the estimator's water current of that stamp, which fills NavState.current_ned for the
law), then publishes exactly one body wrench stamped t_k. Inputs with another stamp (stale,
duplicate, injected) are refused and counted on /diagnostics; a non-finite input is refused
and, if no valid one follows within the lockstep grace, the last valid value is used (before
any valid state or reference the wrench is zero). A non-finite law output is never sent: the
wrench is zero and /diagnostics says ERROR. The law can be swapped at run time with
`ros2 param set /controller controller <name>` (or any parameter client); an unknown name is
refused with the list of known laws, and the switch is reported on /diagnostics.

Law swaps are bumpless: the new law is initialised from the current state, reference and the last
wrench sent (`initialize_law`), so its first wrench equals the last one; in lockstep a swap set
through the parameter takes effect on the next step, and `law_schedule` (['roc@30', ...], bringup
fills it from the scenario's `control.law_schedule`) swaps at given sim times, so a swapped run is
reproducible to the byte. Each swap is a /diagnostics event stamped with its step, giving the
wrench jump (`swap_jump`, the largest |Δτ| over the six DOFs).
"""

from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter

from auv_common import topics
from auv_common.finite import non_finite_problem
from auv_common.lockstep import StepJoin
from auv_common.parameters import spec_table
from auv_common.ros.conversions import leg_problem, odometry_to_nav_state, odometry_to_reference, wrench_to_msg
from auv_common.ros.diagnostics import Diagnostics
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.lockstep_port import LockstepPort
from auv_common.ros.node_main import run_node
from auv_common.ros.parameters import (
    check_against_specs,
    declare_from_specs,
    frame_ids,
    guard_live_parameters,
    spec_values,
)
from auv_common.stamps import stamp_to_ns
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_control.laws import (
    CONTROL_LAWS,
    UnknownControlLaw,
    control_rate_problem,
    initialize_law,
    make_control_law,
)
from auv_control.parameters import CONTROLLER_PARAMETERS, controller_parameters, parse_law_schedule
from auv_control.staleness import ERROR, OK, WARN, StalenessGate, default_max_age_ns

TOPIC_ODOM = topics.ESTIMATE
TOPIC_REF = topics.REFERENCE
TOPIC_LEG = topics.LEG
TOPIC_CURRENT = topics.CURRENT
CONTROLLER_SPECS = spec_table(CONTROLLER_PARAMETERS)


class ControllerNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("controller")
        # The vehicle first: the laws' parameters are declared with that vehicle's tuned defaults.
        declare_from_specs(self, [CONTROLLER_SPECS["vehicle"]])
        self.vehicle = load_vehicle(vehicle_file(self.get_parameter("vehicle").value))
        declare_from_specs(self, controller_parameters(self.vehicle))
        name = self.get_parameter("controller").value
        if name not in CONTROL_LAWS:
            known = sorted(CONTROL_LAWS)
            raise UnknownControlLaw(f"parameter 'controller': unknown control law '{name}', known: {known}")
        self.law_name = name
        self.law = make_control_law(name, self._law_params(name), self.vehicle)
        self._pending_law: tuple[str, object] | None = None
        self._next_step_law: tuple[str, object, str] | None = None  # lockstep: swap on the next step
        self._scheduling = False
        self.law_schedule = parse_law_schedule(self.get_parameter("law_schedule").value)
        self.last_tau = np.zeros(6)
        self._swap_note: str | None = None
        guard_live_parameters(self, self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self.last_state = None
        self.last_reference = None
        self.last_current: TwistWithCovarianceStamped | None = None
        self.last_ns: int | None = None
        self.switches = 0
        self.diagnostics = Diagnostics(self)
        self.port = LockstepPort(self, self.diagnostics)
        self.last_leg: Path | None = None  # the last valid leg: its course goes with the reference
        self.current_input = bool(self.get_parameter("current_input").value)
        inputs = (TOPIC_ODOM, TOPIC_REF, TOPIC_LEG, *((TOPIC_CURRENT,) if self.current_input else ()))
        self.join = StepJoin(inputs, self.port.step_ns)
        self.base_frame = frame_ids(self)[1]
        self.pub = self.port.publisher(WrenchStamped, topics.WRENCH)
        self.diagnostics.set_status(DiagnosticStatus.OK, f"controller {name}", controller=name)
        if self.get_parameter("free_running").value:
            self._init_free_running()
            return
        self.port.subscription(Odometry, TOPIC_ODOM, lambda m: self._on_input(TOPIC_ODOM, m))
        self.port.subscription(Odometry, TOPIC_REF, lambda m: self._on_input(TOPIC_REF, m))
        self.port.subscription(Path, TOPIC_LEG, lambda m: self._on_input(TOPIC_LEG, m))
        if self.current_input:
            self.port.subscription(TwistWithCovarianceStamped, TOPIC_CURRENT,
                                   lambda m: self._on_input(TOPIC_CURRENT, m))
        self.port.waiting_for = lambda: (f"step {self.join.expected_ns / 1e9:.3f} s: "
                                         f"{', '.join(map(self.port.resolve, self.join.missing())) or 'nothing'}")

    # ------------------------------------------------------------------ parameters

    def _law_params(self, law: str, changes: dict | None = None) -> dict:
        """The law's parameters as declared, with `changes` ({full name: value}) laid over them."""
        values = {key: p.value for key, p in self.get_parameters_by_prefix(law).items()}
        for name, value in (changes or {}).items():
            if name.startswith(f"{law}."):
                values[name.removeprefix(f"{law}.")] = value
        return values

    def _validate_parameters(self, params) -> SetParametersResult:
        """Refuse before anything changes: each value against its spec (type, range, read-only), then
        the law a change would need is built here, so a law that refuses its gains refuses the set."""
        self._pending_law = None
        result = check_against_specs(CONTROLLER_SPECS, params)
        if not result.successful or self._scheduling:  # a scheduled swap builds its law itself
            return result
        changes = {p.name: p.value for p in params}
        new_name = changes.get("controller", self.law_name)
        if "controller" in changes:
            problem = control_rate_problem(new_name, float(self.get_parameter("control_rate").value))
            if problem:
                return SetParametersResult(successful=False, reason=f"parameter 'controller': {problem}")
        if "controller" in changes or any(n.startswith(f"{new_name}.") for n in changes):
            try:
                self._pending_law = (new_name, make_control_law(new_name, self._law_params(new_name, changes),
                                                                     self.vehicle))
            except ValueError as exc:
                return SetParametersResult(successful=False, reason=f"law '{new_name}' refuses it: {exc}")
        return result

    def _apply_parameters(self, _params) -> None:
        if self._pending_law is not None:
            new_name, law = self._pending_law
            self._pending_law = None
            if self.get_parameter("free_running").value:
                self._swap_law(new_name, law, None, "parameter")
            else:  # lockstep: the swap belongs to a step, so it happens (and is stamped) on the next one
                self._next_step_law = (new_name, law, "parameter")

    def _swap_law(self, new_name: str, law, t_ns: int | None, cause: str) -> None:
        """Make `law` the running law, seeded from the current state, reference and last wrench."""
        old = self.law_name
        seeded = False
        if self.last_state is not None and self.last_reference is not None:
            seeded = initialize_law(law, self.last_state, self.last_reference, self.last_tau)
        else:
            law.reset()
        self.law, self.law_name = law, new_name
        self.switches += 1
        self.diagnostics.set_status(DiagnosticStatus.OK, f"controller {new_name}", controller=new_name)
        self.diagnostics.update_values(switches=self.switches)
        change = (
            f"control law changed from '{old}' to '{new_name}'"
            if old != new_name
            else f"control law '{new_name}' re-created with new parameters"
        )
        when = "" if t_ns is None else f" at {t_ns / 1e9:.3f} s"
        self._swap_note = f"{change}{when} ({cause}{', bumpless' if seeded else ''})"
        self.get_logger().info(f"control law now '{new_name}' (was '{old}'){when}")
        if t_ns is None:
            self.diagnostics.event(DiagnosticStatus.OK, self._swap_note)
            self._swap_note = None

    def _swap_due(self, t_ns: int) -> None:
        """Lockstep: a swap asked for through the parameter, then any scheduled for this step's time."""
        if self._next_step_law is not None:
            name, law, cause = self._next_step_law
            self._next_step_law = None
            self._swap_law(name, law, t_ns, cause)
        while self.law_schedule and self.law_schedule[0][0] <= t_ns:
            at_ns, name = self.law_schedule.pop(0)
            law = make_control_law(name, self._law_params(name), self.vehicle)
            self._swap_law(name, law, t_ns, f"law_schedule {name}@{at_ns / 1e9:g}")
            self._scheduling = True
            try:  # the parameter tells what runs; the callbacks see _scheduling and build nothing
                self.set_parameters([Parameter("controller", Parameter.Type.STRING, name)])
            finally:
                self._scheduling = False

    # ------------------------------------------------------------------ lockstep

    def _on_input(self, topic: str, msg: Odometry | Path | TwistWithCovarianceStamped) -> None:
        problem = non_finite_problem(msg) or (leg_problem(msg) if topic == TOPIC_LEG else "")
        stamp = stamp_to_ns(msg.header.stamp)
        self.port.offer(topic, stamp, msg, lambda: self.join.offer(topic, stamp, msg, problem))
        self.port.settle(self.join, self._compute)

    def _compute(self) -> None:
        """Answer the awaited step once: the law on the step's inputs (or the last valid ones)."""
        t_ns, inputs = self.join.take()
        if inputs.get(TOPIC_CURRENT) is not None:
            self.last_current = inputs[TOPIC_CURRENT]
        if inputs[TOPIC_ODOM] is not None:
            self.last_state = odometry_to_nav_state(inputs[TOPIC_ODOM], self.last_current)
        if inputs[TOPIC_LEG] is not None:
            self.last_leg = inputs[TOPIC_LEG]
        if inputs[TOPIC_REF] is not None:
            self.last_reference = odometry_to_reference(inputs[TOPIC_REF], self.last_leg)
        nominal_dt = 1.0 / float(self.get_parameter("control_rate").value)
        dt = nominal_dt if self.last_ns is None else max((t_ns - self.last_ns) / 1e9, 1e-6)
        self.last_ns = t_ns
        self._swap_note = None
        self._swap_due(t_ns)
        if self.last_state is None or self.last_reference is None:
            tau = [0.0] * 6
        else:
            tau = np.asarray(self.law.compute(self.last_state, self.last_reference, dt), dtype=float)
            if not np.all(np.isfinite(tau)):
                self.diagnostics.set_status(DiagnosticStatus.ERROR, f"law '{self.law_name}' gave a non-finite wrench")
                self.diagnostics.event(DiagnosticStatus.ERROR, f"non-finite wrench at {t_ns / 1e9:.3f} s not sent")
                tau = np.zeros(6)
        tau = np.asarray(tau, dtype=float)
        if self._swap_note is not None:
            jump = float(np.max(np.abs(tau - self.last_tau)))
            self.diagnostics.update_values(swap_jump=jump, last_swap_at=t_ns / 1e9)
            self.diagnostics.event(DiagnosticStatus.OK, f"{self._swap_note}: first wrench jump {jump:.6g}")
        self.last_tau = tau
        self.pub.publish(wrench_to_msg(tau, t_ns, self.base_frame))
        self.diagnostics.tick(t_ns)


    # ------------------------------------------------------------------ free-running

    def _init_free_running(self) -> None:
        """Free-running: latest estimate and reference into the staleness gate; the law on a timer."""
        max_age = spec_values(self, CONTROLLER_PARAMETERS, "free_running.").get("max_age")
        period_ns = self.port.step_ns
        max_age_ns = default_max_age_ns(period_ns) if max_age is None else round(float(max_age) * 1e9)
        # One period of tolerance for stamps ahead of our clock: the sender may see /clock before we do.
        self.gate = StalenessGate(period_ns, max_age_ns, future_tolerance_ns=period_ns)
        self._gate_level = WARN
        self.port.subscription(Odometry, TOPIC_ODOM, self._on_estimate_free)
        self.port.subscription(Odometry, TOPIC_REF, self._on_reference_free)
        self.port.subscription(Path, TOPIC_LEG, self._on_leg_free)
        if self.current_input:
            self.port.subscription(TwistWithCovarianceStamped, TOPIC_CURRENT, self._on_current_free)
        self.port.waiting_for = lambda: "nothing (free-running: law on a timer)"
        self.diagnostics.update_values(max_age=max_age_ns / 1e9)
        self._control_timer = self.create_timer(period_ns / 1e9, self._on_control_timer)

    def _on_estimate_free(self, msg: Odometry) -> None:
        problem = non_finite_problem(msg)
        now_ns = self.get_clock().now().nanoseconds
        reason = problem or self.gate.offer_estimate(stamp_to_ns(msg.header.stamp),
                                                     odometry_to_nav_state(msg, self.last_current), now_ns)
        self.port.refuse(TOPIC_ODOM, reason)

    def _on_leg_free(self, msg: Path) -> None:
        """Free-running: the newest valid leg goes with the references that follow it."""
        problem = non_finite_problem(msg) or leg_problem(msg)
        if not problem:
            self.last_leg = msg
        self.port.refuse(TOPIC_LEG, problem)

    def _on_current_free(self, msg: TwistWithCovarianceStamped) -> None:
        """Free-running: the newest valid current goes with the next estimate (as the planner's)."""
        problem = non_finite_problem(msg)
        if problem:
            self.port.refuse(TOPIC_CURRENT, problem)
        else:
            self.last_current = msg

    def _on_reference_free(self, msg: Odometry) -> None:
        problem = non_finite_problem(msg)
        now_ns = self.get_clock().now().nanoseconds
        reason = problem or self.gate.offer_reference(stamp_to_ns(msg.header.stamp),
                                                       odometry_to_reference(msg, self.last_leg), now_ns)
        self.port.refuse(TOPIC_REF, reason)

    def _on_control_timer(self) -> None:
        t_ns = self.get_clock().now().nanoseconds
        tick = self.gate.tick(t_ns)
        tau = np.zeros(6)
        if tick.compute:
            if tick.resumed:
                self.law.reset()
            tau = np.asarray(self.law.compute(tick.state, tick.reference, tick.dt), dtype=float)
            if not np.all(np.isfinite(tau)):
                self.diagnostics.set_status(DiagnosticStatus.ERROR, f"law '{self.law_name}' gave a non-finite wrench")
                self.diagnostics.event(DiagnosticStatus.ERROR, f"non-finite wrench at {t_ns / 1e9:.3f} s not sent")
                tau = np.zeros(6)
            elif self._gate_level != OK:
                self.diagnostics.set_status(DiagnosticStatus.OK, f"controller {self.law_name}")
                self.diagnostics.event(DiagnosticStatus.OK, "inputs fresh again: control law resumed")
            self._gate_level = OK
        else:
            level = DiagnosticStatus.ERROR if tick.level == ERROR else DiagnosticStatus.WARN
            self.diagnostics.set_status(level, tick.reason)
            if tick.level != self._gate_level:
                self.diagnostics.event(level, f"at {t_ns / 1e9:.3f} s: {tick.reason}")
            self._gate_level = tick.level
        ages = {name: self.gate.age_s(name, t_ns) for name in ("estimate", "reference")}
        self.diagnostics.update_values(**{f"{name}_age": -1.0 if age is None else age for name, age in ages.items()})
        self.pub.publish(wrench_to_msg(tau, t_ns, self.base_frame))
        self.diagnostics.tick(t_ns)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(ControllerNode, args))


if __name__ == "__main__":
    main()
