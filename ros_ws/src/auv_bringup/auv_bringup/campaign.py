#!/usr/bin/env python3
"""Run a Monte-Carlo campaign: scenarios x control laws x seeds x perturbations, on Dask distributed.

    python -m auv_bringup.campaign campaign.yaml                    # LocalCluster, one worker per core
    python -m auv_bringup.campaign campaign.yaml --workers 4
    python -m auv_bringup.campaign campaign.yaml --scheduler tcp://10.0.0.5:8786   # a real cluster

The file (auv_bringup/campaign_file.py describes it) is checked whole before any run starts: an unknown
key, law (the controller registry), scenario, or a perturbation bringup would refuse, or an empty
matrix, stops with one line naming the file and the entry (exit 2). Each run is one bringup process
(its own graph, its own run folder `<out>/runs/<run id>/` with bag, report.html and metrics.json) on
a ROS_DOMAIN_ID of its own on its host: --domain-base + the worker's number when that id is free,
else the next free one of the 21 from the base (each run holds a lock file per id in the host's temp
folder while it flies, so two workers or two campaigns on one host never share a domain). A run
that fails, stalls (bringup's --stall-timeout) or outlives run_timeout is recorded with that status;
the campaign goes on. Results go to `<out>/results/<run id>.json` as each run ends; a re-run of the
same file skips the runs already finished (and retries the others). At the end: `<out>/campaign.csv` (one row per run:
matrix cell, status, every metric) and `<out>/boxplots.png` (the main metrics per scenario, law and
perturbation). Exit status: 0 every run finished, 1 some did not, 2 bad campaign file or option.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import zlib
from collections.abc import Iterator
from pathlib import Path

import yaml

BRINGUP = ("-m", "auv_bringup.bringup")  # run with this interpreter, so the run sees the same installed packages
FINISHED = "finished"
KEY_COLUMNS = ("run_id", "scenario", "law", "perturbation", "seed", "status", "exit_code", "ok", "ros_domain_id",
               "engine", "wall_s", "error")
BOX_METRICS = ("cross_track_rms_straight", "along_track_rms", "depth_tracking_rms", "estimator_horizontal_rms",
               "saturation_fraction", "mean_abs_thrust")
DOMAIN_SPAN = 21  # domain ids base .. base + 20


class CampaignError(ValueError):
    """The campaign cannot start: one line naming the file (or option) and the entry."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # noqa: ANN201 - argparse's signature
        print(f"campaign: {message}", file=sys.stderr)
        raise SystemExit(2)


# ---------------------------------------------------------------- checking (before any run)

def params_document(values: dict) -> dict:
    """A perturbation's params as a ROS params file (node: ros__parameters: ...)."""
    return {node: {"ros__parameters": dict(params)} for node, params in values.items()}


def _dry_run(source: str, field: str, options_kwargs: dict, params: dict | None) -> None:
    """Resolve one run exactly as bringup would (files, options, params) without starting it."""
    from auv_bringup.graph import GraphError, GraphRun, RunOptions

    with tempfile.TemporaryDirectory(prefix="auv_campaign_check_") as tmp:
        files = []
        if params:
            path = Path(tmp) / "params.yaml"
            path.write_text(yaml.safe_dump(params_document(params), sort_keys=False))
            files.append(path)
        try:
            # a check, not a run: on the batch engine it holds no ROS domain (auv_bringup.graph.claim_domain)
            GraphRun(RunOptions(name="check", runs_dir=Path(tmp) / "runs", params_files=files,
                                **{"engine": "batch", **options_kwargs}))
        except GraphError as exc:
            problem = " ".join(str(exc).split()).replace(str(Path(tmp) / "params.yaml"), "params")
            raise CampaignError(f"{source}: field '{field}': {problem}") from None


def load_and_check(path: str | Path):
    """The campaign, every entry checked; CampaignError naming the file and entry otherwise."""
    from auv_bringup.campaign_file import load_campaign
    from auv_common.config import ConfigError
    from auv_control.laws import CONTROL_LAWS

    try:
        campaign = load_campaign(path)
    except (ConfigError, FileNotFoundError) as exc:
        raise CampaignError(" ".join(str(exc).split())) from None
    source = campaign.source
    for i, law in enumerate(campaign.laws):
        if law not in CONTROL_LAWS:
            raise CampaignError(f"{source}: field 'laws[{i}]': unknown control law '{law}', known: "
                                f"{sorted(CONTROL_LAWS)}")
    base = {"controller": campaign.laws[0], "sim_time": campaign.sim_time, "stall_timeout": campaign.stall_timeout}
    for i, scenario in enumerate(campaign.scenarios):
        _dry_run(source, f"scenarios[{i}]", {**base, "scenario": scenario}, None)
    for i, p in enumerate(campaign.perturbations):
        for law in campaign.laws:  # a perturbation's gains are checked against every law they may reach
            _dry_run(source, f"perturbations[{i}]", {**base, "controller": law, "scenario": campaign.scenarios[0],
                                                      "current": list(p.current) if p.current else None}, p.params)
    return campaign


