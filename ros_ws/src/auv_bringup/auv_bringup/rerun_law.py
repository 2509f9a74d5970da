#!/usr/bin/env python3
"""Re-run a control law open-loop on a recorded run: same estimate and reference, another law or gains.

    python -m auv_bringup.rerun_law runs/<name>/bag                      # the law that flew
    python -m auv_bringup.rerun_law runs/<name>/bag --law roc --set roc.beta=0.2
    python -m auv_bringup.rerun_law runs/<name>/bag --csv wrench.csv

The law, its parameters, the vehicle, the control rate and any law_schedule are read from the
run's params.yaml (and params/*.yaml, in order), as bringup gave them to the controller node.
The re-run is the controller node itself (python -m auv_bringup.batch replay_node: the class that flew,
alone on an in-process bus, fed the recorded estimate, reference and active leg), so with nothing changed it
reproduces the recorded wrench bit for bit. `--law` replaces the law for the whole run (the
schedule is then ignored); `--set <name>=<value>` changes one of the controller's parameters
(checked against its parameter table).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

from auv_common.bag import read_messages
from auv_common.config import ConfigError
from auv_common.stamps import header_ns


def controller_parameters(run_dir: Path) -> tuple[str, dict]:
    """(namespace, the controller node's parameters) as bringup gave them (auv_bringup.batch.run_node_parameters)."""
    from auv_bringup.batch import run_node_parameters

    return run_node_parameters(run_dir, "controller")


def law_params(values: dict, laws: list[str]) -> dict[str, dict]:
    """{law: {key: value}} from flat `<law>.<key>` parameters."""
    return {law: {k.removeprefix(f"{law}."): v for k, v in values.items() if k.startswith(f"{law}.")}
            for law in laws}


def rerun(bag: Path, namespace: str, values: dict) -> dict[int, np.ndarray]:
    """{stamp: wrench FLU} the controller node publishes with parameters `values` on the recorded
    estimate and reference, and current when it joined one (auv_bringup.batch.replay_node: the node that
    flew, on a bus of its own)."""
    from geometry_msgs.msg import WrenchStamped

    from auv_bringup.batch import recorded_messages, replay_node
    from auv_common import topics, wire

    inputs = [topics.resolve(t, namespace) for t in (topics.ESTIMATE, topics.REFERENCE, topics.LEG)]
    if values.get("current_input"):  # the controller joined the estimator's current too (recorded)
        inputs.append(topics.resolve(topics.CURRENT, namespace))
    wrench = topics.resolve(topics.WRENCH, namespace)
    messages = recorded_messages(bag, inputs)
    if not any(topic == inputs[2] for topic, _m in messages):
        raise ValueError(f"{bag}: no {inputs[2]} recorded (a bag from before wire version {wire.WIRE_VERSION}, "
                         "whose reference carried the leg): the controller cannot be re-run on it")
    out = replay_node("auv_control.controller_node", f"/{namespace}", values, messages, {wrench: WrenchStamped})
    return {header_ns(m): _wrench(m) for m in out[wrench]}


def _wrench(m) -> np.ndarray:  # noqa: ANN001 - a WrenchStamped (rclpy or rosbags)
    return np.array([m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                     m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z])


def check_changes(changes: dict) -> None:
    """Every --set against the controller's parameter table (name, type, range): ValueError naming it."""
    from auv_common.parameters import spec_table
    from auv_control.parameters import CONTROLLER_PARAMETERS

    specs = spec_table(CONTROLLER_PARAMETERS)
    for key, value in changes.items():
        spec = specs.get(key)
        if spec is None:
            raise ValueError(f"--set {key}: the controller has no parameter '{key}'")
        problem = spec.check(value)
        if problem:
            raise ValueError(f"--set {key}: {problem}")


def main(argv: list[str] | None = None) -> int:
    from auv_control.laws import CONTROL_LAWS

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="bag folder (runs/<name>/bag)")
    parser.add_argument("--law", default=None, help=f"law to run instead of the recorded one: {sorted(CONTROL_LAWS)}")
    parser.add_argument("--set", action="append", default=[], metavar="LAW.KEY=VALUE", help="one law parameter")
    parser.add_argument("--csv", type=Path, default=None, help="write t, recorded and re-run wrench (FLU) here")
    a = parser.parse_args(argv)
    try:
        namespace, values = controller_parameters(a.bag.parent)
        changes = {}
        for item in a.set:
            key, sep, value = item.partition("=")
            if not sep:
                raise ValueError(f"--set {item!r}: expected LAW.KEY=VALUE")
            changes[key] = yaml.safe_load(value)
        check_changes(changes)
        values.update(changes)
        if a.law is not None:
            if a.law not in CONTROL_LAWS:
                raise ValueError(f"--law: unknown control law {a.law!r}, known: {sorted(CONTROL_LAWS)}")
            values["controller"], values["law_schedule"] = a.law, []  # the whole run on that law
        law = values.get("controller", "pid")
        schedule = values.get("law_schedule", [])
        recorded = {header_ns(m): _wrench(m)
                    for m in read_messages(a.bag, [f"/{namespace}/control/wrench"])[f"/{namespace}/control/wrench"]}
        flu = rerun(a.bag, namespace, values)
    except (ConfigError, FileNotFoundError, ValueError) as exc:
        print(f"rerun_law: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    stamps = sorted(t for t in flu if t in recorded)
    diffs = np.array([np.abs(flu[t] - recorded[t]) for t in stamps])
    identical = sum(bool(np.array_equal(flu[t], recorded[t])) for t in stamps)
    what = law + ("" if not schedule else " + law_schedule " + ", ".join(schedule))
    print(f"re-ran {what} on {len(stamps)} steps: {identical} wrenches identical to the recorded ones bit for bit; "
          f"largest difference per DOF (FLU) {np.round(diffs.max(axis=0), 6).tolist() if len(diffs) else []}")
    if a.csv is not None:
        with a.csv.open("w") as out:
            out.write("t," + ",".join(f"rec_{k},new_{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")) + "\n")
            for t in stamps:
                row = [v for pair in zip(recorded[t], flu[t], strict=True) for v in pair]
                out.write(f"{t / 1e9:.9f}," + ",".join(repr(float(v)) for v in row) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
