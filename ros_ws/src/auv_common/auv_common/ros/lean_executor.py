"""A single-threaded executor for nodes made of subscriptions, timers and services only.

rclpy's SingleThreadedExecutor, on every wake-up, gathers each node's entities through their
callback groups, enters every handle, allocates a new rcl wait set, and runs each callback as a
Task (a coroutine) whose bookkeeping triggers the executor's own guard condition twice, so the
next wait returns at once with nothing to do: every message costs two full wait-set builds.
A lockstep step is a chain of such hops, so that overhead, not the physics or the filter, set the
graph's speed.

This executor keeps one rcl wait set, rebuilds its entity lists only when a node's lists change
(a timer created or destroyed), waits with the wait set's own timeout (no timer object per
`spin_once`), and calls each ready callback directly, in the stock executor's order (per node:
timers, subscriptions, services). It only takes what it can run exactly as rclpy does: a node
with guard conditions, clients or waitables (QoS event handlers, actions), a coroutine callback,
or a pending task is served by the stock implementation instead, so it is never wrong, only
sometimes not faster. Both passes take through auv_common.ros.publisher_filter (a guarded
subscription takes only the graph's publishers' messages). A node's own entities must be destroyed
by its callbacks (the spinning thread) or after spinning; only shutdown() may come from another thread.
"""

from __future__ import annotations

import inspect

from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor, await_or_execute
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription
from rclpy.utilities import timeout_sec_to_nsec

from auv_common.ros.publisher_filter import take_message

# Longest single wait: how late a shutdown by signal can be noticed (see LeanExecutor._bounded).
MAX_WAIT_NS = 200_000_000


