"""The report's actuation figures follow the vehicle description's kind of actuators, and each one equals
an independent computation from the bag.

Two short batch runs: the SDV (fins and a propeller: rudder/plane/propeller figures, no thrust or wrench
figures) and the iBubble (thrusters: saturation, wrench errors, mean thrust, no fin figures). Every figure
is recomputed here from the raw messages (rosbags Reader, the vehicle YAML read as plain data), not
through the report's code. A renamed copy of the SDV file gets the same figures: the choice is the
description's actuation, not the vehicle's name. The terminal table shows shares in % and a unit on every
dimensional figure.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from bag_figures import rms, stamp_ns, thruster_figures
from conftest import REPO
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_bringup.graph import GraphRun, RunOptions, ros_environment
from auv_bringup.report.labels import label
from auv_bringup.report.table import summary_table

pytestmark = pytest.mark.graph

SDV_FILE = REPO / "ros_ws/src/auv_common/config/vehicles/sdv.yaml"
FINS = ("rudder", "stern_planes", "bow_planes")
THRUSTER_KEYS = {"saturation_fraction", "wrench_force_error_rms", "wrench_torque_error_rms", "mean_abs_thrust"}
FIN_SUFFIXES = ("_deflection_rms_deg", "_reversals_per_min", "_at_stops_fraction")
PROPELLER_SUFFIXES = ("_rpm_mean", "_rpm_rms")


def _run(runs: Path, name: str, **options) -> tuple[dict, Path]:
    summary = GraphRun(RunOptions(name=name, runs_dir=runs, progress=False, report=True, engine="batch",
                                  **options)).execute()
    assert summary["error"] is None, summary["error"]
    return summary, runs / name


@pytest.fixture(scope="module")
def sdv(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("sdv_report"), "sdv", scenario="sdv_lane_change", sim_time=30.0)


@pytest.fixture(scope="module")
def ibubble(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("ibubble_report"), "ibubble", sim_time=15.0)


def _raw(bag: Path, wanted: tuple[str, ...]) -> dict[str, list]:
    store = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, list] = {t: [] for t in wanted}
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic in wanted]
        for conn, _t, data in reader.messages(connections=connections):
            out[conn.topic].append(store.deserialize_cdr(data, conn.msgtype))
    return out


def _crossings(values: np.ndarray, band: float) -> int:
    """Sign changes of the signal outside ±band (samples inside it dropped), counted on the kept sides."""
    sides = np.sign(values[np.abs(values) >= band])
    return int(np.count_nonzero(np.diff(sides)))


def _expected_sdv(bag: Path) -> dict:
    """Fin and propeller figures from the wire: fin angle in JointState.position (rad), shaft speed in
    .velocity (rad/s); limits from the vehicle file's `actuators` block (rad and rpm)."""
    raw = _raw(bag, ("/auv/actuators/state", "/auv/actuators/command"))
    limits = {k: v["limit"] for k, v in yaml.safe_load(SDV_FILE.read_text())["actuators"].items()}
    state, command = raw["/auv/actuators/state"], raw["/auv/actuators/command"]
    minutes = (stamp_ns(state[-1]) - stamp_ns(state[0])) / 60e9
    out = {}
    for fin in FINS:
        angle = np.array([m.position[list(m.name).index(fin)] for m in state])
        asked = np.array([m.position[list(m.name).index(fin)] for m in command])
        out[f"{fin}_deflection_rms_deg"] = math.degrees(rms(angle))
        out[f"{fin}_reversals_per_min"] = _crossings(angle, 0.01 * limits[fin]) / minutes
        out[f"{fin}_at_stops_fraction"] = float(np.mean(np.abs(asked) >= limits[fin] * (1 - 1e-9)))
    rpm = np.array([m.velocity[list(m.name).index("propeller")] * 60.0 / (2.0 * math.pi) for m in state])
    out["propeller_rpm_mean"] = float(np.mean(rpm))
    out["propeller_rpm_rms"] = rms(rpm)
    return out


def _expected_thrusters(bag: Path) -> dict:
    topics = ("/auv/actuators/saturation", "/auv/actuators/state", "/auv/control/wrench",
              "/auv/control/wrench_achieved")
    raw = _raw(bag, topics)
    return thruster_figures(*(raw[t] for t in topics))


