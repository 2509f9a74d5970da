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

from auv_graph import GraphError, GraphRun, RunOptions, scenario_defaults  # noqa: E402


def parse_args(argv: list[str] | None = None) -> RunOptions:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default=None,
                        help="scenario name or YAML path: vehicle, start, environment, mission, duration, seed "
                             "(explicit options below override it)")
    parser.add_argument("--vehicle", default=None, help="vehicle name or YAML path (default: ibubble)")
    parser.add_argument("--mission", default=None, help="mission name or YAML path (default: default_survey)")
    parser.add_argument("--controller", default="pid", help="control law (ROS parameter 'controller')")
    parser.add_argument("--sim-time", type=float, default=None, help="simulated seconds to run (default 160)")
    parser.add_argument("--seed", type=int, default=None, help="noise seed; same seed, same bag (default 1)")
    parser.add_argument("--name", default=None, help="run name: output in runs/<name>/ (default: timestamped)")
    parser.add_argument("--runs-dir", default=str(REPO / "runs"), help="where run folders go")
    parser.add_argument("--record", action=argparse.BooleanOptionalAction, default=True, help="record a bag")
    parser.add_argument("--params-file", action="append", default=[], help="extra ROS params YAML (repeatable)")
    parser.add_argument("--control-rate", type=float, default=None, help="lockstep control rate, Hz (default 10)")
    parser.add_argument("--physics-rate", type=float, default=None, help="RK4 physics rate, Hz (default 100)")
    parser.add_argument("--initial-pose", type=float, nargs=4, default=None,
                        metavar=("X", "Y", "DEPTH", "YAW"), help="start pose in map ENU (depth down, yaw ENU)")
    parser.add_argument("--current", type=float, nargs=3, default=[0.0, 0.0, 0.0], metavar=("VX", "VY", "VZ"),
                        help="constant ocean current in map ENU, m/s")
    parser.add_argument("--stall-timeout", type=float, default=30.0, help="wall seconds without progress = stall")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = parser.parse_args(argv)
    base = scenario_defaults(a.scenario) if a.scenario else {}

    def pick(value, key, default):
        return value if value is not None else base.get(key, default)

    return RunOptions(
        scenario=base.get("scenario"),
        vehicle=pick(a.vehicle, "vehicle", "ibubble"),
        mission=pick(a.mission, "mission", "default_survey"),
        controller=a.controller,
        sim_time=pick(a.sim_time, "sim_time", 160.0),
        seed=pick(a.seed, "seed", 1),
        name=a.name or time.strftime("run_%Y%m%d_%H%M%S"),
        runs_dir=Path(a.runs_dir),
        record=a.record,
        params_files=[Path(p) for p in a.params_file],
        control_rate=pick(a.control_rate, "control_rate", 10.0),
        physics_rate=pick(a.physics_rate, "physics_rate", 100.0),
        initial_pose=list(pick(a.initial_pose, "initial_pose", [0.0, 0.0, 0.0, 0.0])),
        current=list(a.current),
        stall_timeout=a.stall_timeout,
        progress=not a.no_progress,
    )


def main(argv: list[str] | None = None) -> int:
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
    try:
        options = parse_args(argv)
        run = GraphRun(options)
    except GraphError as exc:
        print(f"bringup: {exc}", file=sys.stderr)
        return 2
    print(f"bringup: run '{options.name}' on ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} (loopback only); "
          f"output in {run.run_dir}", file=sys.stderr)
    summary = run.execute()
    print(json.dumps(summary, indent=2))
    return 0 if summary.get("ok") else 1


if __name__ == "__main__":
    raise SystemExit(main())
