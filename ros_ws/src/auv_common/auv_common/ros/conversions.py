"""Messages <-> cores: sim-time stamps, odometry, references, the leg, figures, wrenches and the water current.

What each message means on this graph is auv_common.wire (docs/wire.md); these functions follow it.

All frame changes go through `auv_common.frames`, so ENU/FLU appears on the wire and NED/FRD in
the cores, nowhere mixed. Frame ids are arguments (the nodes' `frames.*` parameters), defaulting
to REP-105's `map` and `base_link`. Messages are made by `fast_messages.new` (equal to the class's
constructor, without its cost).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import JointState

from auv_common import frames, wire
from auv_common.frames import BASE_FRAME, MAP_FRAME
from auv_common.nav_types import NavState, Reference
from auv_common.ros.fast_messages import new
from auv_common.stamps import NS_PER_S


def time_msg(t_ns: int) -> Time:
    """Integer nanoseconds to a builtin Time (exact, no float rounding)."""
    return Time(sec=int(t_ns // NS_PER_S), nanosec=int(t_ns % NS_PER_S))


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
    return out.reshape(-1)  # the field's setter copies it into its own float64 array


def nav_state_to_odometry(
    state: NavState,
    t_ns: int,
    pose_cov_ned: np.ndarray | None = None,
    twist_cov_body: np.ndarray | None = None,
    map_frame: str = MAP_FRAME,
    base_frame: str = BASE_FRAME,
) -> Odometry:
    """NED/FRD state to a REP-105 Odometry: pose in `map` (ENU), twist in `base_link` (FLU).

    Covariances: position block rotated NED->ENU; attitude block rotated with the body-axis
    permutation FRD->FLU (small-angle rotation-vector covariance, as REP-103 prescribes fixed axes).
    """
    msg = new(Odometry)
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = map_frame
    msg.child_frame_id = base_frame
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


def odometry_to_nav_state(msg: Odometry, current: TwistWithCovarianceStamped | None = None) -> NavState:
    """Inverse of nav_state_to_odometry (covariances dropped); `current` (current_to_msg) fills current_ned."""
    pos = msg.pose.pose.position
    lin = msg.twist.twist.linear
    ang = msg.twist.twist.angular
    return NavState(
        position_ned=frames.enu_to_ned(np.array([pos.x, pos.y, pos.z])),
        quaternion=frames.quat_enu_flu_to_ned_frd(_quat_from_msg(msg.pose.pose.orientation)),
        velocity_body=np.concatenate(
            [frames.flu_to_frd(np.array([lin.x, lin.y, lin.z])), frames.flu_to_frd(np.array([ang.x, ang.y, ang.z]))]
        ),
        current_ned=None if current is None else current_from_msg(current),
    )


def current_to_msg(current_ned: np.ndarray, cov_ned: np.ndarray, t_ns: int, vertical_var: float,
                   map_frame: str = MAP_FRAME) -> TwistWithCovarianceStamped:
    """The water current as a twist of the water in `map` (ENU linear velocity; angular not measured, -1).

    cov_ned: 2 x 2 covariance of [c_N, c_E]; the vertical, not estimated, gets vertical_var.
    """
    msg = new(TwistWithCovarianceStamped)
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = map_frame
    e, n, u = frames.ned_to_enu(np.asarray(current_ned, dtype=float))
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = float(e), float(n), float(u)
    cov = np.zeros((6, 6))
    c = np.asarray(cov_ned, dtype=float)
    cov[0, 0], cov[1, 1], cov[0, 1], cov[1, 0] = c[1, 1], c[0, 0], c[0, 1], c[1, 0]  # (E, N) from (N, E)
    cov[2, 2] = vertical_var
    cov[3, 3] = cov[4, 4] = cov[5, 5] = -1.0
    msg.twist.covariance = cov.reshape(-1)
    return msg


def current_from_msg(msg: TwistWithCovarianceStamped) -> np.ndarray:
    """Inverse of current_to_msg: [c_N, c_E, c_D] in m/s."""
    lin = msg.twist.twist.linear
    return frames.enu_to_ned(np.array([lin.x, lin.y, lin.z], dtype=float))


def reference_to_odometry(ref: Reference, t_ns: int, map_frame: str = MAP_FRAME,
                          base_frame: str = BASE_FRAME) -> Odometry:
    """A guidance reference as Odometry: desired pose in `map`, feed-forward twist in `base_link`.

    The leg the reference follows (Reference.course) is not in it: it travels on guidance/leg
    (leg_to_path), joined by stamp (auv_common.wire).
    """
    half = 0.5 * ref.yaw
    q_ned = np.array([math.cos(half), 0.0, 0.0, math.sin(half)])
    velocity = np.concatenate([ref.velocity_body, [0.0, 0.0, ref.yaw_rate]])
    return nav_state_to_odometry(NavState(ref.position_ned, q_ned, velocity), t_ns, map_frame=map_frame,
                                 base_frame=base_frame)


def odometry_to_reference(msg: Odometry, leg: Path | None = None) -> Reference:
    """The reference of an Odometry (reference_to_odometry), its course from the leg of the same step, if any."""
    state = odometry_to_nav_state(msg)
    w, _x, _y, z = state.quaternion
    ends = None if leg is None else leg_from_path(leg)
    return Reference(
        position_ned=state.position_ned,
        yaw=frames.wrap_angle(2.0 * math.atan2(z, w)),
        velocity_body=state.velocity_body[:3].copy(),
        yaw_rate=float(state.velocity_body[5]),
        course=None if ends is None else wire.leg_course(*ends),
    )


def leg_to_path(leg: tuple[np.ndarray, np.ndarray] | None, t_ns: int, map_frame: str = MAP_FRAME) -> Path:
    """The active leg (start, end NED) as guidance/leg: a two-pose Path in map ENU; None = no pose (no leg)."""
    path = Path()
    path.header.stamp = time_msg(t_ns)
    path.header.frame_id = map_frame
    if leg is None:
        return path
    course = wire.leg_course(*leg)
    yaw_enu = 0.5 * math.pi - course  # the course as a heading about map z (ENU: 0 = east, counter-clockwise)
    for point in leg:
        pose = PoseStamped()
        pose.header = path.header
        x, y, z = frames.ned_to_enu(point)
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = float(x), float(y), float(z)
        pose.pose.orientation.w, pose.pose.orientation.z = math.cos(0.5 * yaw_enu), math.sin(0.5 * yaw_enu)
        path.poses.append(pose)
    return path


def leg_problem(msg: Path) -> str:
    """Why a guidance/leg message is not a leg ('' if it is): two poses or none (auv_common.wire.LEG_POSES)."""
    if len(msg.poses) not in (0, len(wire.LEG_POSES)):
        return f"a leg has {len(wire.LEG_POSES)} poses (start, end) or none, got {len(msg.poses)}"
    return ""


def leg_from_path(msg: Path) -> tuple[np.ndarray, np.ndarray] | None:
    """Inverse of leg_to_path: (start, end) NED, or None for no leg. ValueError if it is not a leg."""
    problem = leg_problem(msg)
    if problem:
        raise ValueError(problem)
    if not msg.poses:
        return None
    start, end = (frames.enu_to_ned(np.array([p.pose.position.x, p.pose.position.y, p.pose.position.z]))
                  for p in msg.poses)
    return start, end


def figures_to_msg(values: Mapping[str, float | None], t_ns: int) -> JointState:
    """mission/figures: the figures (auv_common.wire.FIGURES) as numbers, stamped with the step."""
    msg = JointState()
    msg.header.stamp = time_msg(t_ns)
    msg.name = list(wire.FIGURES)
    msg.position = wire.figure_values(values)
    return msg


def figures_from_msg(msg: JointState) -> dict[str, float]:
    """Inverse of figures_to_msg: {figure: value} (NaN = not known). ValueError if not this wire version's."""
    return wire.figures_from(list(msg.name), list(msg.position))


def wrench_to_msg(tau_frd: np.ndarray, t_ns: int, base_frame: str = BASE_FRAME) -> WrenchStamped:
    msg = new(WrenchStamped)
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = base_frame
    tau = frames.wrench_frd_to_flu(tau_frd)
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(v) for v in tau[:3])
    msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = (float(v) for v in tau[3:])
    return msg


def wrench_from_msg(msg: WrenchStamped) -> np.ndarray:
    f, m = msg.wrench.force, msg.wrench.torque
    return frames.wrench_flu_to_frd(np.array([f.x, f.y, f.z, m.x, m.y, m.z]))


