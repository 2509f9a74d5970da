#!/usr/bin/env python3
"""Fly several control laws on the same scenario and seeds through the graph; tabulate and plot.

    python -m auv_bringup.compare --scenario default --laws pid,tdc,roc --seeds 3
    python -m auv_bringup.compare --scenario song2016_station_keeping \
        --laws pid,robust_filter --seeds 1 --sim-time 300 --out runs/compare_song

Each (law, seed) is one lockstep run of the whole graph (python -m auv_bringup.graph GraphRun, recorded
under <out>/runs/<law>_seed<N>). From each bag, against the ground truth and the guidance
reference at every control step:
  rms_position_error   RMS of ‖p_true − p_ref‖ (m)
  rms_heading_error    RMS of the wrapped ψ_true − ψ_ref (rad)
  peak_thrust          largest |thrust| of any thruster (N)
  rms_thrust           RMS over thrusters and steps (N)
  time_saturated       sim seconds with at least one thruster saturated (thruster node's report)
  settling_time        first time after which ‖p_true − p_ref‖ stays <= --settle-band (s; inf: never)
Writes <out>/comparison.csv (one row per run), <out>/comparison.md (mean ± std per law over the
seeds) and one PNG per metric (<out>/<metric>.png, bars = mean, whiskers = min..max over seeds).
`--set <law>.<key>=<value>` passes a law parameter to the controller (repeatable).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np
import yaml

METRICS = {
    "rms_position_error": ("RMS position error", "m"),
    "rms_heading_error": ("RMS heading error", "rad"),
    "peak_thrust": ("Peak thrust", "N"),
    "rms_thrust": ("RMS thrust", "N"),
    "time_saturated": ("Time saturated", "s"),
    "settling_time": ("Settling time", "s"),
}


def run_metrics(bag: Path, namespace: str, settle_band: float, control_period: float) -> dict[str, float]:
    """The six metrics of one recorded run (see the module docstring)."""
    from auv_common.bag import read_messages
    from auv_common.frames import wrap_angle
    from auv_common.ros.conversions import odometry_to_nav_state, odometry_to_reference
    from auv_common.rotations import euler_from_quaternion
    from auv_common.stamps import header_ns

    topic = {k: f"/{namespace}/{t}" for k, t in (("truth", "ground_truth/odometry"), ("ref", "guidance/reference"),
                                                 ("state", "actuators/state"), ("sat", "actuators/saturation"))}
    msgs = read_messages(bag, topic.values())
    truth = {header_ns(m): odometry_to_nav_state(m) for m in msgs[topic["truth"]]}
    ref = {header_ns(m): odometry_to_reference(m) for m in msgs[topic["ref"]]}
    stamps = sorted(set(truth) & set(ref))
    if not stamps:
        raise ValueError(f"{bag}: no step has both a ground truth and a reference")
    t = np.array(stamps) / 1e9
    pos = np.array([np.linalg.norm(truth[s].position_ned - ref[s].position_ned) for s in stamps])
    yaw = np.array([wrap_angle(euler_from_quaternion(truth[s].quaternion)[2] - ref[s].yaw) for s in stamps])
    thrust = np.array([list(m.effort) for m in msgs[topic["state"]]], dtype=float)
    saturated = np.array([any(v > 0.5 for v in m.effort) for m in msgs[topic["sat"]]], dtype=bool)
    outside = np.flatnonzero(pos > settle_band)
    if outside.size == 0:
        settle = 0.0
    elif outside[-1] + 1 < t.size:
        settle = float(t[outside[-1] + 1] - t[0])
    else:
        settle = math.inf
    return {
        "rms_position_error": float(np.sqrt(np.mean(pos**2))),
        "rms_heading_error": float(np.sqrt(np.mean(yaw**2))),
        "peak_thrust": float(np.abs(thrust).max()) if thrust.size else 0.0,
        "rms_thrust": float(np.sqrt(np.mean(thrust**2))) if thrust.size else 0.0,
        "time_saturated": float(saturated.sum() * control_period),
        "settling_time": settle,
    }


def summarise(rows: list[dict], laws: list[str]) -> list[dict]:
    """Per law: mean, std, min, max of each metric over its seeds."""
    out = []
    for law in laws:
        mine = [r for r in rows if r["law"] == law]
        entry = {"law": law, "runs": len(mine)}
        for key in METRICS:
            values = np.array([r[key] for r in mine], dtype=float)
            entry[key] = (float(values.mean()), float(values.std()), float(values.min()), float(values.max()))
        out.append(entry)
    return out


def write_markdown(path: Path, summary: list[dict], scenario: str, seeds: list[int]) -> None:
    head = "| law | runs | " + " | ".join(f"{name} ({unit})" for name, unit in METRICS.values()) + " |"
    lines = [f"Scenario `{scenario}`, seeds {seeds}: mean ± std over the seeds.", "", head,
             "|" + "---|" * (len(METRICS) + 2)]
    for entry in summary:
        cells = [f"{entry[k][0]:.4g} ± {entry[k][1]:.2g}" for k in METRICS]
        lines.append(f"| {entry['law']} | {entry['runs']} | " + " | ".join(cells) + " |")
    path.write_text("\n".join(lines) + "\n")


def write_figures(out: Path, summary: list[dict], scenario: str) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    laws = [e["law"] for e in summary]
    for key, (name, unit) in METRICS.items():
        mean = np.array([e[key][0] for e in summary])
        low = np.array([e[key][0] - e[key][2] for e in summary])
        high = np.array([e[key][3] - e[key][0] for e in summary])
        finite = np.isfinite(mean)
        fig, ax = plt.subplots(figsize=(4.5, 3.2), dpi=150)
        ax.bar(np.arange(len(laws))[finite], mean[finite], yerr=[low[finite], high[finite]], capsize=4,
               color="0.55", edgecolor="black", linewidth=0.6)
        for i in np.flatnonzero(~finite):
            ax.text(i, 0.0, "never", ha="center", va="bottom", fontsize=8)
        ax.set_xticks(range(len(laws)), laws)
        ax.set_ylabel(f"{name} ({unit})")
        ax.set_title(f"{name}: {scenario}", fontsize=9)
        ax.grid(axis="y", linewidth=0.3)
        fig.tight_layout()
        path = out / f"{key}.png"
        fig.savefig(path, metadata={"Software": None})
        plt.close(fig)
        paths.append(path)
    return paths


def _law_parameters(items: list[str]) -> dict:
    params = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or "." not in key:
            raise ValueError(f"--set {item!r}: expected LAW.KEY=VALUE")
        params[key] = yaml.safe_load(value)
    return params


def main(argv: list[str] | None = None) -> int:
    from auv_bringup.graph import GraphError, GraphRun, RunOptions
    from auv_control.laws import CONTROL_LAWS

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", required=True, help="scenario name or path")
    parser.add_argument("--laws", required=True, help=f"comma-separated laws from {sorted(CONTROL_LAWS)}")
    parser.add_argument("--seeds", type=int, default=1, help="number of seeds (1..N, from --first-seed)")
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--sim-time", type=float, default=None, help="override the scenario's duration (s)")
    parser.add_argument("--settle-band", type=float, default=0.3, help="settling band on the position error (m)")
    parser.add_argument("--set", action="append", default=[], metavar="LAW.KEY=VALUE", help="a law parameter")
    parser.add_argument("--out", type=Path, default=None, help="output folder")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = parser.parse_args(argv)
    laws = [name.strip() for name in a.laws.split(",") if name.strip()]
    try:
        unknown = [law for law in laws if law not in CONTROL_LAWS]
        if unknown or not laws:
            raise ValueError(f"--laws: unknown control law(s) {unknown}, known: {sorted(CONTROL_LAWS)}")
        if a.seeds < 1 or not a.settle_band > 0.0:
            raise ValueError("--seeds must be >= 1 and --settle-band > 0")
        extra = {"controller": _law_parameters(a.set)} if a.set else {}
    except ValueError as exc:
        print(f"compare_controllers: {exc}", file=sys.stderr)
        return 2
    seeds = list(range(a.first_seed, a.first_seed + a.seeds))
    if a.out is None:
        from auv_bringup.graph import default_runs_dir
        a.out = default_runs_dir() / "compare"
    a.out.mkdir(parents=True, exist_ok=True)
    rows = []
    from tqdm import tqdm

    bar = tqdm(total=len(laws) * len(seeds), unit="run", desc="compare", file=sys.stderr, leave=False,
               disable=None if not a.no_progress else True)
    for law in laws:
        for seed in seeds:
            bar.set_description_str(f"compare: {law} seed {seed}")
            options = RunOptions(scenario=a.scenario, controller=law, seed=seed, sim_time=a.sim_time,
                                 name=f"{law}_seed{seed}", runs_dir=a.out / "runs", progress=False,
                                 extra_parameters=extra)
            try:
                run = GraphRun(options)
                summary = run.execute()
            except GraphError as exc:
                print(f"compare_controllers: {law} seed {seed}: {exc}", file=sys.stderr)
                return 2
            if summary.get("error"):
                print(f"compare_controllers: {law} seed {seed}: run failed: {summary['error']}", file=sys.stderr)
                return 1
            metrics = run_metrics(Path(summary["bag"]), run.options.namespace, a.settle_band,
                                  1.0 / float(run.options.control_rate))
            rows.append({"law": law, "seed": seed, "mission_status": summary.get("mission_status"), **metrics})
            bar.write(f"{law} seed {seed}: " + ", ".join(f"{k} {v:.4g}" for k, v in metrics.items()), file=sys.stdout)
            bar.update(1)
    bar.close()
    with (a.out / "comparison.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=["law", "seed", "mission_status", *METRICS])
        writer.writeheader()
        writer.writerows(rows)
    summary = summarise(rows, laws)
    write_markdown(a.out / "comparison.md", summary, a.scenario, seeds)
    figures = write_figures(a.out, summary, Path(a.scenario).stem)
    print(f"wrote {a.out / 'comparison.csv'}, {a.out / 'comparison.md'} and {len(figures)} figures")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
