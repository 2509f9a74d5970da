"""The run report: report.html (self-contained, figures inlined) and metrics.json, from a bag alone.

    write_report(bag_dir, out_dir, mission)  ->  the metrics written to out_dir/metrics.json

Modules, one job each: series (bag -> arrays), metrics (tracking and estimator figures), actuation
(the figures of the vehicle's kind of actuators, from its description), labels (names and units people
read), figures (arrays -> PNG), page (HTML). The summary figures come from auv_bringup.run_report.analyse_bag,
so the report, bringup's summary and the campaigns quote the same numbers.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

from auv_bringup.report.actuation import actuation_metrics
from auv_bringup.report.figures import all_figures
from auv_bringup.report.figures_of_merit import extra_metrics
from auv_bringup.report.page import render
from auv_bringup.report.series import read_series
from auv_bringup.run_report import analyse_bag, bag_namespaces, mission_legs, run_config_file, run_events
from auv_common import topics
from auv_common.nps_auv2_params import NpsAuv2Params
from auv_common.vehicle import VehicleParams, load_vehicle
from auv_guidance.mission import Mission

REPORT_FILE = "report.html"
METRICS_FILE = "metrics.json"


Vehicle = VehicleParams | NpsAuv2Params


def run_vehicle(bag_dir: str | Path, namespace: str = topics.DEFAULT_NAMESPACE) -> Vehicle:
    """The description of the vehicle a run flew: its run folder's config/vehicle.yaml (config/<ns>/ for a
    fleet run). ConfigError (or FileNotFoundError) if the bag has no run folder around it."""
    fleet = len(bag_namespaces(Path(bag_dir))) > 1
    return load_vehicle(run_config_file(Path(bag_dir), namespace, "vehicle.yaml", fleet=fleet))


def _metrics(bag_dir: Path, series, mission: Mission, namespace: str, vehicle: Vehicle | None) -> tuple[dict, list]:
    """analyse_bag's figures, then the report's own (tracking, estimator, actuation by kind), then the events."""
    metrics = analyse_bag(bag_dir, mission, namespace=namespace)
    legs = legs_of(series, mission)
    if series.truth.t.size and series.status.t.size:
        metrics.update(extra_metrics(series, legs))
        actuators = (vehicle or run_vehicle(bag_dir, namespace)).actuators
        metrics.update(actuation_metrics(series, actuators))
    metrics.update(run_events(bag_dir))
    return metrics, legs


def run_metrics(bag_dir: str | Path, mission: Mission, namespace: str = topics.DEFAULT_NAMESPACE,
                vehicle: Vehicle | None = None) -> dict:
    """Every figure of merit of the bag: analyse_bag's and the report's own. `vehicle` (what moves it picks
    the actuation figures) defaults to the run folder's (run_vehicle)."""
    return _metrics(Path(bag_dir), read_series(bag_dir, namespace), mission, namespace, vehicle)[0]


def legs_of(series, mission: Mission) -> list:
    """The mission's legs from where the vehicle was at the first status (as analyse_bag takes them)."""
    if not series.status.t.size or not series.truth.t.size:
        return []
    index = {round(t * 1e9): i for i, t in enumerate(series.truth.t)}
    first = index.get(round(series.status.t[0] * 1e9), 0)
    return mission_legs(mission, series.truth.position[first])


def write_report(bag_dir: str | Path, out_dir: str | Path, mission: Mission,
                 namespace: str = topics.DEFAULT_NAMESPACE, run_figures: Mapping[str, object] | None = None,
                 title: str | None = None, vehicle: Vehicle | None = None) -> dict:
    """Write report.html and metrics.json into out_dir; returns the metrics (run_figures merged first).
    `vehicle` defaults to the run folder's (run_vehicle)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    series = read_series(bag_dir, namespace)
    if vehicle is None and series.truth.t.size and series.status.t.size:
        vehicle = run_vehicle(bag_dir, namespace)
    own, legs = _metrics(Path(bag_dir), series, mission, namespace, vehicle)
    metrics = {**(run_figures or {}), **own}
    (out / METRICS_FILE).write_text(json.dumps(metrics, indent=2, sort_keys=False) + "\n")
    actuators = vehicle.actuators if vehicle is not None else ()
    figures = all_figures(series, legs, metrics["events"], actuators) if series.truth.t.size else []
    page_title = title or f"AUV run report: {Path(bag_dir).resolve().parent.name} ({mission.name})"
    (out / REPORT_FILE).write_text(render(page_title, metrics, figures))
    return metrics
