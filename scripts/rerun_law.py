#!/usr/bin/env python3
"""Re-run a control law open-loop on a recorded run: same estimate and reference, another law or gains.

    .venv/bin/python scripts/rerun_law.py runs/<name>/bag                      # the law that flew
    .venv/bin/python scripts/rerun_law.py runs/<name>/bag --law roc --set roc.beta=0.2
    .venv/bin/python scripts/rerun_law.py runs/<name>/bag --csv wrench.csv

The law, its parameters, the vehicle, the control rate and any law_schedule are read from the
run's params.yaml (and params/*.yaml, in order), as bringup gave them to the controller node.
With nothing changed the re-run reproduces the recorded wrench bit for bit (same inputs, same
core, same step rule: auv_control.offline). `--law` replaces the law for the whole run (the
schedule is then ignored); `--set <law>.<key>=<value>` changes one parameter.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

from auv_common import frames
from auv_common.bag import read_messages
from auv_common.config import ConfigError
from auv_common.stamps import header_ns
from auv_common.vehicle import load_vehicle, vehicle_file


def controller_parameters(run_dir: Path) -> tuple[str, dict]:
    """(namespace, the controller node's parameters) from params.yaml and params/*.yaml, in order."""
    files = [run_dir / "params.yaml", *sorted((run_dir / "params").glob("*.yaml"))]
    values: dict = {}
    namespace = None
    for path in files:
        if not path.is_file():
            continue
        for key, node in (yaml.safe_load(path.read_text()) or {}).items():
            if key.endswith("/controller"):
                namespace = namespace or key.removesuffix("/controller").strip("/")
                values.update((node or {}).get("ros__parameters", {}))
    if not values:
        raise FileNotFoundError(f"{run_dir / 'params.yaml'}: no controller parameters (not a bringup run folder?)")
    return namespace or "auv", values


def law_params(values: dict, laws: list[str]) -> dict[str, dict]:
    """{law: {key: value}} from flat `<law>.<key>` parameters."""
    return {law: {k.removeprefix(f"{law}."): v for k, v in values.items() if k.startswith(f"{law}.")}
            for law in laws}


def steps_from_bag(bag: Path, namespace: str):
    """The controller's inputs per recorded wrench stamp (the last finite message of each stamp)."""
    from auv_common.finite import non_finite_problem
    from auv_common.ros.conversions import odometry_to_nav_state, odometry_to_reference
    from auv_control.offline import Step

    topics = {k: f"/{namespace}/{t}" for k, t in (("odom", "odometry/filtered"), ("ref", "guidance/reference"),
                                                  ("wrench", "control/wrench"))}
    msgs = read_messages(bag, topics.values())

    def by_stamp(name: str) -> dict:
        out = {}
        for m in msgs[topics[name]]:
            if name == "wrench" or not non_finite_problem(m):
                out[header_ns(m)] = m
        return out

    odom, ref, wrench = by_stamp("odom"), by_stamp("ref"), by_stamp("wrench")
    steps = [Step(t, odometry_to_nav_state(odom[t]) if t in odom else None,
                  odometry_to_reference(ref[t]) if t in ref else None) for t in sorted(wrench)]
    recorded = {t: np.array([m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                             m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]) for t, m in wrench.items()}
    return steps, recorded


def main(argv: list[str] | None = None) -> int:
    from auv_control.laws import CONTROL_LAWS
    from auv_control.offline import rerun_law
    from auv_control.parameters import parse_law_schedule

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="bag folder (runs/<name>/bag)")
    parser.add_argument("--law", default=None, help=f"law to run instead of the recorded one: {sorted(CONTROL_LAWS)}")
    parser.add_argument("--set", action="append", default=[], metavar="LAW.KEY=VALUE", help="one law parameter")
    parser.add_argument("--csv", type=Path, default=None, help="write t, recorded and re-run wrench (FLU) here")
    a = parser.parse_args(argv)
    try:
        namespace, values = controller_parameters(a.bag.parent)
        for item in a.set:
            key, sep, value = item.partition("=")
            if not sep:
                raise ValueError(f"--set {item!r}: expected LAW.KEY=VALUE")
            values[key] = yaml.safe_load(value)
        law = a.law or values.get("controller", "pid")
        if law not in CONTROL_LAWS:
            raise ValueError(f"--law: unknown control law {law!r}, known: {sorted(CONTROL_LAWS)}")
        schedule = [] if a.law else parse_law_schedule(values.get("law_schedule", []))
        vehicle = load_vehicle(vehicle_file(values.get("vehicle", "ibubble")))
        steps, recorded = steps_from_bag(a.bag, namespace)
        rerun = rerun_law(steps, law, law_params(values, list(CONTROL_LAWS)), vehicle,
                          float(values.get("control_rate", 10.0)), schedule)
    except (ConfigError, FileNotFoundError, ValueError) as exc:
        print(f"rerun_law: {exc}", file=sys.stderr)
        return 2
    flu = {t: frames.wrench_frd_to_flu(tau) for t, tau in rerun}
    diffs = np.array([np.abs(flu[t] - recorded[t]) for t, _ in rerun])
    identical = sum(bool(np.array_equal(flu[t], recorded[t])) for t, _ in rerun)
    what = law + ("" if not schedule else " + law_schedule " + ", ".join(values.get("law_schedule", [])))
    print(f"re-ran {what} on {len(rerun)} steps: {identical} wrenches identical to the recorded ones bit for bit; "
          f"largest difference per DOF (FLU) {np.round(diffs.max(axis=0), 6).tolist() if len(diffs) else []}")
    if a.csv is not None:
        with a.csv.open("w") as out:
            out.write("t," + ",".join(f"rec_{k},new_{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")) + "\n")
            for t, _ in rerun:
                row = [v for pair in zip(recorded[t], flu[t], strict=True) for v in pair]
                out.write(f"{t / 1e9:.9f}," + ",".join(repr(float(v)) for v in row) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
