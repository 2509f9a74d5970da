"""`auv bag ...`: recorded runs. `info` is here; the other verbs front their modules (app.py)."""

from __future__ import annotations

from pathlib import Path

import click

from auv_bringup.cli.common import Failure, json_option, print_json, usage


@click.group(short_help="Recorded runs: info, play, report, re-estimate...")
def bag() -> None:
    """Recorded runs: info, play, report, re-estimate, re-run a law, recover."""


def bag_folder(given: Path) -> Path:
    """The rosbag2 folder of BAG: the folder itself, a run folder holding bag/, or the bag's .mcap file."""
    for candidate in (given, given / "bag", given.parent if given.suffix == ".mcap" else None):
        if candidate is not None and (candidate / "metadata.yaml").is_file():
            return candidate
    if not given.exists():
        raise usage(f"BAG: {given} does not exist")
    raise usage(f"BAG: {given} is not a rosbag2 folder (no metadata.yaml; a killed run's bag: auv bag recover)")


def bag_info(folder: Path) -> dict:
    """What a bag holds: its time span (log time, which the recorder sets to sim time), topics, types, counts."""
    from rosbags.rosbag2 import Reader

    with Reader(folder) as reader:
        start, end = reader.start_time, reader.end_time
        topics: dict[str, dict] = {}
        for conn in reader.connections:
            entry = topics.setdefault(conn.topic, {"type": conn.msgtype, "count": 0})
            entry["count"] += conn.msgcount
        count = reader.message_count
    duration = max(0, end - start) / 1e9 if count else 0.0
    files = sorted(p for p in folder.iterdir() if p.suffix in (".mcap", ".db3"))
    info = {"bag": str(folder), "files": [p.name for p in files], "size_bytes": sum(p.stat().st_size for p in files),
            "messages": count, "duration_s": duration,
            "sim_time_start_s": start / 1e9 if count else None, "sim_time_end_s": end / 1e9 if count else None,
            "topics": {name: {**t, "rate_hz": (t["count"] - 1) / duration if duration > 0 and t["count"] > 1
                                      else None}
                       for name, t in sorted(topics.items())}}
    summary = folder.parent / "summary.yaml"
    if summary.is_file():
        import yaml

        run = yaml.safe_load(summary.read_text()) or {}
        info["run"] = {k: run.get(k) for k in ("name", "scenario", "vehicle", "mission", "controller", "seed",
                                               "engine", "wall_time", "real_time_factor", "mission_status")
                       if k in run}
    return info


@bag.command("info")
@click.argument("path", metavar="BAG", type=click.Path(path_type=Path))
@json_option
def info(path: Path, as_json: bool) -> None:
    """Topics, message types and counts, duration and sim-time span of BAG (runs/<name>/bag or runs/<name>)."""
    folder = bag_folder(path)
    try:
        data = bag_info(folder)
    except Exception as exc:  # noqa: BLE001 - rosbags' errors of a damaged bag: one line, not a traceback
        raise Failure(f"{folder}: cannot read the bag ({' '.join(str(exc).split())})") from None
    if as_json:
        print_json(data)
        return
    click.echo(f"bag:        {data['bag']} ({', '.join(data['files'])}, {data['size_bytes'] / 1e6:.1f} MB)")
    if data["messages"]:
        click.echo(f"duration:   {data['duration_s']:.3f} s sim time "
                   f"({data['sim_time_start_s']:.3f} s .. {data['sim_time_end_s']:.3f} s)")
    run = data.get("run", {})
    if run.get("wall_time") is not None:
        click.echo(f"wall time:  {run['wall_time']:.1f} s (real-time factor {run.get('real_time_factor')})")
    click.echo(f"messages:   {data['messages']}")
    click.echo(f"topics:     {len(data['topics'])}")
    width = max((len(name) for name in data["topics"]), default=0)
    for name, t in data["topics"].items():
        rate = f"{t['rate_hz']:8.2f} Hz" if t["rate_hz"] is not None else " " * 11
        click.echo(f"  {name:<{width}}  {t['count']:8d} msgs {rate}  {t['type']}")
