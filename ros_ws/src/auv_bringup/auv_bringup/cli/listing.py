"""`auv list KIND`: what ships (auv_bringup.catalog), one entry a line: its name and what it is."""

from __future__ import annotations

import click

from auv_bringup.catalog import KINDS
from auv_bringup.cli.common import json_option, print_json


@click.command("list", short_help="What ships: scenarios, vehicles, missions, laws...")
@click.argument("kind", type=click.Choice(KINDS), metavar="KIND")
@json_option
def list_command(kind: str, as_json: bool) -> None:
    """The packaged KIND: scenarios, vehicles, missions, fleets, laws or campaigns.

    Each name is taken wherever that kind is asked for (`auv run --scenario NAME`, `--vehicle`,
    `--mission`, `--fleet`, `--controller`, `auv campaign NAME`); a path to a file of your own works too.
    """
    from auv_bringup.catalog import entries

    found = entries(kind)
    if as_json:
        print_json([{"name": e.name, "description": e.description, "path": str(e.path) if e.path else None}
                    for e in found])
        return
    width = max((len(e.name) for e in found), default=0)
    for e in found:
        click.echo(f"{e.name:<{width}}  {e.description}")
