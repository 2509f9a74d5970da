#!/usr/bin/env python3
"""Write the JSON Schemas of the description files to schemas/ (or check they are current).

    .venv/bin/python scripts/export_schemas.py           # rewrite schemas/*.schema.json
    .venv/bin/python scripts/export_schemas.py --check   # exit 1 if a shipped schema is stale

The schemas are generated from the pydantic models the loaders validate with (auv_common.schema),
so an editor that knows them (README, "Editor support") flags a typo'd key, a wrong type or an
out-of-range number while the file is typed. The physical checks that span fields (positive
definite inertia, a stable motor, way-points that do not repeat, ...) are only in the loaders.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from auv_bringup.campaign_file import CampaignModel
from auv_bringup.fleet import FleetModel
from auv_bringup.generated_files import write_or_check
from auv_common.nps_auv2_params import NpsAuv2Model
from auv_common.schema import json_schema
from auv_common.vehicle import VehicleModel
from auv_dynamics.scenario import ScenarioModel
from auv_guidance.mission import MissionModel

SCHEMA_DIR = Path(__file__).resolve().parents[1] / "schemas"
MODELS = {
    "vehicle": (VehicleModel, "AUV vehicle description (model: fossen)"),
    "nps_auv2_vehicle": (NpsAuv2Model, "AUV vehicle description (model: nps_auv2)"),
    "mission": (MissionModel, "AUV mission (map frame way-points)"),
    "scenario": (ScenarioModel, "AUV simulation scenario"),
    "fleet": (FleetModel, "AUV fleet: several vehicles in one graph"),
    "campaign": (CampaignModel, "AUV Monte-Carlo campaign: scenarios x laws x seeds x perturbations"),
}


def schemas() -> dict[str, str]:
    """File name -> text of every schema, as shipped."""
    out: dict[str, str] = {}
    for kind, (model, title) in MODELS.items():
        schema: dict[str, Any] = json_schema(model, title)
        out[f"{kind}.schema.json"] = json.dumps(schema, indent=2, ensure_ascii=False) + "\n"
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with schemas/ instead of writing")
    args = parser.parse_args(argv)
    files = {SCHEMA_DIR / name: text for name, text in schemas().items()}
    return write_or_check(files, args.check, SCHEMA_DIR.parent, "scripts/export_schemas.py")


if __name__ == "__main__":
    sys.exit(main())
