"""Glue shared by every node: QoS, sim-time stamps, message <-> core conversions, NaN guards.

This is the only module besides the nodes that imports rclpy. All frame changes go through
`frames`, so ENU/FLU appears on the wire and NED/FRD in the cores, nowhere mixed.
"""

from __future__ import annotations

import math
import sys
import traceback
from collections.abc import Callable, Iterable

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

from auv_dynamics import frames
from auv_dynamics.nav_types import NavState, Reference
from auv_dynamics.stamps import stamp_to_ns

NS_PER_S = 1_000_000_000

# Lockstep topics must never drop a sample: reliable, deep history, and transient local, so a
# reader whose match with a writer completes only after the writer's first messages (DDS matches
# each side on its own schedule) still receives them. Consumers are idempotent by stamp
# (`auv_dynamics.lockstep`), so a re-delivered sample can never be fused twice.
LOCKSTEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=200,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
# Published once, delivered to late joiners (mission path).
LATCHED_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

MAP_FRAME = "map"
BASE_FRAME = "base_link"


# --------------------------------------------------------------------------- time


def time_msg(t_ns: int) -> Time:
    """Integer nanoseconds to a builtin Time (exact, no float rounding)."""
    return Time(sec=int(t_ns // NS_PER_S), nanosec=int(t_ns % NS_PER_S))


def stamp_ns(stamp: Time) -> int:
    return stamp_to_ns(stamp)


def seconds(t_ns: int) -> float:
    return t_ns / NS_PER_S


def ns_from_seconds(t: float) -> int:
    return int(round(t * NS_PER_S))


# --------------------------------------------------------------------------- validation


_FLOAT_TYPES = {"double", "float"}
_LAYOUTS: dict[type, list[tuple[str, str]]] = {}


def _layout(cls: type) -> list[tuple[str, str]]:
    """Per message class, the fields worth checking: ('f', name) floats, ('a', name) float arrays,
    ('m', name) nested messages, ('s', name) sequences of messages. Computed once per class."""
    layout = _LAYOUTS.get(cls)
    if layout is None:
        layout = []
        for name, type_name in cls.get_fields_and_field_types().items():
            base = type_name.split("[")[0].removeprefix("sequence<").rstrip(">").split(",")[0]
            is_array = "[" in type_name or type_name.startswith("sequence<")
            if base in _FLOAT_TYPES:
                layout.append(("a" if is_array else "f", name))
            elif "/" in base:
                layout.append(("s" if is_array else "m", name))
        _LAYOUTS[cls] = layout
    return layout


def non_finite_fields(msg: object, prefix: str = "") -> list[str]:
    """Names of every float field of a ROS message that is NaN or infinite (recursively)."""
    bad: list[str] = []
    for kind, name in _layout(type(msg)):
        value = getattr(msg, name)
        if kind == "f":
            if not math.isfinite(value):
                bad.append(f"{prefix}{name}")
        elif kind == "a":
            if len(value) and not np.all(np.isfinite(value)):
                bad.extend(f"{prefix}{name}[{i}]" for i, v in enumerate(value) if not math.isfinite(v))
        elif kind == "m":
            bad.extend(non_finite_fields(value, f"{prefix}{name}."))
        else:
            for i, item in enumerate(value):
                bad.extend(non_finite_fields(item, f"{prefix}{name}[{i}]."))
    return bad


def take_queued(subscription) -> list:
    """Every message already queued on a subscription, taken without another executor pass.

    The executor takes one message per wake-up and rebuilds its wait set each time; a burst of
    samples (five IMU messages per control step) is far cheaper drained in one callback.
    """
    out = []
    with subscription.handle:
        while (taken := subscription.handle.take_message(subscription.msg_type, subscription.raw)) is not None:
            out.append(taken[0])
    return out


# --------------------------------------------------------------------------- conversions


def _quat_to_msg(q_wxyz: np.ndarray, target) -> None:
    target.w, target.x, target.y, target.z = (float(c) for c in q_wxyz)


def _quat_from_msg(q) -> np.ndarray:
    return np.array([q.w, q.x, q.y, q.z], dtype=float)


def _cov6_to_ros(cov_world: np.ndarray | None, cov_rot: np.ndarray | None, convert_world, convert_rot):
    """Assemble a row-major 6x6 ROS covariance from NED/FRD blocks."""
    out = np.zeros((6, 6))
    if cov_world is not None:
        out[:3, :3] = convert_world(cov_world)
    if cov_rot is not None:
        out[3:, 3:] = convert_rot(cov_rot)
    return [float(v) for v in out.reshape(-1)]


def nav_state_to_odometry(
    state: NavState,
    t_ns: int,
    pose_cov_ned: np.ndarray | None = None,
    twist_cov_body: np.ndarray | None = None,
) -> Odometry:
    """NED/FRD state to a REP-105 Odometry: pose in `map` (ENU), twist in `base_link` (FLU).

    Covariances: position block rotated NED->ENU; attitude block rotated with the body-axis
    permutation FRD->FLU (small-angle rotation-vector covariance, as REP-103 prescribes fixed axes).
    """
    msg = Odometry()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = MAP_FRAME
    msg.child_frame_id = BASE_FRAME
    p = frames.ned_to_enu(state.position_ned)
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = (float(v) for v in p)
    _quat_to_msg(frames.quat_ned_frd_to_enu_flu(state.quaternion), msg.pose.pose.orientation)
    lin = frames.frd_to_flu(state.velocity_body[:3])
    ang = frames.frd_to_flu(state.velocity_body[3:])
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = (float(v) for v in lin)
    msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z = (float(v) for v in ang)
    if pose_cov_ned is not None:
        msg.pose.covariance = _cov6_to_ros(
            pose_cov_ned[:3, :3], pose_cov_ned[3:, 3:], frames.covariance_ned_to_enu, frames.covariance_frd_to_flu
        )
    if twist_cov_body is not None:
        msg.twist.covariance = _cov6_to_ros(
            twist_cov_body[:3, :3], twist_cov_body[3:, 3:], frames.covariance_frd_to_flu, frames.covariance_frd_to_flu
        )
    return msg


def odometry_to_nav_state(msg: Odometry) -> NavState:
    """Inverse of nav_state_to_odometry (covariances dropped)."""
    pos = msg.pose.pose.position
    lin = msg.twist.twist.linear
    ang = msg.twist.twist.angular
    return NavState(
        position_ned=frames.enu_to_ned(np.array([pos.x, pos.y, pos.z])),
        quaternion=frames.quat_enu_flu_to_ned_frd(_quat_from_msg(msg.pose.pose.orientation)),
        velocity_body=np.concatenate(
            [frames.flu_to_frd(np.array([lin.x, lin.y, lin.z])), frames.flu_to_frd(np.array([ang.x, ang.y, ang.z]))]
        ),
    )


def reference_to_odometry(ref: Reference, t_ns: int) -> Odometry:
    """A guidance reference as Odometry: desired pose in `map`, feed-forward twist in `base_link`."""
    half = 0.5 * ref.yaw
    q_ned = np.array([math.cos(half), 0.0, 0.0, math.sin(half)])
    velocity = np.concatenate([ref.velocity_body, [0.0, 0.0, ref.yaw_rate]])
    return nav_state_to_odometry(NavState(ref.position_ned, q_ned, velocity), t_ns)


def odometry_to_reference(msg: Odometry) -> Reference:
    state = odometry_to_nav_state(msg)
    w, _x, _y, z = state.quaternion
    return Reference(
        position_ned=state.position_ned,
        yaw=frames.wrap_angle(2.0 * math.atan2(z, w)),
        velocity_body=state.velocity_body[:3].copy(),
        yaw_rate=float(state.velocity_body[5]),
    )


def wrench_to_msg(tau_frd: np.ndarray, t_ns: int) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = BASE_FRAME
    tau = frames.wrench_frd_to_flu(tau_frd)
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(v) for v in tau[:3])
    msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = (float(v) for v in tau[3:])
    return msg


def wrench_from_msg(msg: WrenchStamped) -> np.ndarray:
    f, m = msg.wrench.force, msg.wrench.torque
    return frames.wrench_flu_to_frd(np.array([f.x, f.y, f.z, m.x, m.y, m.z]))


# --------------------------------------------------------------------------- diagnostics


def key_values(values: dict[str, object]) -> list[KeyValue]:
    return [KeyValue(key=str(k), value=_format_value(v)) for k, v in values.items()]


def _format_value(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


class Diagnostics:
    """Collects one node's health and publishes /diagnostics on sim time, deterministically.

    Publication is driven by the lockstep (`tick` with the step stamp), never by a wall timer,
    so the bag holds the same diagnostics in every run with the same seed.
    """

    def __init__(self, node: Node, period_s: float = 1.0) -> None:
        self._node = node
        self._pub = node.create_publisher(DiagnosticArray, "/diagnostics", LOCKSTEP_QOS)
        self._period_ns = ns_from_seconds(period_s)
        self._next_ns = 0
        self._name = f"{node.get_name()}"
        self._level = DiagnosticStatus.OK
        self._message = "starting"
        self._values: dict[str, object] = {}
        self._events: list[DiagnosticStatus] = []
        self.rejected: dict[str, int] = {}

    def set_status(self, level: bytes, message: str, **values: object) -> None:
        self._level = level
        self._message = message
        self._values.update(values)

    def update_values(self, **values: object) -> None:
        self._values.update(values)

    def reject(self, what: str, reason: str) -> None:
        """Record a refused input; reported at the next tick as a WARN event."""
        self.rejected[what] = self.rejected.get(what, 0) + 1
        self._events.append(
            DiagnosticStatus(
                level=DiagnosticStatus.WARN,
                name=f"{self._name}: input rejected",
                message=f"{what}: {reason}",
                hardware_id=self._name,
                values=key_values({"rejected_total": self.rejected[what]}),
            )
        )
        self._node.get_logger().warning(f"rejected {what}: {reason}", throttle_duration_sec=5.0)

    def event(self, level: bytes, message: str) -> None:
        """A one-off status (a switch, a fault) published at the next tick."""
        self._events.append(DiagnosticStatus(level=level, name=self._name, message=message, hardware_id=self._name))

    def tick(self, t_ns: int, force: bool = False) -> None:
        if not (force or self._events or t_ns >= self._next_ns):
            return
        status = DiagnosticStatus(
            level=self._level,
            name=self._name,
            message=self._message,
            hardware_id=self._name,
            values=key_values({**self._values, **{f"rejected.{k}": v for k, v in sorted(self.rejected.items())}}),
        )
        msg = DiagnosticArray()
        msg.header.stamp = time_msg(t_ns)
        msg.status = [status, *self._events]
        self._pub.publish(msg)
        self._events = []
        while self._next_ns <= t_ns:
            self._next_ns += self._period_ns


# --------------------------------------------------------------------------- lockstep


def parse_expected_subscribers(entries: Iterable[str]) -> dict[str, int]:
    """['/auv/imu/data=2', ...] -> {'/auv/imu/data': 2}; ValueError naming a malformed entry."""
    out: dict[str, int] = {}
    for entry in entries:
        topic, sep, count = str(entry).rpartition("=")
        if not sep or not topic or not count.isdigit():
            raise ValueError(f"parameter 'lockstep.expected_subscribers': entry {entry!r} is not 'topic=count'")
        out[topic] = int(count)
    return out


class LockstepPort:
    """One node's side of the step protocol: its endpoints, refusals, the invalid-input grace, status.

    * Readiness: bringup releases the simulator only when every node answers its
      `~/lockstep_status` service with success, i.e. each lockstep subscription of the node sees
      its publisher and each lockstep publisher has matched the subscribers the graph expects
      (`lockstep.expected_subscribers`, set by bringup). Each node judges its own endpoints,
      from its own side of each DDS match.
    * Stalls: the same service says which step the node waits for and what is missing, so a stall
      names the node, the topic and the stamp.
    * Grace: an input that arrived only invalid for the awaited step (a NaN) is waited for during
      `lockstep.invalid_grace` wall seconds; then the node answers with its hold output. A clean
      graph never publishes an invalid lockstep message, so this never decides a clean run.
    """

    def __init__(self, node: Node, diagnostics: Diagnostics) -> None:
        self._node = node
        self._diagnostics = diagnostics
        for name, default in (("control_rate", 10.0), ("lockstep.expected_subscribers", [""]),
                              ("lockstep.invalid_grace", 1.0)):
            if not node.has_parameter(name):
                node.declare_parameter(name, default)
        rate = float(node.get_parameter("control_rate").value)
        if not (math.isfinite(rate) and rate > 0.0):
            raise ValueError(f"parameter 'control_rate' must be a finite rate > 0 Hz, got {rate!r}")
        self.step_ns = round(NS_PER_S / rate)
        entries = [e for e in node.get_parameter("lockstep.expected_subscribers").value if e]
        self.expected_subscribers = parse_expected_subscribers(entries)
        self.grace_s = float(node.get_parameter("lockstep.invalid_grace").value)
        if not (math.isfinite(self.grace_s) and self.grace_s > 0.0):
            raise ValueError(f"parameter 'lockstep.invalid_grace' must be > 0 s, got {self.grace_s!r}")
        self.publishers: dict[str, object] = {}
        self.subscriptions: dict[str, object] = {}
        self.waiting_for: Callable[[], str] = lambda: "nothing"
        self._grace_timer = None
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._service = node.create_service(Trigger, "~/lockstep_status", self._on_status)
        node.add_post_set_parameters_callback(self._on_parameters)

    def _on_parameters(self, params) -> None:
        """The grace is live (validated by the node's own on-set callback against its specs)."""
        for p in params:
            if p.name == "lockstep.invalid_grace":
                self.grace_s = float(p.value)

    def publisher(self, msg_type, topic: str):
        pub = self._node.create_publisher(msg_type, topic, LOCKSTEP_QOS)
        self.publishers[topic] = pub
        return pub

    def subscription(self, msg_type, topic: str, callback):
        sub = self._node.create_subscription(msg_type, topic, callback, LOCKSTEP_QOS)
        self.subscriptions[topic] = sub
        return sub

    def refuse(self, topic: str, reasons: str | Iterable[str]) -> None:
        for reason in [reasons] if isinstance(reasons, str) else reasons:
            if reason:
                self._diagnostics.reject(topic, reason)

    def unmatched(self) -> list[str]:
        """Endpoints not yet matched as the graph needs them, seen from this node's side."""
        out = []
        for topic, sub in sorted(self.subscriptions.items()):
            if sub.get_publisher_count() < 1:
                out.append(f"subscription {topic}: no publisher matched")
        for topic, pub in sorted(self.publishers.items()):
            need = self.expected_subscribers.get(topic, 0)
            have = pub.get_subscription_count()
            if have < need:
                out.append(f"publisher {topic}: {have} of {need} subscribers matched")
        return out

    def _on_status(self, _request, response):
        missing = self.unmatched()
        response.success = not missing
        response.message = ("unmatched: " + "; ".join(missing)) if missing else f"ready; awaits {self.waiting_for()}"
        return response

    def settle(self, join, answer: Callable[[], None]) -> None:
        """After an offer: answer the step if complete, else start the grace if an input came only invalid.

        On expiry the invalid inputs are given up (the step goes on without them, reported) and the
        step is answered once nothing else is missing.
        """
        if join.complete():
            self.disarm_grace()
            answer()
        elif join.grace_due():

            def give_up() -> None:
                given = join.give_up_invalid()
                self._diagnostics.event(
                    DiagnosticStatus.WARN,
                    f"no valid {', '.join(given)} for step {join.expected_ns / NS_PER_S:.3f} s within "
                    f"{self.grace_s:g} s; the step goes on without it",
                )
                self.settle(join, answer)

            self.arm_grace(give_up)

    def arm_grace(self, on_expire: Callable[[], None]) -> None:
        """Start the invalid-input grace (once per step); on expiry `on_expire` answers with holds."""
        if self._grace_timer is not None:
            return

        def expire() -> None:
            self.disarm_grace()
            on_expire()

        self._grace_timer = self._node.create_timer(self.grace_s, expire, clock=self._steady)

    def disarm_grace(self) -> None:
        if self._grace_timer is not None:
            self._grace_timer.cancel()
            self._node.destroy_timer(self._grace_timer)
            self._grace_timer = None


# --------------------------------------------------------------------------- parameters


def declare_parameters(node: Node, values: dict[str, object]) -> None:
    for name, default in values.items():
        node.declare_parameter(name, default)


def parameter_values(node: Node, names: Iterable[str]) -> dict[str, object]:
    return {name: node.get_parameter(name).value for name in names}


# --------------------------------------------------------------------------- process entry


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Standard main: start, spin, stop cleanly on SIGINT/SIGTERM; a crash exits non-zero.

    A configuration error raised while building the node is printed as one clear line (exit 2);
    an exception while running is a crash (traceback, exit 1), so the bringup stops the run.
    """
    rclpy.init(args=args if args is not None else sys.argv)
    node: Node | None = None
    code = 0
    try:
        try:
            node = factory()
        except (ValueError, InvalidParameterValueException, InvalidParameterTypeException) as exc:
            # ConfigError, parameter validation, a value its descriptor refuses: one line, exit 2
            print(f"start-up failed: {exc}", file=sys.stderr)
            return 2
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0
    except Exception as exc:  # noqa: BLE001 - a crash must be loud and non-zero, never silent
        if not rclpy.ok():
            # Shutdown was requested (SIGINT/SIGTERM) and a callback ran into the invalid context:
            # that is the stop, not a crash.
            print(f"stopped while a callback ran: {exc}", file=sys.stderr)
            code = 0
        else:
            traceback.print_exc()
            code = 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


# --------------------------------------------------------------------------- parameter specs


_SPEC_TYPES = {
    "bool": "PARAMETER_BOOL", "integer": "PARAMETER_INTEGER", "double": "PARAMETER_DOUBLE",
    "string": "PARAMETER_STRING", "bool_array": "PARAMETER_BOOL_ARRAY", "integer_array": "PARAMETER_INTEGER_ARRAY",
    "double_array": "PARAMETER_DOUBLE_ARRAY", "string_array": "PARAMETER_STRING_ARRAY",
}


def spec_descriptor(spec):  # noqa: ANN001, ANN201 - ParamSpec -> ParameterDescriptor
    """The ROS descriptor of a ParamSpec: type, description, read_only, range when both bounds are given,
    and the choices / strict lower bound / pattern / length as additional_constraints text."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType

    descriptor = ParameterDescriptor(
        name=spec.name, type=getattr(ParameterType, _SPEC_TYPES[spec.ros_type]), description=spec.description,
        read_only=spec.read_only,
    )
    if spec.minimum is not None and spec.maximum is not None:
        if spec.element_type == "double":
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(spec.minimum), to_value=float(spec.maximum), step=0.0)]
        elif spec.element_type == "integer":
            descriptor.integer_range = [IntegerRange(from_value=int(spec.minimum), to_value=int(spec.maximum), step=0)]
    notes = []
    if spec.choices is not None:
        notes.append(f"one of {', '.join(spec.choices)}")
    if spec.exclusive_minimum:
        notes.append(f"> {spec.minimum:g}")
    if spec.pattern is not None:
        notes.append(f"entries match {spec.pattern}")
    if spec.length is not None:
        notes.append(f"{spec.length} entries")
    descriptor.additional_constraints = "; ".join(notes)
    return descriptor


