#!/usr/bin/env python3
"""Tune the estimator on a recorded run: re-run the EKF core on a bag with other parameters.

    .venv/bin/python scripts/reestimate.py runs/<name>/bag
    .venv/bin/python scripts/reestimate.py runs/<name>/bag --set gate_sigma=3 --set history_window=0
    .venv/bin/python scripts/reestimate.py runs/<name>/bag --set process_model=constant_velocity
    .venv/bin/python scripts/reestimate.py runs/<name>/bag --params-file my_ekf.yaml

The params file is ROS-style (`estimator: ros__parameters: ekf.<key>: value`); --set takes the same
names as the node's `ekf.*` parameters, without the prefix (auv_estimation/parameters.py). Prints the live
estimate's error and the re-run's error against the recorded ground truth. With no changes the
re-run reproduces the live estimate exactly (same samples, same order, same core).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from auv_common.accuracy import estimate_errors
from auv_common.config import ConfigError
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_estimation.offline import (
    errors_against_truth,
    recorded_estimate_positions,
    reestimate,
    truth_positions,
)


def _ekf_params(args) -> dict:
    params: dict = {}
    for path in args.params_file:
        doc = yaml.safe_load(Path(path).read_text()) or {}
        node = doc.get("estimator", doc.get("/**", {})).get("ros__parameters", {})
        params.update({k[len("ekf."):]: v for k, v in node.items() if k.startswith("ekf.")})
        params.update(node.get("ekf", {}) if isinstance(node.get("ekf"), dict) else {})
    for item in args.set:
        key, _, value = item.partition("=")
        params[key] = yaml.safe_load(value)
    return params


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="bag folder (runs/<name>/bag)")
    parser.add_argument("--vehicle", default=None, help="vehicle name or path (default: the run's params.yaml)")
    parser.add_argument("--params-file", action="append", default=[], help="ROS params YAML with ekf.* keys")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="one EKF parameter")
    parser.add_argument("--namespace", default=None, help="the graph's namespace (default: the run's params.yaml, "
                        "else auv)")
    a = parser.parse_args(argv)
    vehicle_name, namespace = a.vehicle, a.namespace
    run_params = a.bag.parent / "params.yaml"
    if run_params.is_file():
        # bringup keys the estimator's parameters by its full name, /<namespace>/estimator
        key, values = next((k, v) for k, v in yaml.safe_load(run_params.read_text()).items()
                           if k.endswith("/estimator"))
        vehicle_name = vehicle_name or values["ros__parameters"]["vehicle"]
        namespace = namespace or key.removesuffix("/estimator").strip("/")
    namespace = namespace or "auv"
    try:
        vehicle = load_vehicle(vehicle_file(vehicle_name or "ibubble"))
        estimate = reestimate(a.bag, vehicle, _ekf_params(a), namespace=namespace)
    except (ConfigError, FileNotFoundError) as exc:
        print(f"reestimate: {exc}", file=sys.stderr)
        return 2
    truth = truth_positions(a.bag, namespace)
    live = estimate_errors(recorded_estimate_positions(a.bag, namespace), truth)
    print(f"live estimate:  horizontal RMS {live['horizontal_rms']:.4f} m, depth RMS {live['depth_rms']:.4f} m "
          f"over {live['samples']} steps")
    err = errors_against_truth(estimate, truth)
    print(f"re-estimate:    horizontal RMS {err['horizontal_rms']:.4f} m, depth RMS {err['depth_rms']:.4f} m "
          f"over {err['samples']} steps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