class LeanExecutor(SingleThreadedExecutor):
    """SingleThreadedExecutor with a reused wait set and direct calls (see the module docstring)."""

    def __init__(self, *, context=None) -> None:  # noqa: ANN001 - an rclpy Context
        super().__init__(context=context)
        self._snapshot: list | None = None  # per node: its entity lists when the wait set was built
        self._wait_set = None
        self._subscriptions: list = []
        self._timers: list = []
        self._services: list = []
        self._lean = False

    # ---------------------------------------------------------------- entity bookkeeping

    @staticmethod
    def _others(node) -> int:  # noqa: ANN001
        """Entities only the stock executor serves."""
        return len(list(node.clients)) + len(list(node.guards)) + len(list(node.waitables))

    def _node_lists(self) -> list:
        return [(node, list(node.subscriptions), list(node.timers), list(node.services), self._others(node))
                for node in self.get_nodes()]

    def _changed(self) -> bool:
        if self._snapshot is None or len(self._snapshot) != len(self.get_nodes()):
            return True
        for (node, subs, timers, services, others), now in zip(self._snapshot, self.get_nodes(), strict=True):
            if (node is not now or list(node.subscriptions) != subs or list(node.timers) != timers
                    or list(node.services) != services or self._others(node) != others):
                return True
        return False

    def _rebuild(self) -> None:
        self._snapshot = self._node_lists()
        self._subscriptions = [s for _n, subs, _t, _s, _o in self._snapshot for s in subs]
        self._timers = [t for _n, _s, timers, _v, _o in self._snapshot for t in timers]
        self._services = [v for _n, _s, _t, services, _o in self._snapshot for v in services]
        callbacks = ([s.callback for s in self._subscriptions] + [t.callback for t in self._timers]
                     + [v.callback for v in self._services])
        self._lean = (all(others == 0 for *_rest, others in self._snapshot)
                      and not any(inspect.iscoroutinefunction(c) for c in callbacks))
        self._wait_set = _rclpy.WaitSet(len(self._subscriptions), 2, len(self._timers), 0, len(self._services), 0,
                                        self._context.handle) if self._lean else None

    @staticmethod
    def _bounded(timeout_sec: float | None) -> int:
        """The wait in ns, at most MAX_WAIT_NS when the caller waits forever.

        rclpy's signal handling wakes the executors and shuts the contexts down from another thread;
        a loop this fast can wake, still find the context up and wait again with nothing left to wake
        it. Twice a benchmark echo stopped with SIGTERM stayed up, idle in this wait, until SIGKILL.
        Bounding the wait makes the loop look at the context again within MAX_WAIT_NS.
        """
        nsec = timeout_sec_to_nsec(timeout_sec)
        return MAX_WAIT_NS if nsec < 0 or nsec > MAX_WAIT_NS else nsec

    def _pending_tasks(self) -> bool:
        with self._tasks_lock:
            self._tasks = [entry for entry in self._tasks if not entry[0].done()]
            return bool(self._tasks)

    # ---------------------------------------------------------------- one pass

    def _spin_once_impl(self, timeout_sec=None, wait_condition=lambda: False) -> None:  # noqa: ANN001
        if self._changed():
            self._rebuild()
        if not self._lean or self._pending_tasks():
            super()._spin_once_impl(timeout_sec, wait_condition)
            if not self._pending_tasks():
                # Ready entities the stock pass did not reach stay ready (level-triggered) for the next wait.
                self._cb_iter = None
            return
        if self._is_shutdown or wait_condition():
            return
        wait_set = self._wait_set
        wait_set.clear_entities()
        try:
            for sub in self._subscriptions:
                wait_set.add_subscription(sub.handle)
            for tmr in self._timers:
                wait_set.add_timer(tmr.handle)
            for srv in self._services:
                wait_set.add_service(srv.handle)
        except InvalidHandle:  # destroyed since the lists were taken: rebuild on the next pass
            self._snapshot = None
            return
        try:
            # shutdown() from another thread destroys the executor's guard conditions: held while waited on
            with self._guard.handle, self._sigint_gc.handle, self._context.handle:
                wait_set.add_guard_condition(self._guard.handle)
                wait_set.add_guard_condition(self._sigint_gc.handle)
                wait_set.wait(self._bounded(timeout_sec))
        except InvalidHandle:  # shut down meanwhile
            return
        if self._is_shutdown:
            return
        if not self._context.ok():
            raise ExternalShutdownException()
        timers_ready = wait_set.get_ready_entities("timer")
        subs_ready = wait_set.get_ready_entities("subscription")
        services_ready = wait_set.get_ready_entities("service")
        for tmr in self._timers:
            if tmr.handle.pointer in timers_ready:
                self._call_timer(tmr)
        for sub in self._subscriptions:
            if sub.handle.pointer in subs_ready:
                self._call_subscription(sub)
        for srv in self._services:
            if srv.handle.pointer in services_ready:
                self._call_service(srv)

    @staticmethod
    def _call_timer(tmr) -> None:  # noqa: ANN001
        try:
            with tmr.handle:
                if not tmr.handle.is_timer_ready():  # cancelled meanwhile (rcl reports it ready once more)
                    return
                tmr.handle.call_timer()
        except InvalidHandle:  # destroyed by an earlier callback of this pass
            return
        tmr.callback()

    @staticmethod
    def _call_subscription(sub) -> None:  # noqa: ANN001
        try:
            with sub.handle:
                taken = take_message(sub)
        except InvalidHandle:
            return
        if taken is None:  # an earlier callback drained it (auv_common.ros.qos.take_queued)
            return
        if sub._callback_type is Subscription.CallbackType.MessageOnly:
            sub.callback(taken[0])
        else:
            sub.callback(*taken)

    def _take_subscription(self, sub):  # noqa: ANN001, ANN202 - the stock pass's take, through the same filter
        try:
            with sub.handle:
                taken = take_message(sub)
        except InvalidHandle:
            return None
        if taken is None:
            return None
        args = (taken[0],) if sub._callback_type is Subscription.CallbackType.MessageOnly else taken

        async def _execute() -> None:
            await await_or_execute(sub.callback, *args)

        return _execute

    @staticmethod
    def _call_service(srv) -> None:  # noqa: ANN001
        try:
            with srv.handle:
                request, header = srv.handle.service_take_request(srv.srv_type.Request)
        except InvalidHandle:
            return
        if header is None:
            return
        srv.send_response(srv.callback(request, srv.srv_type.Response()), header)