# ---------------------------------------------------------------- one run (on a worker)

def worker_number() -> int:
    """The Dask worker's number (its name on a LocalCluster: 0, 1, ...); 0 outside a worker."""
    try:
        from distributed import get_worker

        name = get_worker().name
    except (ImportError, ValueError):
        return 0
    text = str(name)
    tail = text.rsplit("-", 1)[-1]
    return int(tail) if tail.isdigit() else zlib.crc32(text.encode()) % DOMAIN_SPAN


@contextlib.contextmanager
def claimed_domain(base: int, preferred: int, lock_dir: Path | None = None) -> Iterator[int]:
    """A ROS_DOMAIN_ID in base .. base + 20 that no other run on this host holds while the block runs:
    an exclusive flock on <temp>/auv_ros_domains/<id>.lock, the `preferred` slot first (the worker's
    number), then the next free one; when all are held, wait for the preferred one. The lock goes with
    the run (or with its process, if that dies)."""
    lock_dir = lock_dir or Path(tempfile.gettempdir()) / "auv_ros_domains"
    lock_dir.mkdir(parents=True, exist_ok=True)
    order = [base + (preferred + k) % DOMAIN_SPAN for k in range(DOMAIN_SPAN)]
    for blocking, candidates in ((False, order), (True, order[:1])):
        for domain in candidates:
            handle = open(lock_dir / f"{domain}.lock", "w")  # noqa: SIM115 - held for the block, closed below
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
            except BlockingIOError:
                handle.close()
                continue
            try:
                yield domain
            finally:
                handle.close()  # releases the lock
            return


def _status(rc: int | None, timed_out: bool, summary: dict | None) -> str:
    if timed_out:
        return "timeout"
    if rc == 2:
        return "bad input"
    if summary is None:
        return "failed"
    if summary.get("stall"):
        return "stalled"
    if summary.get("error") or summary.get("crashed_nodes"):
        return "failed"
    return FINISHED


def execute_run(spec: dict, out: str, domain_base: int) -> dict:
    """One cell of the matrix; its result (also written to results/<id>.json).

    On the batch engine the run flies in this (worker) process, which imported everything with its
    first run; on the DDS engines it is one bringup process.
    """
    out_dir = Path(out)
    shutil.rmtree(out_dir / "runs" / spec["run_id"], ignore_errors=True)  # a previous unfinished attempt
    with claimed_domain(domain_base, worker_number()) as domain:
        if spec.get("engine", "batch") == "batch":
            return _execute_run_in_process(spec, out_dir, domain)
        return _execute_run_on(spec, out_dir, domain)


def bringup_arguments(spec: dict, runs: Path) -> list[str]:
    """The bringup command line of a campaign run (after `auv run`): also how to fly it again by hand."""
    args = ["--runs-dir", str(runs), "--name", spec["run_id"], "--no-progress",
            "--scenario", spec["scenario"], "--controller", spec["law"], "--seed", str(spec["seed"]),
            "--stall-timeout", str(spec["stall_timeout"]), "--engine", spec.get("engine", "batch")]
    if spec["sim_time"] is not None:
        args += ["--sim-time", str(spec["sim_time"])]
    if spec["current"] is not None:
        args += ["--current", *(str(v) for v in spec["current"])]
    if spec["params_file"] is not None:
        args += ["--params-file", spec["params_file"]]
    return args


def _execute_run_in_process(spec: dict, out_dir: Path, domain: int) -> dict:
    """execute_run on the batch engine, in this process: bringup's own options, checks and summary."""
    import threading

    from auv_bringup.bringup import parse_cli
    from auv_bringup.graph import GraphError, GraphRun

    runs = out_dir / "runs"
    os.environ.update({"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": str(domain)})
    # rcl sets up its log files once per process: one folder per worker for every run it flies.
    os.environ.setdefault("ROS_LOG_DIR", str(out_dir / "logs" / f"worker{worker_number()}"))
    start = time.monotonic()
    options, _ = parse_cli(bringup_arguments(spec, runs))
    options.report = True
    options.print_events = False  # a worker's runs are many: their events are in each summary and report
    summary, rc, timed_out, error = None, None, False, None
    try:
        run = GraphRun(options)
    except GraphError as exc:
        rc, error = 2, " ".join(str(exc).split())
    else:
        watchdog = threading.Timer(spec["run_timeout"], run.request_stop, args=(signal.SIGTERM,))
        watchdog.daemon = True
        watchdog.start()
        try:
            summary = run.execute()
        finally:
            watchdog.cancel()
        timed_out = run.stop_signal is not None
        rc = 128 + run.stop_signal if timed_out else (0 if summary.get("ok") else 1)
    return _result(spec, out_dir, domain, rc, timed_out, error, time.monotonic() - start)