def declare_from_specs(node: Node, specs) -> None:  # noqa: ANN001 - Iterable[ParamSpec]
    """Declare every spec with its descriptor. A spec with default None is declared typed and unset;
    one with an empty-list default is declared dynamically typed (rclpy cannot type []).

    An integer override of a double parameter (YAML `100`) is taken as 100.0 instead of failing the
    declaration; a parameter rclpy already declared (use_sim_time) is left as it is.
    """
    from rclpy.parameter import Parameter

    overrides = getattr(node, "_parameter_overrides", {})  # rclpy keeps them here; no public accessor
    for spec in specs:
        if node.has_parameter(spec.name):
            continue
        override = overrides.get(spec.name)
        if override is not None and spec.element_type == "double" and spec.check(override.value) is None:
            overrides[spec.name] = Parameter(spec.name, value=spec.coerce(override.value))
        descriptor = spec_descriptor(spec)
        if spec.default is None:  # typed, unset: the core's own default applies
            default = getattr(Parameter.Type, _SPEC_TYPES[spec.ros_type].removeprefix("PARAMETER_"))
        elif spec.is_array and len(spec.default) == 0:
            # rclpy cannot type an empty list: declare it dynamically typed; check_against_specs keeps the type
            default = []
            descriptor.dynamic_typing = True
        else:
            default = spec.coerce(spec.default)
        node.declare_parameter(spec.name, default, descriptor)


