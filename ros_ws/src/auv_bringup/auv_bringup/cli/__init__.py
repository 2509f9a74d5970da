"""`auv`: the project's one command line, in the habits of `ros2` (verbs, --help on every level, exit 0/1/2).

Verbs that front a module of auv_bringup (run, compare, campaign, bench, bag play|report|...) pass their
arguments to that module's own parser, so `auv run --help` and `python -m auv_bringup.bringup --help`
agree; the others (list, topic, param, diag, mission, bag info) are Click commands in this package.
Every failure is one line on stderr: exit 1 when the verb could not do its job, 2 for a bad command line;
a pipe closed early (`auv list laws | head -1`) ends the command quietly with 0. AUV_DEBUG=1 shows the
traceback of an unexpected error instead of its one line.
"""

from __future__ import annotations

import os
import sys

from auv_bringup.cli.app import auv


def _stdout_gone() -> int:
    """The reader of stdout went away: what is still buffered goes nowhere, and that is not an error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.__stdout__.fileno())  # Python flushes stdout at exit: let that go nowhere
    except (OSError, ValueError, AttributeError):
        pass
    return 0


def _pipe_closed_by_click() -> bool:
    """Click answers EPIPE with sys.exit(1) after wrapping stdout in its PacifyFlushWrapper."""
    return type(sys.stdout).__name__.endswith("PacifyFlushWrapper")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point: exit status 0 / 1 / 2, one line on stderr for every failure."""
    import click

    try:
        code = auv.main(args=argv, prog_name="auv", standalone_mode=False)
        sys.stdout.flush()
    except BrokenPipeError:
        return _stdout_gone()
    except SystemExit as exc:
        if _pipe_closed_by_click():
            return _stdout_gone()
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except KeyboardInterrupt:
        return 130
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.exceptions.Abort:
        return 130
    except click.UsageError as exc:
        path = exc.ctx.command_path if exc.ctx is not None else "auv"
        click.echo(f"{path}: {_one_line(exc.format_message())} (see '{path} --help')", err=True)
        return 2
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except Exception as exc:  # noqa: BLE001 - the one-line rule holds for bugs too; AUV_DEBUG=1 for the trace
        if os.environ.get("AUV_DEBUG"):
            raise
        click.echo(f"auv: unexpected error: {type(exc).__name__}: {_one_line(exc)} (AUV_DEBUG=1 shows where)",
                   err=True)
        return 1
    return code if isinstance(code, int) else 0