def _per_actuator(metrics: dict) -> set[str]:
    return {k for k in metrics if k.endswith(FIN_SUFFIXES + PROPELLER_SUFFIXES)}


def test_sdv_gets_fin_and_propeller_figures_equal_to_the_bag(sdv):
    summary, run_dir = sdv
    metrics = json.loads((run_dir / "metrics.json").read_text())
    expected = _expected_sdv(run_dir / "bag")
    assert _per_actuator(metrics) == set(expected)
    for key, value in expected.items():
        assert metrics[key] == pytest.approx(value, abs=1e-4), key  # the report rounds to 4 decimals
        assert summary[key] == metrics[key], key
    assert not THRUSTER_KEYS & set(metrics), "thrust / wrench figures on a fin-and-propeller vehicle"
    # the run is the case the figures are about: the lane change works the rudder one way and back (since the
    # DEC observer is fed the servo's rudder it no longer limit-cycles to the stops: the share at the stops is 0)
    assert metrics["rudder_deflection_rms_deg"] > 2.0 and metrics["rudder_reversals_per_min"] >= 2.0
    assert 0.0 <= metrics["rudder_at_stops_fraction"] < 0.1
    assert 400.0 < metrics["propeller_rpm_mean"] <= 500.0  # near the 500 rpm limit of the vehicle file
    page = (run_dir / "report.html").read_text()
    assert '<figure id="fins_propeller">' in page
    assert '<figure id="thrusters">' not in page and '<figure id="wrench">' not in page


def test_the_choice_follows_the_description_not_the_vehicle_name(sdv, tmp_path):
    _summary, run_dir = sdv
    data = yaml.safe_load(SDV_FILE.read_text())
    data["name"] = "unnamed_fin_vehicle"
    renamed = tmp_path / "unnamed_fin_vehicle.yaml"
    renamed.write_text(yaml.safe_dump(data, sort_keys=False))
    result = subprocess.run([sys.executable, "-m", "auv_bringup.report_cli", str(run_dir / "bag"), "--vehicle",
                             str(renamed), "--out", str(tmp_path / "again"), "--json"], env=ros_environment(),
                            capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, result.stderr
    again = json.loads(result.stdout)
    first = json.loads((run_dir / "metrics.json").read_text())
    assert _per_actuator(again) == _per_actuator(first)
    assert all(again[k] == first[k] for k in _per_actuator(first))


def test_ibubble_keeps_its_thruster_figures_equal_to_the_bag(ibubble):
    summary, run_dir = ibubble
    metrics = json.loads((run_dir / "metrics.json").read_text())
    for key, value in _expected_thrusters(run_dir / "bag").items():
        assert metrics[key] == pytest.approx(value, abs=1e-4), key
        assert summary[key] == metrics[key], key
    assert not _per_actuator(metrics), "fin / propeller figures on a thruster vehicle"
    page = (run_dir / "report.html").read_text()
    assert '<figure id="thrusters">' in page and '<figure id="fins_propeller">' not in page


COUNTS = {"seed", "legs", "events_not_listed"}  # whole numbers without a unit


def test_terminal_table_shows_shares_in_percent_and_units_on_every_figure(sdv, ibubble):
    for summary, run_dir in (sdv, ibubble):
        table = summary_table(summary)
        metrics = json.loads((run_dir / "metrics.json").read_text())
        for key, value in metrics.items():
            if isinstance(value, bool) or not isinstance(value, int | float) or key in COUNTS:
                continue
            named = label(key)
            assert named is not None and (named.unit or named.share), f"{key}: no unit and not a share"
            shown = f"{100 * value:.4g} %" if named.share else None
            if key in summary and shown:
                assert re.search(rf"^{re.escape(named.text)}\s+{re.escape(shown)}$", table, re.M), key
    sdv_table = summary_table(sdv[0])
    assert re.search(r"^rudder steps commanded to the stops\s+[\d.]+ %$", sdv_table, re.M)
    assert re.search(r"^propeller mean shaft speed\s+[\d.]+ rpm$", sdv_table, re.M)
    assert re.search(r"^rudder deflection RMS\s+[\d.]+ deg$", sdv_table, re.M)
    assert "thrust" not in sdv_table and "wrench" not in sdv_table
    assert re.search(r"^steps with a thruster saturated\s+[\d.]+ %$", summary_table(ibubble[0]), re.M)
