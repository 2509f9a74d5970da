"""The run report: report.html (self-contained, figures inlined) and metrics.json, from a bag alone.

    write_report(bag_dir, out_dir, mission)  ->  the metrics written to out_dir/metrics.json

Modules, one job each: series (bag -> arrays), metrics (the report's own figures), figures
(arrays -> PNG), page (HTML). The summary figures come from auv_bringup.run_report.analyse_bag,
so the report, bringup's summary and the campaigns quote the same numbers.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

from auv_bringup.report.figures import all_figures
from auv_bringup.report.metrics import extra_metrics
from auv_bringup.report.page import render
from auv_bringup.report.series import read_series
from auv_bringup.run_report import analyse_bag, mission_legs, run_events
from auv_common import topics
from auv_guidance.mission import Mission

REPORT_FILE = "report.html"
METRICS_FILE = "metrics.json"


def run_metrics(bag_dir: str | Path, mission: Mission, namespace: str = topics.DEFAULT_NAMESPACE) -> dict:
    """Every figure of merit of the bag: analyse_bag's and the report's own."""
    metrics = analyse_bag(Path(bag_dir), mission, namespace=namespace)
    series = read_series(bag_dir, namespace)
    if series.truth.t.size and series.status.t.size:
        metrics.update(extra_metrics(series, legs_of(series, mission)))
    metrics.update(run_events(Path(bag_dir)))
    return metrics


def legs_of(series, mission: Mission) -> list:
    """The mission's legs from where the vehicle was at the first status (as analyse_bag takes them)."""
    if not series.status.t.size or not series.truth.t.size:
        return []
    index = {round(t * 1e9): i for i, t in enumerate(series.truth.t)}
    first = index.get(round(series.status.t[0] * 1e9), 0)
    return mission_legs(mission, series.truth.position[first])


def write_report(bag_dir: str | Path, out_dir: str | Path, mission: Mission,
                 namespace: str = topics.DEFAULT_NAMESPACE, run_figures: Mapping[str, object] | None = None,
                 title: str | None = None) -> dict:
    """Write report.html and metrics.json into out_dir; returns the metrics (run_figures merged first)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    series = read_series(bag_dir, namespace)
    metrics = {**(run_figures or {}), **analyse_bag(Path(bag_dir), mission, namespace=namespace)}
    legs = legs_of(series, mission)
    if series.truth.t.size and series.status.t.size:
        metrics.update(extra_metrics(series, legs))
    metrics.update(run_events(Path(bag_dir)))
    (out / METRICS_FILE).write_text(json.dumps(metrics, indent=2, sort_keys=False) + "\n")
    figures = all_figures(series, legs, metrics["events"]) if series.truth.t.size else []
    page_title = title or f"AUV run report: {Path(bag_dir).resolve().parent.name} ({mission.name})"
    (out / REPORT_FILE).write_text(render(page_title, metrics, figures))
    return metrics
