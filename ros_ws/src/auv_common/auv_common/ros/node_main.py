"""The entry point every node's main() uses."""

from __future__ import annotations

import faulthandler
import sys
import traceback
from collections.abc import Callable

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from auv_common.ros.lean_executor import LeanExecutor


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Standard main: start, spin, stop cleanly on SIGINT/SIGTERM; a crash exits non-zero.

    A configuration error raised while building the node is printed as one clear line (exit 2);
    an exception while running is a crash (traceback, exit 1), so the bringup stops the run.
    """
    if not faulthandler.is_enabled():  # bringup sets PYTHONFAULTHANDLER; a node started by hand gets it here
        faulthandler.enable()  # a SIGSEGV (in rcl, a ctypes take) leaves every thread's traceback on stderr
    rclpy.init(args=args if args is not None else sys.argv)
    node: Node | None = None
    executor: LeanExecutor | None = None
    code = 0
    try:
        try:
            node = factory()
        except (ValueError, InvalidParameterValueException, InvalidParameterTypeException) as exc:
            # ConfigError, parameter validation, a value its descriptor refuses: one line, exit 2
            print(f"start-up failed: {exc}", file=sys.stderr)
            return 2
        executor = LeanExecutor()
        executor.add_node(node)
        executor.spin()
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
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


