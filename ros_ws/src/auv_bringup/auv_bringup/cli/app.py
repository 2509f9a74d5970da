"""The verb tree of `auv`. Verbs that front an existing module pass their arguments to its own parser."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

import click

PASS_THROUGH = {"ignore_unknown_options": True, "allow_extra_args": True, "help_option_names": []}


def _run_module(module: str, prog: str, args: Sequence[str]) -> int:
    """module.main(args) with argparse's prog set to the verb the user typed ('auv bag play')."""
    entry = importlib.import_module(f"auv_bringup.{module}").main
    saved = sys.argv[0]
    sys.argv[0] = prog
    try:
        code = entry(list(args))
    finally:
        sys.argv[0] = saved
    return 0 if code is None else int(code)


def _pass_through(group: click.Group, name: str, module: str, summary: str, prog: str,
                  prefix: tuple[str, ...] = ()) -> None:
    """`group name ARGS...` runs module.main([*prefix, *ARGS]); its parser answers --help and bad arguments."""

    @group.command(name, context_settings=PASS_THROUGH, help=summary, short_help=summary, add_help_option=False)
    @click.argument("args", nargs=-1, type=click.UNPROCESSED)
    def command(args: tuple[str, ...]) -> None:
        raise SystemExit(_run_module(module, prog, (*prefix, *args)))


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
def auv() -> None:
    """Autopilot and headless simulator for AUVs, as a ROS 2 graph. Every verb takes --help."""


@auv.group()
def bag() -> None:
    """Recorded runs: play, report, re-estimate, re-run a law, recover."""


@auv.group()
def param() -> None:
    """Parameters of a running graph's nodes."""


@auv.group()
def mission() -> None:
    """Pause, resume, abort or replace the running mission."""


_pass_through(auv, "run", "bringup", "Fly a scenario through the graph and record it (the main job).", "auv run")
_pass_through(auv, "compare", "compare", "Fly several control laws over seeds and tabulate them.", "auv compare")
_pass_through(auv, "campaign", "campaign", "Run a Monte-Carlo campaign file (Dask).", "auv campaign")
_pass_through(auv, "reproduce", "reproduce", "Fly the seeds' published results through the graph.", "auv reproduce")
_pass_through(bag, "play", "replay", "Publish a bag's messages on the graph's topics, with /clock.", "auv bag play")
_pass_through(bag, "report", "report_cli", "Score a bag: metrics, figures and report.html.", "auv bag report")
_pass_through(bag, "reestimate", "reestimate", "Re-run the estimator on a bag's sensor streams.",
              "auv bag reestimate")
_pass_through(bag, "rerun-law", "rerun_law", "Re-run a control law open-loop on a bag.", "auv bag rerun-law")
_pass_through(bag, "recover", "recover_bag", "Rebuild a finalised bag from what a killed run left.",
              "auv bag recover")
_pass_through(param, "set", "param_set", "Set a running node's parameter (checked by the node).", "auv param set")
for _verb in ("pause", "resume", "abort", "replace"):
    _pass_through(mission, _verb, "mission_control", f"{_verb.capitalize()} the running mission.", "auv mission",
                  prefix=(_verb,))
