"""`auv reproduce [CASE...]`: the seeds' published closed-loop results, flown through the graph, figures from the bags.

    auv reproduce                 # every case, seed 1, batch engine; table on stdout, page in runs/reproduce/
    auv reproduce F2 F6 --seeds 3 --engine processes --out runs/repro
    auv reproduce --list

Each case (F2-F16, G1) is one or more scenarios flown through the real graph (GraphRun: simulator with
its sensors, EKF, planner, controller, actuators; recorded). Each figure is computed from the bag's
ground truth, set beside the published value and its tolerance, and printed as a Markdown table; the
page <out>/index.html has the same table and one figure per case (our curves, the paper's where the
notes give values). A case the graph cannot fly yet is a 'not flown' row with the reason, never a pass.
A miss is a FAIL row with the cause found in 'why'.

Exit status: 0 when every flown figure is within its tolerance, 1 when one is not (or a run failed),
2 on bad usage (an unknown case names the known ones).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from auv_bringup.reproduce.cases import CASES, case_by_id
from auv_bringup.reproduce.table import FAIL, NOT_FLOWN, Row, markdown, measured_row

ENGINES = ("batch", "processes", "composed")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # noqa: ANN201 - argparse's signature
        print(f"reproduce: {message}", file=sys.stderr)
        raise SystemExit(2)


def _positive(text: str) -> int:
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def parse_args(argv: list[str] | None):
    parser = _Parser(prog=sys.argv[0] if sys.argv[0].startswith("auv") else "auv reproduce", description=__doc__,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", nargs="*", metavar="CASE",
                        help="case ids (default: all; see --list); CASE:RUN[,RUN] flies only those runs of a case "
                             "whose runs are separate figures (F6, G1)")
    parser.add_argument("--list", action="store_true", help="list the cases and exit")
    parser.add_argument("--seeds", type=_positive, default=1, help="seeds 1..N per run (default 1); all must pass")
    parser.add_argument("--engine", choices=ENGINES, default="batch",
                        help="how the graph runs (default batch: the same bag as processes, byte for byte)")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default <runs dir>/reproduce)")
    parser.add_argument("--jobs", type=_positive, default=1,
                        help="flights at once, each in its own process (batch engine only; default 1)")
    parser.add_argument("--reuse", action="store_true",
                        help="re-read the bags an earlier reproduce left in --out instead of flying them again "
                             "(runs without a finished bag are flown)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser.parse_args(argv)


def list_cases() -> str:
    lines = []
    for case in CASES:
        flown = ", ".join(f"{r.key}={r.scenario}" + (f" --controller {r.controller}" if r.controller else "")
                          for r in case.runs)
        lines.append(f"{case.id:4s} {case.title} [{case.source}]" + (f"\n     flies: {flown}" if flown else
                                                                      "\n     not flown: " + case.not_flown[0][2]))
    return "\n".join(lines)


def _selected(names: list[str]) -> list:
    """CASE or CASE:RUN[,RUN] arguments -> the cases to fly (all when none given), in the order given."""
    known = case_by_id()
    wanted: dict[str, list[str] | None] = {}
    for name in names or list(known):
        case_id, _, runs = name.partition(":")
        case_id = case_id.upper()
        if case_id not in known:
            raise ValueError(f"unknown case {name!r}; known: {', '.join(known)}")
        if not runs:
            wanted[case_id] = None
        elif wanted.get(case_id, []) is not None:
            wanted[case_id] = [*wanted.get(case_id, []), *(r for r in runs.split(",") if r)]
    return [known[c] if keys is None else known[c].with_runs(keys) for c, keys in wanted.items()]


def _command(run, seed: int, engine: str) -> str:  # noqa: ANN001 - a Run
    """The `auv run` line that flies one run of a case again, to the same bag."""
    return (f"auv run --scenario {run.scenario}" + (f" --controller {run.controller}" if run.controller else "")
            + (f" --sim-time {run.sim_time:g}" if run.sim_time else "") + f" --seed {seed} --engine {engine}")


def _steps(run) -> float:  # noqa: ANN001 - a Run
    """Lockstep steps a run flies (its cost), from its scenario's duration and control rate."""
    from auv_dynamics.scenario import load_scenario

    scenario = load_scenario(run.scenario)
    return (run.sim_time or scenario.duration) * scenario.control_rate


