"""`auv`: the project's one command line, in the habits of `ros2` (verbs, --help on every level, exit 0/1/2).

Each verb is a thin front of a module in auv_bringup that also runs as `python -m auv_bringup.<module>`;
options are parsed by that module, so `auv run --help` and `python -m auv_bringup.bringup --help` agree.
"""

from __future__ import annotations

import os
import sys

from auv_bringup.cli.app import auv


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point: a closed pipe (`auv ... | head`) ends quietly instead of with a traceback."""
    try:
        code = auv.main(args=argv, prog_name="auv", standalone_mode=False)
        sys.stdout.flush()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # Python flushes stdout at exit: let that go nowhere
        return 0
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else 1
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # click's usage errors
        import click

        if isinstance(exc, click.exceptions.Exit):
            return exc.exit_code
        if isinstance(exc, click.ClickException):
            exc.show()
            return 2 if isinstance(exc, click.UsageError) else 1
        if isinstance(exc, click.exceptions.Abort):
            return 130
        raise
    return code if isinstance(code, int) else 0
