#!/usr/bin/env python3
"""The five nodes of the graph in one process, on one executor (bringup --composed).

Still five separate nodes with their own names, parameters and topics (the same as the
multi-process graph, so the bag holds the same messages), but every message between them stays in
this process's DDS participant and one single-threaded executor (auv_common.ros.lean_executor)
runs all their callbacks: no process switch per hop. Started by bringup with
`--ros-args -r __ns:=/<ns> --params-file ...`
(the params files are keyed by the nodes' full names, so each node gets its own section).
Exit codes as a node's (auv_common.ros.node_main): 0 stopped, 1 crashed, 2 bad configuration.
"""

from __future__ import annotations

import sys
import traceback

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException

from auv_common.ros.lean_executor import LeanExecutor


def node_factories() -> list:
    """The node classes in bringup's start order (auv_bringup.graph.NODES)."""
    from auv_control.controller_node import ControllerNode
    from auv_control.thruster_node import ThrusterNode
    from auv_dynamics.simulator_node import SimulatorNode
    from auv_estimation.estimator_node import EstimatorNode
    from auv_guidance.planner_node import PlannerNode

    return [SimulatorNode, ThrusterNode, EstimatorNode, PlannerNode, ControllerNode]


def main(args: list[str] | None = None) -> int:
    rclpy.init(args=args if args is not None else sys.argv)
    nodes = []
    executor = LeanExecutor()
    code = 0
    try:
        try:
            for factory in node_factories():
                nodes.append(factory())
                executor.add_node(nodes[-1])
        except (ValueError, InvalidParameterValueException, InvalidParameterTypeException) as exc:
            print(f"start-up failed: {exc}", file=sys.stderr)
            return 2
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0
    except Exception as exc:  # noqa: BLE001 - a crash must be loud and non-zero
        if not rclpy.ok():
            print(f"stopped while a callback ran: {exc}", file=sys.stderr)
        else:
            traceback.print_exc()
            code = 1
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    raise SystemExit(main())
