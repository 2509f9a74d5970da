"""`auv diag`: the running graph's events as they happen, one line each, as the run's own terminal shows them.

Reads /diagnostics through the same classification as bringup's live lines, the summary and the report
(auv_common.events.EventLog: a node's explicit events, and the changes of its own status level, not
its once-a-second repeats), and the planner's /<namespace>/mission/status, of which only a change of
the mission's state is a line. Joining late, it first prints the events of the history the graph
still holds (its reliable, transient-local /diagnostics). /diagnostics is global by ROS convention:
in a fleet, every vehicle's node events show.
"""

from __future__ import annotations

import time
from collections import deque

import click

from auv_bringup.cli.common import namespace_option, stdout_is_tty
from auv_common import topics
from auv_common.events import Event, EventLog, level_name

COLOURS = {"WARN": "yellow", "ERROR": "red", "STALE": "magenta", "OK": "green"}


class MissionStates:
    """The mission's state changes on mission/status (one report per step: only a change is an event)."""

    def __init__(self) -> None:
        self.state: str | None = None

    def offer(self, msg) -> list[Event]:  # noqa: ANN001 - a DiagnosticArray from the planner
        from auv_common.stamps import header_ns

        if not msg.status:
            return []
        own = msg.status[0]
        before, self.state = self.state, own.message
        if before == own.message:
            return []
        text = f"state {own.message}" if before is None else f"state {before} -> {own.message}"
        return [Event(round(header_ns(msg) / 1e9, 3), "mission", level_name(own.level), text)]


def styled(event: Event, colour: bool) -> str:
    line = event.line()
    return click.style(line, fg=COLOURS.get(event.level)) if colour else line


@click.command("diag", short_help="Follow the running graph's events, one line each.")
@namespace_option
@click.option("--duration", type=click.FloatRange(min=0.0, min_open=True), default=None,
              help="wall seconds to follow, then exit (default: until Ctrl-C)")
@click.option("--color/--no-color", "colour", default=None, help="colour by level (default: when stdout is a tty)")
def diag(namespace: str, duration: float | None, colour: bool | None) -> None:
    """Follow the running graph's events: faults, law swaps, refused inputs, monitor trips, the mission's state.

    One line per event, '[    30.000 s] WARN  actuators: ...' (sim time of the step that carried it),
    coloured by level on a terminal. Ctrl-C ends it (exit 0).
    """
    from diagnostic_msgs.msg import DiagnosticArray

    from auv_bringup.cli.live import LiveGraph
    from auv_common.ros.qos import LOCKSTEP_QOS

    colour = stdout_is_tty() if colour is None else colour
    log, mission = EventLog(), MissionStates()
    queue: deque[Event] = deque()
    with LiveGraph("diag") as graph:
        graph.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, lambda m: queue.extend(log.offer(m)),
                                       LOCKSTEP_QOS)
        graph.node.create_subscription(DiagnosticArray, topics.resolve(topics.MISSION_STATUS, namespace),
                                       lambda m: queue.extend(mission.offer(m)), LOCKSTEP_QOS)
        end = None if duration is None else time.monotonic() + duration
        try:
            while end is None or time.monotonic() < end:
                graph.executor.spin_once(timeout_sec=0.1)
                while queue:
                    click.echo(styled(queue.popleft(), colour))
        except KeyboardInterrupt:
            pass
        while queue:
            click.echo(styled(queue.popleft(), colour))
