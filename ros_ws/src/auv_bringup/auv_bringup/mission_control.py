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


def replacement_path(args: argparse.Namespace):
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg

    if args.mission:
        from auv_guidance.mission import load_mission, mission_file

        mission = load_mission(mission_file(args.mission))
        points = [(w.east, w.north, w.depth) for w in mission.waypoints]
    else:
        points = [tuple(p) for p in args.point]
    msg = PathMsg()
    msg.header.frame_id = "map"
    for x, y, depth in points:
        pose = PoseStamped()
        pose.header.frame_id = "map"
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = float(x), float(y), -float(depth)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    import os

    env = ros_environment()  # loopback discovery; the caller's ROS_DOMAIN_ID (the graph's)
    os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "RMW_IMPLEMENTATION",
                                                *PROFILE_VARIABLES) if k in env})
    import rclpy
    from nav_msgs.msg import Path as PathMsg
    from std_srvs.srv import Trigger

    ns = topics.check_namespace(args.namespace)
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("mission_control", context=context)
    try:
        deadline = time.monotonic() + args.timeout
        if args.command == "replace":
            pub = node.create_publisher(PathMsg, f"/{ns}/mission/replace", 10)
            while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
                time.sleep(0.05)  # DDS discovery runs in its own threads
            if pub.get_subscription_count() < 1:
                print(f"no planner subscribes to /{ns}/mission/replace", file=sys.stderr)
                return 1
            pub.publish(replacement_path(args))
            time.sleep(0.5)  # let DDS deliver before the participant goes away
            print(f"replacement published on /{ns}/mission/replace (see /diagnostics for acceptance)")
            return 0
        client = node.create_client(Trigger, f"/{ns}/planner/{args.command}")
        if not client.wait_for_service(timeout_sec=args.timeout):
            print(f"no /{ns}/planner/{args.command} service", file=sys.stderr)
            return 1
        from rclpy.executors import SingleThreadedExecutor

        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        future = client.call_async(Trigger.Request())
        executor.spin_until_future_complete(future, timeout_sec=max(0.1, deadline - time.monotonic()))
        if not future.done():
            print(f"/{ns}/planner/{args.command}: no answer", file=sys.stderr)
            return 1
        result = future.result()
        print(result.message)
        return 0 if result.success else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


if __name__ == "__main__":
    raise SystemExit(main())