def _execute_run_on(spec: dict, out_dir: Path, domain: int) -> dict:
    """execute_run as a bringup process, on a domain this run holds."""
    runs = out_dir / "runs"
    cmd = [sys.executable, *BRINGUP, *bringup_arguments(spec, runs), "--json"]
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": str(domain)}
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True,
                            start_new_session=True)
    timed_out = False
    try:
        _stdout, stderr = proc.communicate(timeout=spec["run_timeout"])
    except subprocess.TimeoutExpired:
        timed_out = True
        proc.send_signal(signal.SIGTERM)  # bringup stops its nodes, finalises the bag, writes the summary
        try:
            _stdout, stderr = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            _stdout, stderr = proc.communicate()
    last_line = (stderr.strip().splitlines() or ["no output"])[-1]
    return _result(spec, out_dir, domain, proc.returncode, timed_out, last_line, time.monotonic() - start)


def _result(spec: dict, out_dir: Path, domain: int, rc: int | None, timed_out: bool, error_hint: str | None,
            wall_s: float) -> dict:
    """The run's result row from its run folder (summary.yaml, metrics.json), written to results/<id>.json."""
    run_id = spec["run_id"]
    run_dir = out_dir / "runs" / run_id
    summary_path, metrics_path = run_dir / "summary.yaml", run_dir / "metrics.json"
    summary = yaml.safe_load(summary_path.read_text()) if summary_path.is_file() else None
    metrics = json.loads(metrics_path.read_text()) if metrics_path.is_file() else {}
    status = _status(rc, timed_out, summary)
    error = None
    if status != FINISHED:
        error = (summary or {}).get("error") or error_hint or "no output"
        if timed_out:
            error = f"still running after {spec['run_timeout']:g} s wall; stopped"
    result = {
        "run_id": run_id, "scenario": spec["scenario_label"], "law": spec["law"], "perturbation": spec["perturbation"],
        "seed": spec["seed"], "status": status, "exit_code": rc,
        "ok": bool((summary or {}).get("ok", False)), "ros_domain_id": domain, "engine": spec.get("engine", "batch"),
        "wall_s": round(wall_s, 2), "error": error,
        **{k: v for k, v in metrics.items() if isinstance(v, int | float | str | type(None)) and k not in KEY_COLUMNS},
    }
    results = out_dir / "results"
    results.mkdir(parents=True, exist_ok=True)
    staged = results / f".{run_id}.json"
    staged.write_text(json.dumps(result, indent=2) + "\n")
    staged.replace(results / f"{run_id}.json")  # a result file is whole or absent
    return result


# ---------------------------------------------------------------- campaign

def run_specs(campaign, out_dir: Path) -> list[dict]:
    """The matrix as plain dicts (what is shipped to the workers); perturbation params files written."""
    specs = []
    params_dir = out_dir / "params"
    for run in campaign.expand():
        p = run.perturbation
        params_file = None
        if p.params:
            params_dir.mkdir(parents=True, exist_ok=True)
            path = params_dir / f"{p.name}.yaml"
            path.write_text(yaml.safe_dump(params_document(p.params), sort_keys=False))
            params_file = str(path)
        specs.append({"run_id": run.run_id, "scenario": run.scenario, "scenario_label": run.scenario_label,
                      "law": run.law, "seed": run.seed, "perturbation": p.name,
                      "current": list(p.current) if p.current else None, "params_file": params_file,
                      "sim_time": campaign.sim_time, "stall_timeout": campaign.stall_timeout,
                      "run_timeout": campaign.run_timeout, "engine": campaign.engine})
    return specs


def finished_results(out_dir: Path) -> dict[str, dict]:
    found = {}
    for path in sorted((out_dir / "results").glob("*.json")):
        result = json.loads(path.read_text())
        if result.get("status") == FINISHED:
            found[result["run_id"]] = result
    return found


