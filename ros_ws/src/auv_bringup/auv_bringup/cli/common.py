"""What the verbs share: one-line failures, the namespace option, and JSON or plain output."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable

import click

from auv_common import topics


class Failure(click.ClickException):
    """A verb that could not do its job (exit 1), said in one line prefixed with the verb ('auv param get: ...')."""

    exit_code = 1

    def __init__(self, message: str, exit_code: int = 1) -> None:
        ctx = click.get_current_context(silent=True)
        prefix = f"{ctx.command_path}: " if ctx is not None else "auv: "
        super().__init__(prefix + " ".join(str(message).split()))
        self.exit_code = exit_code

    def show(self, file=None) -> None:  # noqa: ANN001 - click's signature
        click.echo(self.format_message(), err=True)


def usage(message: str) -> click.UsageError:
    """A bad command line (exit 2); the caller raises it."""
    return click.UsageError(" ".join(str(message).split()), ctx=click.get_current_context(silent=True))


def check_namespace(_ctx: click.Context, _param: click.Parameter, value: str) -> str:
    """--namespace as the graph takes it ('auv', '/auv/' -> 'auv'); a bad one is a usage error."""
    try:
        return topics.check_namespace(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


def namespace_option(func: Callable) -> Callable:
    return click.option("--namespace", default=topics.DEFAULT_NAMESPACE, show_default=True, metavar="NS",
                        callback=check_namespace, help="the graph's namespace (auv run's --namespace)")(func)


def timeout_option(default: float = 10.0) -> Callable:
    return click.option("--timeout", type=click.FloatRange(min=0.0), default=default, show_default=True, metavar="S",
                        help="wall seconds to wait for the graph (discovery, answers)")


def json_option(func: Callable) -> Callable:
    return click.option("--json", "as_json", is_flag=True, help="print JSON instead of text")(func)


def print_json(data: object) -> None:
    click.echo(json.dumps(data, indent=2, default=str))


def stdout_is_tty() -> bool:
    return sys.stdout.isatty()
