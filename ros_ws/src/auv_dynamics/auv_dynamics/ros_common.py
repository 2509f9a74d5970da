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
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from auv_dynamics import frames
from auv_dynamics.nav_types import NavState, Reference
from auv_dynamics.stamps import stamp_to_ns

NS_PER_S = 1_000_000_000

# Lockstep topics must never drop a sample: reliable, deep history.
LOCKSTEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=200,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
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
        except ValueError as exc:  # ConfigError and parameter validation
            print(f"start-up failed: {exc}", file=sys.stderr)
            return 2
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0
    except Exception:  # noqa: BLE001 - a crash must be loud and non-zero, never silent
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
