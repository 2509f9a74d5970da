"""python -m auv_bringup.compare on a tiny comparison: 2 laws, 1 seed, 10 s of the default scenario."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from auv_bringup.compare import METRICS
from auv_bringup.compare import main as compare_main
from auv_common.bag import positions_ned, read_messages
from auv_common.vehicle import load_vehicle

pytestmark = pytest.mark.graph

SIM_TIME = 10.0


@pytest.fixture(scope="module")
def out(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("compare")
    assert compare_main(["--scenario", "default", "--laws", "pid,roc", "--seeds", "1", "--sim-time", str(SIM_TIME),
                         "--out", str(folder)]) == 0
    return folder


def test_table_rows_and_figures_are_written(out: Path) -> None:
    with (out / "comparison.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [(r["law"], r["seed"]) for r in rows] == [("pid", "1"), ("roc", "1")]
    markdown = (out / "comparison.md").read_text().splitlines()
    assert sum(line.startswith("| pid |") or line.startswith("| roc |") for line in markdown) == 2
    for key in METRICS:
        png = (out / f"{key}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 2000


def test_metrics_agree_with_the_bag_and_the_physics(out: Path) -> None:
    with (out / "comparison.csv").open() as f:
        rows = {r["law"]: r for r in csv.DictReader(f)}
    max_thrust = max(max(t.max_thrust, -t.min_thrust) for t in load_vehicle("ibubble").thrusters)
    for law, row in rows.items():
        bag = out / "runs" / f"{law}_seed1" / "bag"
        msgs = read_messages(bag, ["/auv/ground_truth/odometry", "/auv/guidance/reference"])
        truth, ref = positions_ned(msgs["/auv/ground_truth/odometry"]), positions_ned(msgs["/auv/guidance/reference"])
        errors = [np.linalg.norm(truth[s] - ref[s]) for s in sorted(set(truth) & set(ref))]
        assert float(row["rms_position_error"]) == pytest.approx(np.sqrt(np.mean(np.square(errors))), rel=1e-12)
        assert 0.0 < float(row["peak_thrust"]) <= max_thrust + 1e-9  # a thruster gives no more than its limit
        assert 0.0 < float(row["rms_thrust"]) <= float(row["peak_thrust"])
        assert 0.0 <= float(row["time_saturated"]) <= SIM_TIME + 0.1
        assert 0.0 <= float(row["settling_time"]) <= SIM_TIME or row["settling_time"] == "inf"
    assert rows["pid"]["rms_position_error"] != rows["roc"]["rms_position_error"]  # two different laws flew


def test_unknown_law_exits_2(tmp_path, capsys) -> None:
    assert compare_main(["--scenario", "default", "--laws", "pid,lqr", "--out", str(tmp_path)]) == 2
    assert "lqr" in capsys.readouterr().err
