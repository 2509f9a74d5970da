#!/usr/bin/env python3
"""Mission control of a running graph: pause, resume, abort, or replace the planner's mission.

    python -m auv_bringup.mission_control pause                       # hold station where the vehicle is
    python -m auv_bringup.mission_control resume
    python -m auv_bringup.mission_control abort                       # surface at the mission's surface_rate
    python -m auv_bringup.mission_control replace --point 0 5 2 --point 5 5 2     # map ENU x, y (m), depth (m)
    python -m auv_bringup.mission_control replace --mission square_small          # a mission file's way-points

pause/resume/abort call the planner's std_srvs/Trigger services (/<ns>/planner/<command>); replace
publishes a nav_msgs/Path on /<ns>/mission/replace (map frame, z = −depth; the planner flies it at
its `replacement_speed` parameter). The planner applies both at its next step boundary; a bad path
is refused with the reason on /diagnostics and the current mission goes on. Calls arrive on wall
time, so a run using them is not reproducible: for reproducible runs use the scenario's `commands`.
Exit status: 0 done, 1 no planner answered / no subscriber, 2 bad arguments.
"""

from __future__ import annotations

import argparse
import sys
import time

from auv_bringup.graph import ros_environment
from auv_common import topics
from auv_common.dds import PROFILE_VARIABLES


def parse(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("command", choices=("pause", "resume", "abort", "replace"))
    parser.add_argument("--namespace", default=topics.DEFAULT_NAMESPACE, help="the graph's namespace (default auv)")
    parser.add_argument("--point", nargs=3, type=float, action="append", metavar=("X", "Y", "DEPTH"),
                        help="replace: a way-point in map ENU (m) and depth (m, down); repeat in order")
    parser.add_argument("--mission", help="replace: the way-points of this mission file (name or path)")
    parser.add_argument("--timeout", type=float, default=10.0, help="wall seconds to wait for the planner")
    args = parser.parse_args(argv)
    if args.command == "replace" and bool(args.point) == bool(args.mission):
        parser.error("replace needs either --point ... or --mission")
    return args


def mission_points(name_or_path: str) -> list[tuple[float, float, float]]:
    """The way-points (map ENU x, y, depth) of a mission file, name or path; ConfigError if it is bad."""
    from auv_guidance.mission import load_mission, mission_file

    mission = load_mission(mission_file(name_or_path))
    return [(w.east, w.north, w.depth) for w in mission.waypoints]


def replacement_path(points: list[tuple[float, float, float]]):
    """nav_msgs/Path in map ENU (z = -depth) of way-points (x, y, depth)."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg

    msg = PathMsg()
    msg.header.frame_id = "map"
    for x, y, depth in points:
        pose = PoseStamped()
        pose.header.frame_id = "map"
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = float(x), float(y), -float(depth)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def send(node, executor, command: str, namespace: str, points: list | None,  # noqa: ANN001 - rclpy node, executor
         timeout: float) -> tuple[int, str, bool]:
    """Do `command` on the planner of /<namespace> through `node`: (exit status, the line to print, whether
    the line is the planner's answer). 0 done (replace: published), 1 no planner answered or it refused."""
    from nav_msgs.msg import Path as PathMsg
    from std_srvs.srv import Trigger

    ns = topics.check_namespace(namespace)
    deadline = time.monotonic() + timeout
    if command == "replace":
        pub = node.create_publisher(PathMsg, f"/{ns}/mission/replace", 10)
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.05)  # DDS discovery runs in its own threads
        if pub.get_subscription_count() < 1:
            return 1, f"no planner subscribes to /{ns}/mission/replace", False
        pub.publish(replacement_path(points))
        time.sleep(0.5)  # let DDS deliver before the participant goes away
        return 0, (f"replacement of {len(points)} way-points published on /{ns}/mission/replace "
                   "(the planner says on /diagnostics whether it takes it: auv diag)"), True
    client = node.create_client(Trigger, f"/{ns}/planner/{command}")
    if not client.wait_for_service(timeout_sec=timeout):
        return 1, f"no /{ns}/planner/{command} service", False
    future = client.call_async(Trigger.Request())
    executor.spin_until_future_complete(future, timeout_sec=max(0.1, deadline - time.monotonic()))
    if not future.done():
        return 1, f"/{ns}/planner/{command}: no answer", False
    result = future.result()
    return (0 if result.success else 1), result.message, True


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    import os

    points = [tuple(p) for p in args.point] if args.point else None
    if args.mission:
        from auv_common.config import ConfigError

        try:
            points = mission_points(args.mission)
        except (ConfigError, FileNotFoundError) as exc:
            print(f"mission_control: --mission: {' '.join(str(exc).split())}", file=sys.stderr)
            return 2
    env = ros_environment()  # loopback discovery; the caller's ROS_DOMAIN_ID (the graph's)
    os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "RMW_IMPLEMENTATION",
                                                *PROFILE_VARIABLES) if k in env})
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("mission_control", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        code, line, answered = send(node, executor, args.command, args.namespace, points, args.timeout)
        print(line, file=sys.stdout if answered else sys.stderr)  # the planner's answer, even a refusal
        return code
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


if __name__ == "__main__":
    raise SystemExit(main())