def _fly_all(tasks: list, a: argparse.Namespace, runs_dir: Path, fly_bag) -> dict:  # noqa: ANN001
    """Every (case, run, seed) flown, in order or `--jobs` at a time (spawned processes): result per key."""
    from tqdm import tqdm

    results = {}
    with tqdm(total=len(tasks), unit="run", desc="reproduce", disable=a.no_progress, file=sys.stderr) as bar:
        if a.reuse:
            from auv_bringup.reproduce.runner import earlier_result

            for case, run, seed in list(tasks):
                earlier = earlier_result(case.id, run, seed, runs_dir)
                if earlier is not None:
                    results[(case.id, run.key, seed)] = earlier
                    tasks.remove((case, run, seed))
                    bar.update(1)
        if a.jobs == 1:
            for case, run, seed in tasks:
                bar.set_postfix_str(f"{case.id} {run.key} seed {seed}")
                try:
                    results[(case.id, run.key, seed)] = fly_bag(case.id, run, seed, a.engine, runs_dir)
                except Exception as exc:  # noqa: BLE001 - a run that breaks is that case's FAIL row, not the end
                    results[(case.id, run.key, seed)] = (runs_dir, f"crashed: {type(exc).__name__}: {exc}", "")
                bar.update(1)
            return results
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        tasks.sort(key=lambda task: -_steps(task[1]))  # longest first: the pool's tail is short
        with ProcessPoolExecutor(a.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(fly_bag, case.id, run, seed, a.engine, runs_dir): (case.id, run.key, seed)
                       for case, run, seed in tasks}
            for future in as_completed(futures):
                key = futures[future]
                try:
                    results[key] = future.result()
                except Exception as exc:  # noqa: BLE001 - as above, from the worker process
                    results[key] = (runs_dir, f"crashed: {type(exc).__name__}: {exc}", "")
                bar.set_postfix_str(f"{key[0]} {key[1]} seed {key[2]} done")
                bar.update(1)
    return results


def main(argv: list[str] | None = None) -> int:
    a = parse_args(argv)
    if a.list:
        print(list_cases())
        return 0
    try:
        cases = _selected(a.cases)
    except ValueError as exc:
        print(f"reproduce: {exc}", file=sys.stderr)
        return 2
    from auv_bringup.graph import default_runs_dir
    from auv_bringup.reproduce.page import write_page
    from auv_bringup.reproduce.runner import fly_bag, read_flown

    out = a.out if a.out is not None else default_runs_dir() / "reproduce"
    try:
        (out / "runs").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"reproduce: --out: cannot create {out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    seeds = list(range(1, a.seeds + 1))
    rows: list[Row] = []
    plots: dict[str, list] = {}
    commands: dict[str, list[str]] = {}
    tasks = [(case, run, seed) for case in cases for seed in seeds for run in case.runs]
    if a.jobs > 1 and a.engine != "batch":
        print("reproduce: --jobs: more than one flight at a time only on the batch engine (a DDS graph holds "
              "its ROS_DOMAIN_ID)", file=sys.stderr)
        return 2
    start = time.monotonic()
    results = _fly_all(list(tasks), a, out / "runs", fly_bag)
    for case in cases:
        per_seed, failures = [], []
        for seed in seeds:
            flights = {}
            for run in case.runs:
                flown = read_flown(run, seed, results[(case.id, run.key, seed)])
                if flown.flight is None:
                    failures.append(f"{run.scenario} seed {seed}: {flown.error}")
                else:
                    flights[run.key] = flown.flight
                if seed == 1:
                    commands.setdefault(case.id, []).append(_command(run, seed, a.engine))
            if case.evaluate is not None and flights and len(flights) == len(case.runs):
                try:
                    measures, case_plots = case.evaluate(flights)
                except Exception as exc:  # noqa: BLE001 - one case's defect must not lose the other cases' rows
                    failures.append(f"figures of seed {seed} could not be computed: {type(exc).__name__}: {exc}")
                    continue
                per_seed.append(measures)
                if seed == 1:
                    plots[case.id] = case_plots
        if failures:
            rows.append(Row(case.id, "every run flew", "; ".join(failures), "-", "-", FAIL, "a run failed"))
        elif per_seed:
            rows += [measured_row(case.id, [m[i] for m in per_seed]) for i in range(len(per_seed[0]))]
        rows += [Row(case.id, q, "-", p, "-", NOT_FLOWN, why) for q, p, why in case.not_flown]
    total = len(tasks)
    table = markdown(rows)
    print(table)
    failed = [r for r in rows if r.result == FAIL]
    header = (f"{len(cases)} case(s), seeds {seeds}, engine {a.engine}, {total} flights in "
              f"{time.monotonic() - start:.0f} s wall: {len(failed)} figure(s) missed, "
              f"{sum(r.result == NOT_FLOWN for r in rows)} not flown.")
    page = write_page(out, rows, cases, plots, commands, header)
    (out / "reproduce.md").write_text(header + "\n\n" + table + "\n")
    print(f"\n{header}\npage: {page}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