def check_against_specs(specs_by_name, params):  # noqa: ANN001, ANN201 - Mapping[str, ParamSpec], list[Parameter]
    """SetParametersResult for an on-set-parameters callback: refuses unknown names, read-only
    parameters and values their spec refuses (type, finiteness, range, choices), naming the parameter."""
    from rcl_interfaces.msg import SetParametersResult

    for p in params:
        spec = specs_by_name.get(p.name)
        if spec is None:
            return SetParametersResult(successful=False, reason=f"'{p.name}': unknown parameter")
        if spec.read_only:
            return SetParametersResult(successful=False, reason=f"'{p.name}' is read-only while running")
        problem = spec.check(p.value)
        if problem:
            return SetParametersResult(successful=False, reason=f"'{p.name}' {problem}")
    return SetParametersResult(successful=True)


def coerce_to_specs(specs_by_name, params):  # noqa: ANN001, ANN201 - for add_pre_set_parameters_callback
    """Pre-set callback helper: an integer given for a double parameter becomes a double (ros2 param set x 100)."""
    from rclpy.parameter import Parameter

    out = []
    for p in params:
        spec = specs_by_name.get(p.name)
        if spec is not None and spec.element_type == "double" and spec.check(p.value) is None:
            p = Parameter(p.name, value=spec.coerce(p.value))
        out.append(p)
    return out


def spec_values(node: Node, specs, prefix: str = "") -> dict[str, object]:  # noqa: ANN001 - Iterable[ParamSpec]
    """{name: value} of the declared specs that have a value (typed-unset ones are left out, so the
    core's default applies); with a prefix, only names under it, with the prefix stripped (ekf.)."""
    from rclpy.parameter import Parameter

    values: dict[str, object] = {}
    for spec in specs:
        if prefix and not spec.name.startswith(prefix):
            continue
        parameter = node._parameters.get(spec.name)  # get_parameter raises on a typed-unset parameter
        if parameter is None or parameter.type_ == Parameter.Type.NOT_SET:
            continue
        values[spec.name.removeprefix(prefix)] = parameter.value
    return values
