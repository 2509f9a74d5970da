#!/usr/bin/env python3
"""Start the five-node AUV graph, record every topic, run for a fixed sim time, report.

Each node is its own process (`python -m <package>.<node>`), parameters come from a generated
ROS params file plus any `--params-file` the user gives (later files win). The simulator is
held paused until the graph and the recorder are connected, then the graph runs in lockstep
until `--sim-time` seconds of simulated time. Ctrl-C, a crashed node or a stalled graph stop
every child (SIGINT, then SIGTERM, then SIGKILL), and the bag is always finalised.

Exit status: 0 when the mission completed, 1 when it did not or a node died, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "scripts"))

from auv_graph import GraphError, GraphRun, RunOptions  # noqa: E402


def parse_args(argv: list[str] | None = None) -> RunOptions:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--vehicle", default="ibubble", help="vehicle name or YAML path (default: ibubble)")
    parser.add_argument("--mission", default="default_survey", help="mission name or YAML path")
    parser.add_argument("--controller", default="pid", help="control law (ROS parameter 'controller')")
    parser.add_argument("--sim-time", type=float, default=160.0, help="simulated seconds to run (default 160)")
    parser.add_argument("--seed", type=int, default=1, help="noise seed; same seed, same bag")
    parser.add_argument("--name", default=None, help="run name: output in runs/<name>/ (default: timestamped)")
    parser.add_argument("--runs-dir", default=str(REPO / "runs"), help="where run folders go")
    parser.add_argument("--record", action=argparse.BooleanOptionalAction, default=True, help="record a bag")
    parser.add_argument("--params-file", action="append", default=[], help="extra ROS params YAML (repeatable)")
    parser.add_argument("--control-rate", type=float, default=10.0, help="lockstep control rate, Hz")
    parser.add_argument("--physics-rate", type=float, default=100.0, help="RK4 physics rate, Hz")
    parser.add_argument("--initial-pose", type=float, nargs=4, default=[0.0, 0.0, 0.0, 0.0],
                        metavar=("X", "Y", "DEPTH", "YAW"), help="start pose in map ENU (depth down, yaw ENU)")
    parser.add_argument("--current", type=float, nargs=3, default=[0.0, 0.0, 0.0], metavar=("VX", "VY", "VZ"),
                        help="constant ocean current in map ENU, m/s")
    parser.add_argument("--stall-timeout", type=float, default=30.0, help="wall seconds without progress = stall")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = parser.parse_args(argv)
    return RunOptions(
        vehicle=a.vehicle,
        mission=a.mission,
        controller=a.controller,
        sim_time=a.sim_time,
        seed=a.seed,
        name=a.name or time.strftime("run_%Y%m%d_%H%M%S"),
        runs_dir=Path(a.runs_dir),
        record=a.record,
        params_files=[Path(p) for p in a.params_file],
        control_rate=a.control_rate,
        physics_rate=a.physics_rate,
        initial_pose=list(a.initial_pose),
        current=list(a.current),
        stall_timeout=a.stall_timeout,
        progress=not a.no_progress,
    )


def main(argv: list[str] | None = None) -> int:
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
    options = parse_args(argv)
    try:
        run = GraphRun(options)
    except GraphError as exc:
        print(f"bringup: {exc}", file=sys.stderr)
        return 2
    summary = run.execute()
    print(json.dumps(summary, indent=2))
    return 0 if summary.get("ok") else 1


if __name__ == "__main__":
    raise SystemExit(main())
