#!/usr/bin/env python3
"""Print the wall-time cost of `auv run --foxglove` with no client connected (target <= 5 % extra).

    .venv/bin/python scripts/benchmark_foxglove.py                      # batch engine, 3 pairs of 30 s runs
    .venv/bin/python scripts/benchmark_foxglove.py --engine processes --repeats 2 --sim-time 20
    .venv/bin/python scripts/benchmark_foxglove.py --client             # also with a client on odometry

Runs are interleaved (plain, served, plain, served, ...) so that a change in the machine's load hits
both alike; the figure is the median flight wall time (release to end, the summary's wall_time) of
each, and their ratio; with it the CPU time the run used (bringup's process and its node processes:
less sensitive to other load than wall time). On a shared machine one pair can still differ by more
than the effect, so the server's own cost is also measured where it is paid: the recorder's tap calls `message` once per
recorded message; its cost per call with no subscriber, times the run's message count, over the
plain run's wall time, is the overhead independent of the machine's load.
Numbers are printed, never asserted.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _cpu_s() -> float:
    """CPU seconds used so far by this process and its reaped children (the node processes)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _fly(runs: Path, name: str, engine: str, sim_time: float, foxglove: bool, client: bool) -> dict:
    from auv_bringup.graph import GraphRun, RunOptions

    run = GraphRun(RunOptions(name=name, runs_dir=runs, progress=False, engine=engine, sim_time=sim_time,
                              print_events=False, foxglove="127.0.0.1:0" if foxglove else None))
    if client:
        threading.Thread(target=_watch_odometry, args=(run,), daemon=True).start()
    cpu = _cpu_s()
    summary = run.execute()
    summary["cpu_time"] = _cpu_s() - cpu
    return summary


def _watch_odometry(run) -> None:  # noqa: ANN001
    sys.path.insert(0, str(REPO / "tests"))
    from foxglove_client import FoxgloveClient

    while run.live is None:
        time.sleep(0.01)
    client = FoxgloveClient(run.live.server.url)
    client.subscribe("/auv/odometry/filtered")
    client.wait(lambda: client.closed, timeout=3600, what="the end of the run")


def tap_cost_us(calls: int = 200_000) -> float:
    """Median cost of one FoxgloveServer.message call with no subscriber (the run's per-message price), us."""
    from types import SimpleNamespace

    from auv_bringup.foxglove.server import FoxgloveServer

    server = FoxgloveServer("127.0.0.1", 0, name="benchmark")
    try:
        server.connection(SimpleNamespace(topic="/auv/imu/data", msgtype="sensor_msgs/msg/Imu",
                                          msgdef=SimpleNamespace(data="")))
        payload = bytes(300)
        samples = []
        for _ in range(5):
            t0 = time.perf_counter()
            for i in range(calls):
                server.message("/auv/imu/data", i, payload)
            samples.append((time.perf_counter() - t0) / calls * 1e6)
        return statistics.median(samples)
    finally:
        server.stop()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--engine", choices=("batch", "processes", "composed"), default="batch")
    parser.add_argument("--sim-time", type=float, default=30.0)
    parser.add_argument("--repeats", type=int, default=3, help="pairs of runs (plain, served)")
    parser.add_argument("--client", action="store_true", help="also runs with a client subscribed to odometry")
    a = parser.parse_args()
    kinds = [("plain", False, False), ("served", True, False)] + ([("client", True, True)] if a.client else [])
    walls: dict[str, list[float]] = {k: [] for k, _f, _c in kinds}
    cpus: dict[str, list[float]] = {k: [] for k, _f, _c in kinds}
    messages = 0
    with tempfile.TemporaryDirectory(prefix="bench_foxglove_") as tmp:
        for i in range(a.repeats):
            for kind, foxglove, client in kinds:
                summary = _fly(Path(tmp), f"{kind}_{i}", a.engine, a.sim_time, foxglove, client)
                if summary.get("error"):
                    print(f"{kind} run {i}: {summary['error']}", file=sys.stderr)
                    return 1
                walls[kind].append(summary["wall_time"])
                cpus[kind].append(summary["cpu_time"])
                messages = sum(summary["message_counts"].values())
                print(f"  {a.engine:9s} {kind:6s} run {i}: {summary['wall_time']:7.2f} s wall "
                      f"({summary['real_time_factor']} x real time), {summary['cpu_time']:7.2f} s CPU", flush=True)
    plain = statistics.median(walls["plain"])
    plain_cpu = statistics.median(cpus["plain"])
    print(f"\n{a.engine} engine, {a.sim_time:g} s sim, {a.repeats} interleaved pairs, {messages} messages a run")
    for kind, _f, _c in kinds:
        median, cpu = statistics.median(walls[kind]), statistics.median(cpus[kind])
        print(f"  {kind:6s} median flight wall time {median:7.2f} s ({(median / plain - 1) * 100:+.1f} % vs plain), "
              f"median CPU time {cpu:7.2f} s ({(cpu / plain_cpu - 1) * 100:+.1f} %)")
    per_call = tap_cost_us()
    print(f"  tap cost with no client: {per_call:.2f} us a message x {messages} = {per_call * messages / 1e6:.3f} s "
          f"= {per_call * messages / 1e6 / plain * 100:.2f} % of the plain run's wall time")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
