#!/usr/bin/env python3
"""Set a parameter on a running node (there is no `ros2 param` CLI in the pip wheels).

Example, swapping the control law of a running graph (use the ROS_DOMAIN_ID bringup printed):
    ROS_DOMAIN_ID=142 .venv/bin/python scripts/param_set.py controller controller pid
A bare node name is looked up in the graph's namespace (--namespace, default auv: /auv/controller);
a name with a leading '/' is taken as the node's full name.
The value is parsed as YAML (1.5 -> double, 3 -> integer, true -> bool, [1, 2] -> array).
Exit status 0 when the node accepted the value, 1 with the node's reason when it refused.
"""

from __future__ import annotations

import argparse
import os
import sys

import yaml


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("node", help="node name, e.g. controller")
    parser.add_argument("name", help="parameter name, e.g. controller or pid.surge.kp")
    parser.add_argument("value", help="new value (YAML)")
    parser.add_argument("--timeout", type=float, default=10.0)
    parser.add_argument("--namespace", default="auv", help="the graph's namespace (bringup's --namespace)")
    a = parser.parse_args(argv)
    from auv_common.dds import apply_dds_environment

    apply_dds_environment()  # loopback only, the project's Fast DDS profile
    if "ROS_DOMAIN_ID" not in os.environ:
        print("set ROS_DOMAIN_ID to the graph's domain (bringup prints it); refusing to guess", file=sys.stderr)
        return 2

    import rclpy
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    rclpy.init()
    node = rclpy.create_node("param_set")
    try:
        target = a.node if a.node.startswith("/") else f"/{a.namespace.strip('/')}/{a.node}"
        client = AsyncParameterClient(node, target)
        if not client.wait_for_services(timeout_sec=a.timeout):
            print(f"param_set: node '{target}' not found on ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')}",
                  file=sys.stderr)
            return 1
        future = client.set_parameters([Parameter(a.name, value=yaml.safe_load(a.value))])
        rclpy.spin_until_future_complete(node, future, timeout_sec=a.timeout)
        if not future.done():
            print("param_set: no answer", file=sys.stderr)
            return 1
        result = future.result().results[0]
        if not result.successful:
            print(f"param_set: refused: {result.reason}", file=sys.stderr)
            return 1
        print(f"{a.node}: {a.name} = {a.value}")
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    raise SystemExit(main())
