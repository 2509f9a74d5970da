#!/usr/bin/env python3
"""Write the run report of any recorded bag: report.html (self-contained, opens offline) and metrics.json.

    python -m auv_bringup.report_cli runs/<name>/bag                 # into runs/<name>/
    python -m auv_bringup.report_cli BAG --mission M.yaml --vehicle V.yaml --out DIR  # a bag without its run folder
    python -m auv_bringup.report_cli BAG --json                      # metrics as JSON on stdout

The mission and the vehicle default to the run folder's config/mission.yaml and config/vehicle.yaml
(config/<namespace>/ for a fleet run); the vehicle's kind of actuators picks the actuation figures.
Exit status: 0 written, 2 bad input (one line naming the bag, mission or option).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # noqa: ANN201 - argparse's signature
        print(f"report: {message}", file=sys.stderr)
        raise SystemExit(2)


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="bag folder (runs/<name>/bag)")
    parser.add_argument("--mission", default=None,
                        help="mission name (auv list missions) or YAML path (default: the run's config/)")
    parser.add_argument("--vehicle", default=None,
                        help="vehicle name or YAML path: what moves it picks the actuation figures "
                             "(default: the run's config/)")
    parser.add_argument("--namespace", default=None, help="vehicle namespace (default: the bag's only one)")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: the bag's parent)")
    parser.add_argument("--json", action="store_true", help="print the metrics as JSON instead of a table")
    a = parser.parse_args(argv)

    from auv_bringup.report import REPORT_FILE, write_report
    from auv_bringup.report.table import summary_table
    from auv_bringup.run_report import bag_namespaces, run_config_file
    from auv_common.config import ConfigError
    from auv_common.vehicle import load_vehicle, vehicle_file
    from auv_guidance.mission import load_mission, mission_file

    if not (a.bag / "metadata.yaml").is_file():
        parser.error(f"{a.bag}: not a rosbag2 folder (no metadata.yaml)")
    namespaces = bag_namespaces(a.bag)
    if a.namespace is None and len(namespaces) != 1:
        parser.error(f"--namespace: the bag holds vehicles {namespaces}; name one")
    namespace = a.namespace.strip("/") if a.namespace else namespaces[0]
    if namespace not in namespaces:
        parser.error(f"--namespace: '{namespace}' not in the bag (it holds {namespaces})")
    fleet = len(namespaces) > 1
    try:
        mission = load_mission(mission_file(a.mission) if a.mission
                               else run_config_file(a.bag, namespace, "mission.yaml", fleet))
    except (ConfigError, FileNotFoundError) as exc:
        parser.error(f"--mission: {' '.join(str(exc).split())}")
    try:
        vehicle = load_vehicle(vehicle_file(a.vehicle) if a.vehicle
                               else run_config_file(a.bag, namespace, "vehicle.yaml", fleet))
    except (ConfigError, FileNotFoundError) as exc:
        parser.error(f"--vehicle: {' '.join(str(exc).split())}")
    out = a.out or a.bag.resolve().parent
    metrics = write_report(a.bag, out, mission, namespace=namespace, vehicle=vehicle)
    if a.json:
        print(json.dumps(metrics, indent=2))
    else:
        print(summary_table({**metrics, "report": str(out / REPORT_FILE)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
