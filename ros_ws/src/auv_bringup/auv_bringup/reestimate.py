#!/usr/bin/env python3
"""Tune the estimator on a recorded run: re-run the estimator on a bag with other parameters.

    python -m auv_bringup.reestimate runs/<name>/bag
    python -m auv_bringup.reestimate runs/<name>/bag --set gate_sigma=3 --set history_window=0
    python -m auv_bringup.reestimate runs/<name>/bag --set process_model=constant_velocity
    python -m auv_bringup.reestimate runs/<name>/bag --params-file my_ekf.yaml

The re-run is the estimator node itself (python -m auv_bringup.batch replay_node: the class that flew,
alone on an in-process bus) with the run's own parameters (params.yaml and params/*.yaml, as bringup
gave them), fed the recorded sensor samples and step manifests in the order the simulator sent
them; so with no changes it reproduces the live estimate bit for bit. The params file is ROS-style
(`estimator: ros__parameters: ekf.<key>: value`); --set takes the node's `ekf.*` parameter names
without the prefix (auv_estimation/parameters.py), checked against its parameter table. Prints the
live estimate's error and the re-run's error against the recorded ground truth.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from auv_common import topics
from auv_common.accuracy import estimate_errors
from auv_common.bag import positions_ned, read_messages
from auv_common.config import ConfigError
from auv_common.lockstep import decode_manifest
from auv_common.stamps import header_ns


def estimator_parameters(run_dir: Path) -> tuple[str, dict]:
    """(namespace, the estimator node's parameters) as bringup gave them (auv_bringup.batch.run_node_parameters)."""
    from auv_bringup.batch import run_node_parameters

    return run_node_parameters(run_dir, "estimator")


def ekf_changes(params_files: list[str], sets: list[str]) -> dict:
    """{'ekf.<key>': value} from ROS-style params files and KEY=VALUE items, checked against the node's table."""
    from auv_common.parameters import spec_table
    from auv_estimation.parameters import ESTIMATOR_PARAMETERS

    changes: dict = {}
    for path in params_files:
        doc = yaml.safe_load(Path(path).read_text()) or {}
        node = next((v for k, v in doc.items() if str(k).endswith("estimator") or k in ("/**", "/*")), {}) or {}
        changes.update({k: v for k, v in (node.get("ros__parameters") or {}).items() if k.startswith("ekf.")})
    for item in sets:
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE")
        changes[f"ekf.{key}"] = yaml.safe_load(value)
    specs = spec_table(ESTIMATOR_PARAMETERS)
    for name, value in changes.items():
        if name not in specs:
            raise ValueError(f"{name}: the estimator has no parameter '{name}'")
        problem = specs[name].check(value)
        if problem:
            raise ValueError(f"{name}: {problem}")
    return changes


def publication_order(messages: list[tuple[str, object]], namespace: str) -> list[tuple[str, object]]:
    """The recorded sensor samples and manifests as the simulator sent them: each step's listed samples,
    then its manifest. (The bag holds them by stamp; a delayed fix carries an old stamp, so by-stamp order
    would hand it to the wrong step.) Samples no manifest lists were not the simulator's: left out."""
    step_topic = topics.resolve(topics.SIM_STEP, namespace)
    sensor_topics = {key: topics.resolve(topics.SENSOR_TOPICS[key], namespace) for key in topics.SENSOR_KEYS}
    samples: dict[tuple[str, int], list] = {}
    manifests = []
    for topic, msg in messages:
        if topic == step_topic:
            manifests.append(msg)
        else:
            samples.setdefault((topic, header_ns(msg)), []).append(msg)
    out: list[tuple[str, object]] = []
    for manifest in manifests:
        try:
            listed = decode_manifest({kv.key: kv.value for kv in manifest.status[0].values}, topics.SENSOR_KEYS)
        except (ValueError, IndexError):
            listed = {}
        for key, stamps in listed.items():
            for t in stamps:
                out += [(sensor_topics[key], m) for m in samples.pop((sensor_topics[key], t), [])]
        out.append((step_topic, manifest))
    return out


def reestimate(bag: Path, namespace: str, values: dict) -> dict[int, object]:
    """{stamp: Odometry} the estimator node publishes with parameters `values` on the recorded inputs."""
    from nav_msgs.msg import Odometry

    from auv_bringup.batch import recorded_messages, replay_node

    inputs = [topics.resolve(topics.SENSOR_TOPICS[k], namespace) for k in topics.SENSOR_KEYS]
    inputs.append(topics.resolve(topics.SIM_STEP, namespace))
    estimate = topics.resolve(topics.ESTIMATE, namespace)
    messages = publication_order(recorded_messages(bag, inputs), namespace)
    out = replay_node("auv_estimation.estimator_node", f"/{namespace}", values, messages, {estimate: Odometry})
    return {header_ns(m): m for m in out[estimate]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="bag folder (runs/<name>/bag)")
    parser.add_argument("--vehicle", default=None, help="vehicle name or path (default: the run's)")
    parser.add_argument("--params-file", action="append", default=[], help="ROS params YAML with ekf.* keys")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="one EKF parameter")
    a = parser.parse_args(argv)
    try:
        namespace, values = estimator_parameters(a.bag.parent)
        values.update(ekf_changes(a.params_file, a.set))
        if a.vehicle is not None:
            from auv_common.vehicle import vehicle_file

            values["vehicle"] = str(vehicle_file(a.vehicle))
        estimate = reestimate(a.bag, namespace, values)
    except (ConfigError, FileNotFoundError, ValueError) as exc:
        print(f"reestimate: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    truth_topic, live_topic = (topics.resolve(t, namespace) for t in (topics.GROUND_TRUTH, topics.ESTIMATE))
    recorded = read_messages(a.bag, (truth_topic, live_topic))
    truth = positions_ned(recorded[truth_topic])
    live = estimate_errors(positions_ned(recorded[live_topic]), truth)
    again = estimate_errors(positions_ned(estimate.values()), truth)
    print(f"live estimate:  horizontal RMS {live['horizontal_rms']:.4f} m, depth RMS {live['depth_rms']:.4f} m "
          f"over {live['samples']} steps")
    print(f"re-estimate:    horizontal RMS {again['horizontal_rms']:.4f} m, depth RMS {again['depth_rms']:.4f} m "
          f"over {again['samples']} steps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
