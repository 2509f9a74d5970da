"""LeanExecutor runs subscriptions, timers and services as rclpy's executor does, and hands anything
else (clients, guard conditions, coroutine callbacks, tasks) to the stock implementation.

Every test waits on a condition with a generous wall deadline, never on a sleep, so a loaded
machine only makes it slower.
"""

from __future__ import annotations

import threading
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from std_msgs.msg import UInt64
from std_srvs.srv import Trigger

from auv_common.ros.graph_node import GraphNode
from auv_common.ros.lean_executor import LeanExecutor
from auv_common.ros.qos import LOCKSTEP_QOS

pytestmark = pytest.mark.node

DEADLINE_S = 60.0


@pytest.fixture
def context():
    ctx = Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.try_shutdown(context=ctx)


def spin_until(executor, condition, what: str) -> None:
    deadline = time.monotonic() + DEADLINE_S
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        executor.spin_once(timeout_sec=0.05)


def lean_listener(context, name: str, topic: str) -> tuple[GraphNode, LeanExecutor, list[int]]:
    """A GraphNode spun by a LeanExecutor that keeps every UInt64 it hears on `topic`."""
    node = GraphNode(name, context=context, start_parameter_services=False)
    executor = LeanExecutor(context=context)
    executor.add_node(node)
    got: list[int] = []
    node.create_subscription(UInt64, topic, lambda m: got.append(m.data), LOCKSTEP_QOS)
    return node, executor, got


def test_subscriptions_get_every_message_in_order_through_the_lean_path(context) -> None:
    node, executor, got = lean_listener(context, "lean_sub", "/lean_test/numbers")
    pub = node.create_publisher(UInt64, "/lean_test/numbers", LOCKSTEP_QOS)
    spin_until(executor, lambda: pub.get_subscription_count() >= 1, "the match")
    for i in range(200):
        pub.publish(UInt64(data=i))
    spin_until(executor, lambda: len(got) >= 200, "200 messages")
    assert got == list(range(200))
    assert executor._lean  # served by the lean path, not the fallback
    node.destroy_node()


def test_timers_fire_and_a_timer_destroyed_in_its_own_callback_is_not_called_again(context) -> None:
    node = GraphNode("lean_timer", context=context, start_parameter_services=False)
    executor = LeanExecutor(context=context)
    executor.add_node(node)
    ticks, once = [], []
    node.create_timer(0.01, lambda: ticks.append(time.monotonic()))

    def fire_once() -> None:
        once.append(1)
        node.destroy_timer(one_shot)

    one_shot = node.create_timer(0.005, fire_once)
    spin_until(executor, lambda: len(ticks) >= 10, "ten ticks")
    assert once == [1]
    assert executor._lean
    node.destroy_node()


def test_services_answer_a_client_of_another_executor(context) -> None:
    server = GraphNode("lean_server", context=context)  # with the six parameter services too
    server.create_service(Trigger, "/lean_test/trigger", lambda _req, res: setattr(res, "success", True) or res)
    lean = LeanExecutor(context=context)
    lean.add_node(server)
    thread = threading.Thread(target=lean.spin, daemon=True)
    thread.start()
    client_node = rclpy.create_node("lean_client", context=context, start_parameter_services=False)
    stock = SingleThreadedExecutor(context=context)
    stock.add_node(client_node)
    client = client_node.create_client(Trigger, "/lean_test/trigger")
    assert client.wait_for_service(timeout_sec=DEADLINE_S)
    answers = []
    for _ in range(5):
        future = client.call_async(Trigger.Request())
        stock.spin_until_future_complete(future, timeout_sec=DEADLINE_S)
        answers.append(future.result().success)
    assert answers == [True] * 5
    lean.shutdown()
    thread.join(timeout=DEADLINE_S)
    assert not thread.is_alive()
    client_node.destroy_node()
    server.destroy_node()


def test_a_node_with_a_client_or_a_coroutine_callback_is_served_by_the_stock_path(context) -> None:
    node = GraphNode("lean_fallback", context=context, start_parameter_services=False)
    executor = LeanExecutor(context=context)
    executor.add_node(node)
    got: list[int] = []

    async def on_number(msg) -> None:  # noqa: ANN001
        got.append(msg.data)

    node.create_subscription(UInt64, "/lean_test/async", on_number, LOCKSTEP_QOS)
    pub = node.create_publisher(UInt64, "/lean_test/async", LOCKSTEP_QOS)
    spin_until(executor, lambda: pub.get_subscription_count() >= 1, "the match")
    pub.publish(UInt64(data=7))
    spin_until(executor, lambda: got == [7], "the coroutine callback")
    assert not executor._lean
    node.destroy_node()


def test_shutting_the_context_down_ends_spin(context) -> None:
    node = GraphNode("lean_shutdown", context=context, start_parameter_services=False)
    executor = LeanExecutor(context=context)
    executor.add_node(node)
    node.create_timer(0.01, lambda: None)
    outcome: list[str] = []

    def spin() -> None:
        try:
            executor.spin()
            outcome.append("returned")
        except ExternalShutdownException:
            outcome.append("external shutdown")

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    rclpy.shutdown(context=context)
    thread.join(timeout=DEADLINE_S)
    assert outcome and not thread.is_alive()


ECHO = """
import sys
from std_msgs.msg import UInt64
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.node_main import run_node
from auv_common.ros.qos import LOCKSTEP_QOS

def echo():
    node = GraphNode("lean_echo", start_parameter_services=False)
    pub = node.create_publisher(UInt64, "/lean_test/pong", LOCKSTEP_QOS)
    node.create_subscription(UInt64, "/lean_test/ping", pub.publish, LOCKSTEP_QOS)
    return node

sys.exit(run_node(echo, []))  # the nodes' entry point: LeanExecutor, exit 0 when stopped by a signal
"""


def test_a_busy_node_stops_on_sigterm(context) -> None:
    """An echo node (run_node) that has just answered pings exits 0 on SIGTERM, three times. (The hang this
    guards against, an echo idle in its wait after SIGTERM, depends on thread timing: this test
    cannot force it, only catch it when it happens.)"""
    import signal
    import subprocess
    import sys

    node, executor, got = lean_listener(context, "lean_pinger", "/lean_test/pong")
    pub = node.create_publisher(UInt64, "/lean_test/ping", LOCKSTEP_QOS)
    for _attempt in range(3):
        echo = subprocess.Popen([sys.executable, "-c", ECHO])
        try:
            got.clear()
            spin_until(executor, lambda: pub.get_subscription_count() >= 1 and node.count_publishers(
                "/lean_test/pong") >= 1, "the echo")
            for i in range(1, 101):
                pub.publish(UInt64(data=i))
                spin_until(executor, lambda i=i: i in got, f"pong {i}")
            echo.send_signal(signal.SIGTERM)
            assert echo.wait(timeout=DEADLINE_S) == 0
        finally:
            if echo.poll() is None:
                echo.kill()
                echo.wait()
        spin_until(executor, lambda: pub.get_subscription_count() == 0, "the echo to leave")
    node.destroy_node()
