#!/usr/bin/env python3
"""Time a run's summary + report as bringup makes them, from its run folder (the bag and config/ alone).

    .venv/bin/python scripts/benchmark_report.py runs/<name>              # median of 3, in this process
    .venv/bin/python scripts/benchmark_report.py runs/<name> --fresh      # each in a new interpreter
    .venv/bin/python scripts/benchmark_report.py runs/<name> --repeat 5 --out /tmp/bench

One repetition = bringup's summary (analyse_bag per vehicle) then its report (write_report per vehicle,
into --out, default a temporary folder), from an empty bag cache. By default the repetitions run in
this process, the report's modules imported beforehand (their import time is printed apart). --fresh
runs each repetition in a new interpreter and starts the clock before importing the report's modules
(rosbags excepted: bringup's recorder has it loaded), so it includes what a bringup process pays once:
importing matplotlib and generating the message decoders.

Printed: the wall time of each repetition, the median and its CPU time (a loaded machine shows as wall
time above CPU time), and the median repetition's breakdown: imports (--fresh only), bag read (opening,
reading and decoding the bag), metrics (analyse_bag, read_series, extra_metrics and the file writes:
the rest), figures (the PNGs), page (the HTML).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PHASES = ("imports", "bag read", "metrics", "figures", "page")


class _Timer:
    """Wall time spent inside wrapped functions (outermost calls only), per phase."""

    def __init__(self) -> None:
        self.spent: dict[str, float] = {}
        self._depth = 0

    def wrap(self, phase: str, fn):
        def timed(*args, **kwargs):
            if self._depth:
                return fn(*args, **kwargs)
            self._depth += 1
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.spent[phase] = self.spent.get(phase, 0.0) + time.perf_counter() - start
                self._depth -= 1
        return timed


class _Bench:
    """The report's modules, instrumented; repeat() times one summary + report."""

    def __init__(self, run_dir: Path) -> None:
        import auv_bringup.report as report_module
        import auv_bringup.report.series as series
        import auv_bringup.run_report as run_report
        import auv_common.bag as bag_module
        from auv_guidance.mission import load_mission

        self.bag = run_dir / "bag"
        self.bag_module, self.report_module, self.run_report = bag_module, report_module, run_report
        self.namespaces = run_report.bag_namespaces(self.bag)
        self.fleet = len(self.namespaces) > 1
        self.missions = {ns: load_mission(run_dir / "config" / ns / "mission.yaml" if self.fleet
                                          else run_dir / "config" / "mission.yaml") for ns in self.namespaces}
        self.timer = _Timer()
        for module in (bag_module, run_report, series):  # the bag readers, where the report's modules call them
            for name in ("read_messages", "message_counts"):
                if hasattr(module, name):
                    setattr(module, name, self.timer.wrap("bag read", getattr(module, name)))
        report_module.all_figures = self.timer.wrap("figures", report_module.all_figures)
        report_module.render = self.timer.wrap("page", report_module.render)

    def repeat(self, out_root: Path, start: float, cpu: float, spent: dict[str, float] | None = None) -> dict:
        getattr(self.bag_module, "clear_cache", lambda: None)()  # a tree without the bag cache: nothing to clear
        self.timer.spent = dict(spent or {})
        for ns in self.namespaces:  # bringup's summary
            self.run_report.analyse_bag(self.bag, self.missions[ns], namespace=ns)
        summary = time.perf_counter() - start
        for ns in self.namespaces:  # bringup's report
            self.report_module.write_report(self.bag, out_root / ns if self.fleet else out_root,
                                            self.missions[ns], namespace=ns)
        total = time.perf_counter() - start
        phases = dict(self.timer.spent)
        phases["metrics"] = total - sum(phases.get(p, 0.0) for p in PHASES if p != "metrics")
        return {"total": total, "summary": summary, "cpu": time.process_time() - cpu, "phases": phases,
                "vehicles": len(self.namespaces)}


def _one_fresh(run_dir: Path, out_root: Path) -> dict:
    """One repetition in this (new) interpreter, the clock started before the report's imports."""
    import rosbags.rosbag2  # noqa: F401 - loaded in bringup before the summary (its recorder)
    import rosbags.typesys  # noqa: F401

    start, cpu = time.perf_counter(), time.process_time()
    bench = _Bench(run_dir)
    imports = time.perf_counter() - start
    return bench.repeat(out_root, start, cpu, {"imports": imports})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", type=Path, help="run folder (holds bag/ and config/)")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions (the median is reported)")
    parser.add_argument("--fresh", action="store_true", help="each repetition in a new interpreter, imports timed")
    parser.add_argument("--out", type=Path, default=None, help="where the reports go (default: a temporary folder)")
    parser.add_argument("--one-fresh", action="store_true", help=argparse.SUPPRESS)  # a --fresh repetition
    a = parser.parse_args(argv)
    if not (a.run_dir / "bag" / "metadata.yaml").is_file():
        print(f"benchmark_report: {a.run_dir / 'bag'}: not a rosbag2 folder", file=sys.stderr)
        return 2
    out_root = a.out or Path(tempfile.mkdtemp(prefix="benchmark_report_"))
    if a.one_fresh:
        print(json.dumps(_one_fresh(a.run_dir, out_root)))
        return 0

    rows = []
    if a.fresh:
        for _ in range(max(a.repeat, 1)):
            done = subprocess.run([sys.executable, __file__, str(a.run_dir), "--one-fresh", "--out", str(out_root)],
                                  capture_output=True, text=True, env=os.environ, check=True)
            rows.append(json.loads(done.stdout.strip().splitlines()[-1]))
    else:
        start = time.perf_counter()
        bench = _Bench(a.run_dir)
        imports = time.perf_counter() - start
        for _ in range(max(a.repeat, 1)):
            rows.append(bench.repeat(out_root, time.perf_counter(), time.process_time()))

    totals = [r["total"] for r in rows]
    median = sorted(rows, key=lambda r: r["total"])[(len(rows) - 1) // 2]
    print(f"{a.run_dir.name}: {median['vehicles']} vehicle(s), summary + report wall time (s)"
          f"{' in fresh interpreters' if a.fresh else ''}: " + " ".join(f"{t:.3f}" for t in totals)
          + f"  median {statistics.median(totals):.3f} (CPU {median['cpu']:.3f})")
    print(f"  median repetition: summary {median['summary']:.3f}, report {median['total'] - median['summary']:.3f}; "
          + ", ".join(f"{p} {median['phases'][p]:.3f}" for p in PHASES if p in median["phases"]))
    if not a.fresh:
        print(f"  imports (once per process, not timed above): {imports:.3f}")
    print(f"  reports in {out_root}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