def execute(specs: list[dict], out_dir: Path, scheduler: str | None, workers: int, domain_base: int,
            progress: bool) -> list[dict]:
    """Submit every spec to the cluster; results as they come (a task that raised is a failed run)."""
    from distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, silence_logs=40)
    client = Client(scheduler if scheduler is not None else cluster)
    results = []
    try:
        futures = {client.submit(execute_run, spec, str(out_dir), domain_base, key=f"run-{spec['run_id']}",
                                 pure=False): spec for spec in specs}
        with tqdm(total=len(futures), unit="run", desc="campaign", disable=not progress) as bar:
            for future in as_completed(futures):
                spec = futures[future]
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - a run that broke the worker is a failed run
                    result = {"run_id": spec["run_id"], "scenario": spec["scenario_label"], "law": spec["law"],
                              "perturbation": spec["perturbation"], "seed": spec["seed"], "status": "failed",
                              "error": f"{type(exc).__name__}: {exc}"}
                results.append(result)
                bar.update(1)
                bar.set_postfix_str(f"{result['run_id']}: {result['status']}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return results


def write_table(results: list[dict], path: Path) -> None:
    extra = sorted({k for r in results for k in r} - set(KEY_COLUMNS))
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[*KEY_COLUMNS, *extra], extrasaction="ignore")
        writer.writeheader()
        for r in results:
            writer.writerow({k: "" if r.get(k) is None else r.get(k) for k in (*KEY_COLUMNS, *extra)})


def write_boxplots(results: list[dict], path: Path) -> None:
    """One box per (scenario, law, perturbation) for each main metric, finished runs only."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    finished = [r for r in results if r.get("status") == FINISHED]
    groups = sorted({(r["scenario"], r["law"], r["perturbation"]) for r in finished})
    metrics = [m for m in BOX_METRICS if any(isinstance(r.get(m), int | float) for r in finished)]
    fig = Figure(figsize=(max(6.0, 1.4 * len(groups) + 2), 2.8 * max(len(metrics), 1)))
    FigureCanvasAgg(fig)
    for row, metric in enumerate(metrics):
        ax = fig.add_subplot(len(metrics), 1, row + 1)
        data = [[r[metric] for r in finished if (r["scenario"], r["law"], r["perturbation"]) == g
                 and isinstance(r.get(metric), int | float)] for g in groups]
        ax.boxplot(data, tick_labels=["\n".join(g) for g in groups])
        ax.set_ylabel(metric, fontsize=8)
        ax.tick_params(axis="x", labelsize=7)
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{len(finished)} finished runs; boxes per scenario / law / perturbation")
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=100)


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("campaign", help="campaign name (auv list campaigns) or YAML path")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default runs/campaigns/<name>)")
    parser.add_argument("--scheduler", default=None, help="Dask scheduler address (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="LocalCluster workers (one per core)")
    parser.add_argument("--domain-base", type=int, default=100,
                        help="first ROS_DOMAIN_ID (worker n: base + n, or the next free)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = parser.parse_args(argv)
    if a.workers < 1:
        parser.error(f"--workers: must be at least 1, got {a.workers}")
    if not 0 <= a.domain_base <= 232 - DOMAIN_SPAN:
        parser.error(f"--domain-base: must be in [0, {232 - DOMAIN_SPAN}], got {a.domain_base}")
    from auv_common.dds import apply_dds_environment

    apply_dds_environment()  # loopback only, the project's Fast DDS profile
    try:
        campaign = load_and_check(a.campaign)
    except CampaignError as exc:
        print(f"campaign: {exc}", file=sys.stderr)
        return 2
    from auv_bringup.graph import default_runs_dir

    out_dir = (a.out or default_runs_dir() / "campaigns" / campaign.name).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(campaign.source, out_dir / "campaign.yaml")
    specs = run_specs(campaign, out_dir)
    done = finished_results(out_dir)
    todo = [s for s in specs if s["run_id"] not in done]
    print(f"campaign '{campaign.name}': {len(specs)} runs, {len(specs) - len(todo)} already finished, "
          f"{len(todo)} to run; output in {out_dir}", file=sys.stderr)
    new = execute(todo, out_dir, a.scheduler, a.workers, a.domain_base, not a.no_progress) if todo else []
    by_id = {**done, **{r["run_id"]: r for r in new}}
    results = [by_id[s["run_id"]] for s in specs]
    write_table(results, out_dir / "campaign.csv")
    write_boxplots(results, out_dir / "boxplots.png")
    counts: dict[str, int] = {}
    for r in results:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    print(", ".join(f"{n} {status}" for status, n in sorted(counts.items())) + f"; table {out_dir / 'campaign.csv'}")
    return 0 if counts.get(FINISHED, 0) == len(results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
