"""`auv mission pause|resume|abort|replace`: the planner's live commands (auv_bringup.mission_control).

Commands arrive on wall time, so a run that takes them is not reproducible; for a reproducible
run put them in the scenario's `commands` (pause@40).
"""

from __future__ import annotations

import click

from auv_bringup.cli.common import Failure, namespace_option, timeout_option, usage


@click.group()
def mission() -> None:
    """Pause, resume, abort or replace the running mission."""


def _send(command: str, namespace: str, timeout: float, points: list | None = None) -> None:
    from auv_bringup.cli.live import LiveGraph
    from auv_bringup.mission_control import send

    with LiveGraph("mission") as graph:
        code, line, _answered = send(graph.node, graph.executor, command, namespace, points, timeout)
    if code != 0:
        raise Failure(line)
    click.echo(line)


def _trigger(command: str, summary: str) -> None:
    @mission.command(command, help=summary)
    @namespace_option
    @timeout_option()
    def verb(namespace: str, timeout: float) -> None:
        _send(command, namespace, timeout)


_trigger("pause", "Hold station where the vehicle is (the planner's ~/pause service).")
_trigger("resume", "Fly on from where the mission was paused (~/resume).")
_trigger("abort", "Surface at the mission's surface_rate (~/abort).")


@mission.command("replace")
@click.option("--point", "points", type=(float, float, float), multiple=True, metavar="X Y DEPTH",
              help="a way-point in map ENU (m) and its depth (m, down); repeat in flying order")
@click.option("--mission", "mission_name", default=None, metavar="NAME|PATH",
              help="the way-points of this mission file (a packaged name: auv list missions)")
@namespace_option
@timeout_option()
def replace(points: tuple[tuple[float, float, float], ...], mission_name: str | None, namespace: str,
            timeout: float) -> None:
    """Fly new way-points from where the vehicle is (published on /<namespace>/mission/replace).

    The planner checks them as it checks a mission file and flies them at its `replacement_speed`
    parameter from its next step; a refused replacement is said on /diagnostics (auv diag) with the
    field at fault, and the current mission goes on. Exactly one of --point ... or --mission.
    """
    if bool(points) == bool(mission_name):
        raise usage("give either --point X Y DEPTH (repeatable) or --mission NAME|PATH")
    chosen = [tuple(p) for p in points]
    if mission_name:
        from auv_bringup.mission_control import mission_points
        from auv_common.config import ConfigError

        try:
            chosen = mission_points(mission_name)
        except (ConfigError, FileNotFoundError) as exc:
            raise usage(f"--mission: {exc}") from None
    _send("replace", namespace, timeout, chosen)
