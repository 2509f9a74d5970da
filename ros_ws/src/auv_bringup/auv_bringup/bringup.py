#!/usr/bin/env python3
"""Start the five-node AUV graph, record every topic, run for a fixed sim time, report.

Each node is its own process (`python -m <package>.<node>`), parameters come from a generated
ROS params file plus any `--params-file` the user gives (later files win). Every input is checked
before any node starts; the scenario and the explicit options are resolved once into
runs/<name>/config/ (vehicle, mission, scenario.yaml) and every node is given those files. The
simulator is held paused until the graph and the recorder are connected, then the graph runs in
lockstep until `--sim-time` seconds of simulated time. SIGINT (Ctrl-C), SIGTERM, a crashed node
or a stalled graph stop every child (SIGINT, then SIGTERM, then SIGKILL), the bag is finalised
and summary.yaml written; children also get SIGTERM if bringup itself is killed. A recorded run
also gets report.html (figures, self-contained) and metrics.json (every summary figure) in its
folder (`--no-report` to skip). The terminal shows a short table; `--json` prints the full summary.

Exit status: 0 when the mission completed, 1 when it did not, a node died or an ERROR-level mission
monitor tripped, 2 on bad input
(one line naming the file or option and the field), 130 after SIGINT, 143 after SIGTERM. A bag
that cannot be written (disk full, read-only) stops the run with exit 1 and one line naming the
cause; python -m auv_bringup.recover_bag rebuilds the bag up to the failure (or up to a SIGKILL).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from pathlib import Path

from auv_bringup.foxglove.address import DEFAULT_ADDRESS, REMOTE_FLAG, AddressError, parse_address
from auv_bringup.graph import STOP_SIGNALS, GraphError, GraphRun, Interrupted, RunOptions, default_runs_dir


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad argument as one line (no usage block) and exits 2."""

    def error(self, message: str):  # noqa: ANN201 - argparse's signature
        print(f"bringup: {message}", file=sys.stderr)
        raise SystemExit(2)


def _integer(text: str) -> int:
    try:
        return int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None


def parse_args(argv: list[str] | None = None) -> RunOptions:
    """Command line -> RunOptions; options not given stay None (scenario value or built-in default)."""
    return parse_cli(argv)[0]


