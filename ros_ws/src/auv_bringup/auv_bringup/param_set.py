#!/usr/bin/env python3
"""Set a parameter on a running node (there is no `ros2 param` CLI in the pip wheels).

Example, swapping the control law of a running graph (use the ROS_DOMAIN_ID bringup printed):
    ROS_DOMAIN_ID=142 python -m auv_bringup.param_set controller controller pid
A bare node name is looked up in the graph's namespace (--namespace, default auv: /auv/controller);
a name with a leading '/' is taken as the node's full name.
The value is parsed as YAML, with YAML 1.2 / JSON numbers (1.5, 1e3, 1.0e9 -> double, 3 -> integer,
true -> bool, [1, 2] -> array; PyYAML's YAML 1.1 resolver alone would read 1e3 as a string). The
parameter's type is asked of the node first: an integer given to a double (array) parameter is sent
as a double (3 -> 3.0), and a name the node does not declare is answered with its close matches.
Exit status 0 when the node accepted the value, 1 with the node's reason when it refused.
"""

from __future__ import annotations

import argparse
import difflib
import os
import re
import sys

import yaml


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads YAML 1.2 / JSON floats: an exponent without a dot or a sign (1e3, 1.0e9)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"))

# rcl_interfaces/ParameterType codes (kept here so that parsing needs no ROS import)
_DOUBLE, _DOUBLE_ARRAY = 3, 8


def parse_value(text: str) -> object:
    """A command-line value as YAML with YAML 1.2 numbers: '1e3' -> 1000.0, '3' -> 3, 'pid' -> 'pid'."""
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass


def convert_for_type(value: object, type_code: int) -> object:
    """An integer (or a list of them) for a double (array) parameter becomes a float (list); else unchanged."""
    if type_code == _DOUBLE and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if (type_code == _DOUBLE_ARRAY and isinstance(value, list)
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        return [float(v) for v in value]
    return value


def unknown_name_reason(name: str, declared: list[str]) -> str:
    """Why `name` cannot be set: the node does not declare it; its close matches, if any."""
    matches = difflib.get_close_matches(name, declared, n=5, cutoff=0.6)
    hint = f"; did you mean {', '.join(matches)}?" if matches else f"; it declares {len(declared)} parameters"
    return f"'{name}' is not a parameter of this node{hint}"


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
        declared = _ask(node, client.list_parameters(), a.timeout)
        if declared is None:
            return 1
        names = list(declared.result.names)
        if a.name not in names:
            print(f"param_set: refused: {unknown_name_reason(a.name, names)}", file=sys.stderr)
            return 1
        types = _ask(node, client.get_parameter_types([a.name]), a.timeout)
        if types is None:
            return 1
        try:
            value = convert_for_type(parse_value(a.value), types.types[0])
        except yaml.YAMLError as exc:
            print(f"param_set: '{a.value}' is not a YAML value: {exc}", file=sys.stderr)
            return 2
        answer = _ask(node, client.set_parameters([Parameter(a.name, value=value)]), a.timeout)
        if answer is None:
            return 1
        result = answer.results[0]
        if not result.successful:
            print(f"param_set: refused: {result.reason}", file=sys.stderr)
            return 1
        print(f"{a.node}: {a.name} = {value!r}")
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _ask(node, future, timeout: float):  # noqa: ANN001, ANN202 - rclpy node, Future
    """The service's answer, or None (said on stderr) when the node did not answer in time."""
    import rclpy

    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    if not future.done() or future.result() is None:
        print("param_set: no answer", file=sys.stderr)
        return None
    return future.result()


if __name__ == "__main__":
    raise SystemExit(main())
