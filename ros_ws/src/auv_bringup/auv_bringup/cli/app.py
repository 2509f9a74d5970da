"""The verb tree of `auv`: a short table. Verbs that front an existing module pass their arguments to its
own parser (so `auv run --help` is bringup's); the others are Click commands in their own modules here."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

import click

from auv_bringup.cli.bag import bag
from auv_bringup.cli.diag import diag
from auv_bringup.cli.listing import list_command
from auv_bringup.cli.mission import mission
from auv_bringup.cli.param import param
from auv_bringup.cli.topic import topic

PASS_THROUGH = {"ignore_unknown_options": True, "allow_extra_args": True, "help_option_names": []}

COMPLETION = """Shell completion (Click): add one line to your shell's start-up file:

\b
  bash:  eval "$(_AUV_COMPLETE=bash_source auv)"     (~/.bashrc)
  zsh:   eval "$(_AUV_COMPLETE=zsh_source auv)"      (~/.zshrc)
  fish:  _AUV_COMPLETE=fish_source auv | source      (~/.config/fish/completions/auv.fish)

Live verbs (topic, param, diag, mission) talk to the graph on $ROS_DOMAIN_ID, which `auv run` prints.
Exit status: 0 done, 1 failed, 2 bad usage."""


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


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 110},
             epilog=COMPLETION)
def auv() -> None:
    """Autopilot and headless simulator for AUVs, as a ROS 2 graph. Every verb takes --help."""


for _command in (list_command, topic, param, diag, mission, bag):
    auv.add_command(_command)

_pass_through(auv, "run", "bringup", "Fly a scenario through the graph and record it (the main job).", "auv run")
_pass_through(auv, "compare", "compare", "Fly several control laws over seeds and tabulate them.", "auv compare")
_pass_through(auv, "campaign", "campaign", "Run a Monte-Carlo campaign file (Dask).", "auv campaign")
_pass_through(auv, "bench", "bench", "Print the speed figures: step costs, real-time factors.",
              "auv bench")
_pass_through(auv, "reproduce", "reproduce", "Fly the seeds' published results through the graph.", "auv reproduce")
_pass_through(bag, "play", "replay", "Publish a bag's messages on the graph's topics, with /clock.", "auv bag play")
_pass_through(bag, "report", "report_cli", "Score a bag: metrics, figures and report.html.", "auv bag report")
_pass_through(bag, "reestimate", "reestimate", "Re-run the estimator on a bag's sensor streams.",
              "auv bag reestimate")
_pass_through(bag, "rerun-law", "rerun_law", "Re-run a control law open-loop on a bag.", "auv bag rerun-law")
_pass_through(bag, "recover", "recover_bag", "Rebuild a finalised bag from what a killed run left.",
              "auv bag recover")
