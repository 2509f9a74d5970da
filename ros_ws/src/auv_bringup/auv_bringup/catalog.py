"""What ships: the packaged scenarios, vehicles, missions, fleets, campaigns and the control laws, one line each.

One source for `auv list …` and the README's table (a test keeps them equal). A file's line is its
`description` field, else the first comment line under the schema marker.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

KINDS = ("scenarios", "vehicles", "missions", "fleets", "laws", "campaigns")
# Scenarios and missions that exist to fly one seed result each (auv_bringup.reproduce): listed by
# `auv list`, summarised as one row in the README.
REPRODUCTION_PREFIX = "repro_"


@dataclass(frozen=True)
class Entry:
    name: str
    description: str
    path: Path | None = None  # the packaged file (None for a law: it is code)


def _first_comment(text: str) -> str:
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped.startswith("#"):
            break
        body = stripped.lstrip("#").strip()
        if body and not body.startswith("yaml-language-server"):
            return body
    return ""


def _file_entries(folder: Path) -> list[Entry]:
    import yaml

    entries = []
    for path in sorted(folder.glob("*.yaml")):
        text = path.read_text()
        data = yaml.safe_load(text)
        described = data.get("description") if isinstance(data, dict) else None
        entries.append(Entry(path.stem, str(described or _first_comment(text)).strip(), path))
    return entries


def _scenario_dir() -> Path:
    from auv_dynamics.scenario import SCENARIO_DIR

    return SCENARIO_DIR


def _vehicle_dir() -> Path:
    from auv_common.vehicle import VEHICLE_DIR

    return VEHICLE_DIR


def _mission_dir() -> Path:
    from auv_guidance.mission import MISSIONS_DIR

    return MISSIONS_DIR


def _fleet_dir() -> Path:
    from auv_bringup.fleet import FLEET_DIR

    return FLEET_DIR


def _campaign_dir() -> Path:
    from auv_bringup.campaign_file import CAMPAIGN_DIR

    return CAMPAIGN_DIR


def _laws() -> list[Entry]:
    from auv_control.laws import CONTROL_LAWS

    return [Entry(name, cls.summary) for name, cls in sorted(CONTROL_LAWS.items())]


_FOLDERS: dict[str, Callable[[], Path]] = {"scenarios": _scenario_dir, "vehicles": _vehicle_dir,
                                           "missions": _mission_dir, "fleets": _fleet_dir,
                                           "campaigns": _campaign_dir}


def entries(kind: str, reproduction: bool = True) -> list[Entry]:
    """The shipped entries of one kind, sorted by name (without the repro_* ones unless `reproduction`);
    ValueError for an unknown kind."""
    if kind == "laws":
        return _laws()
    if kind not in _FOLDERS:
        raise ValueError(f"unknown kind '{kind}', known: {', '.join(KINDS)}")
    found = _file_entries(_FOLDERS[kind]())
    return found if reproduction else [e for e in found if not is_reproduction(e)]


def is_reproduction(entry: Entry) -> bool:
    """A scenario or mission that flies one seed result for `auv reproduce`."""
    return entry.name.startswith(REPRODUCTION_PREFIX)