def parse_cli(argv: list[str] | None = None) -> tuple[RunOptions, bool]:
    """Command line -> (RunOptions, print the summary as JSON)."""
    parser = _Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default=None,
                        help="scenario name or YAML path: vehicle, start, environment, mission, duration, seed "
                             "(explicit options below override it)")
    parser.add_argument("--vehicle", default=None, help="vehicle name or YAML path (default: ibubble)")
    parser.add_argument("--mission", default=None, help="mission name or YAML path (default: default_survey)")
    parser.add_argument("--controller", default=None,
                        help="control law (ROS parameter 'controller'; default: the scenario's, else pid)")
    parser.add_argument("--sim-time", type=_number, default=None, help="simulated seconds to run (default 160)")
    parser.add_argument("--seed", type=_integer, default=None, help="noise seed; same seed, same bag (default 1)")
    parser.add_argument("--name", default=None, help="run name: output in runs/<name>/ (default: timestamped)")
    parser.add_argument("--runs-dir", default=None, help="where run folders go (default: $AUV_RUNS_DIR, else ./runs)")
    parser.add_argument("--record", action=argparse.BooleanOptionalAction, default=True, help="record a bag")
    parser.add_argument("--params-file", action="append", default=[], help="extra ROS params YAML (repeatable)")
    parser.add_argument("--control-rate", type=_number, default=None, help="lockstep control rate, Hz (default 10)")
    parser.add_argument("--physics-rate", type=_number, default=None, help="RK4 physics rate, Hz (default 100)")
    parser.add_argument("--initial-pose", type=_number, nargs=4, default=None,
                        metavar=("X", "Y", "DEPTH", "YAW"), help="start pose in map ENU (depth down, yaw ENU)")
    parser.add_argument("--current", type=_number, nargs=3, default=None, metavar=("VX", "VY", "VZ"),
                        help="constant ocean current in map ENU, m/s (default: the scenario's, else none)")
    parser.add_argument("--stall-timeout", type=_number, default=30.0, help="wall seconds without progress = stall")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--namespace", default="auv", help="ROS namespace every node is started in: topics "
                        "/<namespace>/imu/data, ..., nodes /<namespace>/simulator, ... (default auv)")
    parser.add_argument("--free-running", action="store_true",
                        help="free-running mode: the simulator steps on a wall-clock timer, the nodes on timers "
                             "and arrivals (not byte-reproducible; lockstep is the default)")
    parser.add_argument("--real-time-factor", type=_number, default=None,
                        help="free-running only: sim seconds per wall second (default 1.0 = real time)")
    parser.add_argument("--fleet", default=None, help="fleet file (name in ros_ws/src/auv_bringup/config/fleets/ "
                        "or path): several vehicles, each in its own namespace, one simulator, one bag; not with "
                        "--scenario/--vehicle/--mission/--initial-pose/--namespace")
    parser.add_argument("--engine", choices=("processes", "composed", "batch"), default="processes",
                        help="how the nodes run: 'processes' (one process each over DDS, the default), 'composed' "
                             "(one process over DDS) or 'batch' (bringup's own process on an in-process bus, no "
                             "DDS, lockstep only: fastest). Same nodes, same bag")
    parser.add_argument("--composed", action="store_true", help="the same as --engine composed")
    parser.add_argument("--report", action=argparse.BooleanOptionalAction, default=True,
                        help="write report.html and metrics.json into the run folder (recorded runs)")
    parser.add_argument("--json", action="store_true", help="print the full summary as JSON instead of a table")
    parser.add_argument("--foxglove", nargs="?", const=DEFAULT_ADDRESS, default=None, metavar="HOST:PORT",
                        help=f"serve the run to Foxglove (WebSocket, no ROS install needed): every recorded topic, "
                             f"/tf, markers, sim time, parameters and mission services (default {DEFAULT_ADDRESS}; "
                             f"port 0: any free port; see docs/foxglove.md)")
    parser.add_argument(REMOTE_FLAG, action="store_true",
                        help="allow a --foxglove address that is not loopback (the server has no authentication)")
    a = parser.parse_args(argv)
    if a.foxglove is not None:
        try:
            parse_address(a.foxglove, a.foxglove_remote)
        except AddressError as exc:
            parser.error(f"--foxglove: {exc}")
    elif a.foxglove_remote:
        parser.error(f"{REMOTE_FLAG}: only with --foxglove")
    if a.real_time_factor is not None and not a.free_running:
        parser.error("--real-time-factor: only with --free-running (lockstep runs as fast as it can)")
    return RunOptions(
        scenario=a.scenario,
        vehicle=a.vehicle,
        mission=a.mission,
        controller=a.controller,
        sim_time=a.sim_time,
        seed=a.seed,
        name=a.name if a.name is not None else time.strftime("run_%Y%m%d_%H%M%S"),
        runs_dir=Path(a.runs_dir) if a.runs_dir else default_runs_dir(),
        record=a.record,
        params_files=[Path(p) for p in a.params_file],
        control_rate=a.control_rate,
        physics_rate=a.physics_rate,
        initial_pose=a.initial_pose,
        current=a.current,
        stall_timeout=a.stall_timeout,
        progress=not a.no_progress,
        namespace=a.namespace,
        free_running=a.free_running,
        real_time_factor=1.0 if a.real_time_factor is None else a.real_time_factor,
        fleet=a.fleet,
        report=a.report,
        composed=a.composed,
        engine="composed" if a.composed else a.engine,
        foxglove=a.foxglove,
        foxglove_remote=a.foxglove_remote,
    ), a.json


def main(argv: list[str] | None = None) -> int:
    from auv_common.dds import apply_dds_environment

    apply_dds_environment()  # loopback only, the project's Fast DDS profile: before rclpy starts
    os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
    current: dict[str, GraphRun | None] = {"run": None}

    def on_signal(signum: int, _frame) -> None:  # noqa: ANN001
        run = current["run"]
        if run is None:
            raise Interrupted(signum)  # nothing started yet: stop at once
        run.request_stop(signum)  # the supervision loop stops the children and finalises the bag

    for sig in STOP_SIGNALS:
        signal.signal(sig, on_signal)
    try:
        options, as_json = parse_cli(argv)
        current["run"] = run = GraphRun(options)
    except GraphError as exc:
        print(f"bringup: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"bringup: {exc} before any node started", file=sys.stderr)
        return 128 + exc.signum
    print(f"bringup: run '{options.name}' on ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} (loopback only); "
          f"output in {run.run_dir}", file=sys.stderr)
    summary = run.execute()
    if as_json:
        print(json.dumps(summary, indent=2))
    else:
        from auv_bringup.report.table import summary_table

        print(summary_table(summary))
    if (summary.get("error") or "").startswith("recording failed"):
        unsaved = f"; summary not written: {summary['summary_error']}" if summary.get("summary_error") else ""
        recover = f"; the bag up to the failure: {summary['recover']}" if summary.get("recover") else ""
        print(f"bringup: {summary['error']}{unsaved}{recover}", file=sys.stderr)
        return 1
    if run.stop_signal is not None:
        print(f"bringup: stopped by {signal.Signals(run.stop_signal).name}; summary in {run.run_dir / 'summary.yaml'}",
              file=sys.stderr)
        return 128 + run.stop_signal
    return 0 if summary.get("ok") else 1


if __name__ == "__main__":
    raise SystemExit(main())
