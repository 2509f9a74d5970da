"""Fly a case's runs through the graph (GraphRun, recorded) and turn each run's bag into a Flight."""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from auv_bringup.reproduce.flight import Flight, read_flight
from auv_bringup.reproduce.model import Run


@dataclass
class Flown:
    """A run's outcome: its Flight, or why there is none."""

    run: Run
    seed: int
    run_dir: Path
    flight: Flight | None = None
    error: str = ""


def run_name(case_id: str, run: Run, seed: int) -> str:
    return f"{case_id.lower()}_{run.key}_seed{seed}"


def fly_bag(case_id: str, run: Run, seed: int, engine: str, runs_dir: Path) -> tuple[Path, str, str]:
    """One recorded flight of `run` on `engine` -> (run folder, error or '', namespace). The run folder is
    replaced if an earlier reproduce left it. Picklable arguments and result: a worker process can run it."""
    from auv_bringup.graph import GraphError, GraphRun, RunOptions

    name = run_name(case_id, run, seed)
    run_dir = runs_dir / name
    if run_dir.exists():
        shutil.rmtree(run_dir)  # our own output of an earlier `auv reproduce`
    options = RunOptions(scenario=run.scenario, controller=run.controller, sim_time=run.sim_time, seed=seed,
                         name=name, runs_dir=runs_dir, progress=False, report=False, engine=engine,
                         print_events=False)
    try:
        graph = GraphRun(options)
        summary = graph.execute()
    except GraphError as exc:
        return run_dir, f"refused: {' '.join(str(exc).split())}", ""
    if summary.get("error") or summary.get("crashed_nodes"):
        return run_dir, f"run failed: {summary.get('error') or summary['crashed_nodes']}", ""
    return run_dir, "", graph.options.namespace


def read_flown(run: Run, seed: int, result: tuple[Path, str, str]) -> Flown:
    run_dir, error, namespace = result
    if error:
        return Flown(run, seed, run_dir, error=error)
    return Flown(run, seed, run_dir, flight=read_flight(run_dir, namespace))


def fly(case_id: str, run: Run, seed: int, engine: str, runs_dir: Path) -> Flown:
    """One recorded flight of `run`, read back from its bag."""
    return read_flown(run, seed, fly_bag(case_id, run, seed, engine, runs_dir))


def earlier_result(case_id: str, run: Run, seed: int, runs_dir: Path) -> tuple[Path, str, str] | None:
    """The result of a flight an earlier reproduce finished in `runs_dir` (its summary says so), else None."""
    import yaml

    run_dir = runs_dir / run_name(case_id, run, seed)
    try:
        summary = yaml.safe_load((run_dir / "summary.yaml").read_text()) or {}
    except (OSError, yaml.YAMLError):
        return None
    if summary.get("error") or summary.get("crashed_nodes") or not (run_dir / "bag").is_dir():
        return None
    return run_dir, "", str(summary.get("namespace", "/auv")).strip("/")
