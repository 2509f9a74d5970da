"""`auv reproduce` through the graph: the CI subset of the seeds' results (seed 1), figures checked from the bags.

F2 (the plain law's steady offset and drift, two 250 s flights) and the 5° leading-track turn of F6 fly
on the batch engine in one command; F8 (ROC, 10 s at 100 Hz) flies on the five-process graph and on the
batch engine. Each test recomputes a figure of the printed table from the bag with its own arithmetic
(ground truth, the planner's status, the run's mission copy), checks that the exit code is 1 exactly
when a row is FAIL, and that the two engines print the same rows. Bad usage exits 2 with one line.
The full table (every case) is `auv reproduce`; its figures are measured, not asserted, here.
"""

from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_bringup.graph import ros_environment
from auv_bringup.reproduce.table import parse_markdown
from auv_common.bag import positions_ned, read_messages
from auv_common.stamps import header_ns

pytestmark = pytest.mark.graph

REPO = Path(__file__).resolve().parent.parent
AUV = REPO / ".venv" / "bin" / "auv"
L = 17.4 * 0.3048


def reproduce(*args: str, timeout: float = 1700.0) -> subprocess.CompletedProcess:
    env = ros_environment()
    env.setdefault("ROS_DOMAIN_ID", os.environ.get("ROS_DOMAIN_ID", "0"))
    return subprocess.run([str(AUV), "reproduce", "--no-progress", *args], env=env, capture_output=True, text=True,
                          timeout=timeout)


def rows_of(result: subprocess.CompletedProcess) -> list[dict[str, str]]:
    rows = parse_markdown(result.stdout)
    assert rows, result.stdout + result.stderr[-2000:]
    return rows


def first_number(text: str) -> float:
    return float(text.split()[0])


def truth_and_status(run: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Stamps (s), true NED positions, the planner's leg and state at each ground-truth stamp, from the bag."""
    msgs = read_messages(run / "bag", ["/auv/ground_truth/odometry", "/auv/mission/status"])
    truth = positions_ned(msgs["/auv/ground_truth/odometry"])
    status = {}
    for m in msgs["/auv/mission/status"]:
        values = {kv.key: kv.value for kv in m.status[0].values}
        status[header_ns(m)] = (int(values["leg"]) if "leg" in values else -1, m.status[0].message)
    stamps = sorted(truth)
    leg = np.array([status.get(s, (-1, ""))[0] for s in stamps])
    state = [status.get(s, (-1, ""))[1] for s in stamps]
    return np.array(stamps) / 1e9, np.array([truth[s] for s in stamps]), leg, state


def planner_start(run: Path) -> np.ndarray:
    """(north, east) where the planner began leg 0: its first two-pose guidance/leg (map ENU), not the truth."""
    msgs = sorted(read_messages(run / "bag", ["/auv/guidance/leg"])["/auv/guidance/leg"], key=header_ns)
    first = next(m for m in msgs if len(m.poses) == 2).poses[0].pose.position
    return np.array([first.y, first.x])


def mission_points(run: Path) -> list[np.ndarray]:
    mission = yaml.safe_load((run / "config" / "mission.yaml").read_text())
    return [np.array([w["y"], w["x"]]) for w in mission["waypoints"]]  # map ENU -> NED (north, east)


@pytest.fixture(scope="module")
def batch_run(tmp_path_factory) -> tuple[subprocess.CompletedProcess, Path]:
    out = tmp_path_factory.mktemp("reproduce")
    return reproduce("F2", "F6:t5", "--out", str(out)), out


def test_exit_code_is_one_exactly_when_a_row_fails(batch_run) -> None:
    result, out = batch_run
    rows = rows_of(result)
    assert [r["case"] for r in rows] == ["F2", "F2", "F6", "F6"], result.stdout
    assert all(r["result"] in ("pass", "FAIL") for r in rows)
    failed = any(r["result"] == "FAIL" for r in rows)
    assert result.returncode == (1 if failed else 0), result.stderr[-2000:]
    assert all(r["why"] for r in rows if r["result"] == "FAIL")  # a miss names its cause
    page = (out / "index.html").read_text()
    assert page.count("<img") >= 2 and "F2" in page and "0.6291" in page
    assert (out / "reproduce.md").read_text().count("| F2 |") == 2
    print("\n" + result.stdout)


def test_f2_steady_offset_is_computed_from_the_bag(batch_run) -> None:
    """The printed y_s is the mean true cross-track (L) of the last 50 s on the planner's leg, recomputed here."""
    result, out = batch_run
    row = next(r for r in rows_of(result) if r["figure"].startswith("plain k_n = 2"))
    run = out / "runs" / "f2_kn2_seed1"
    t, p, leg, state = truth_and_status(run)
    active = (leg == 0) & np.array([s == "active" for s in state])
    start = planner_start(run)
    end = mission_points(run)[0]
    chi = math.atan2(end[1] - start[1], end[0] - start[0])
    e = (p[active, :2] - start) @ np.array([-math.sin(chi), math.cos(chi)])
    late = t[active] >= t[active][-1] - 50.0
    y = abs(float(np.mean(e[late]))) / L
    assert first_number(row["measured"]) == pytest.approx(y, abs=1e-4)
    assert (row["result"] == "pass") == (abs(y - 0.6291) <= 0.05 * 0.6291)


def test_f6_switch_distance_is_computed_from_the_bag(batch_run) -> None:
    """The printed switch distance is the along-track distance to the corner at the first step on leg 1."""
    result, out = batch_run
    row = next(r for r in rows_of(result) if "switch distance" in r["figure"])
    run = out / "runs" / "f6_t5_seed1"
    _t, p, leg, _state = truth_and_status(run)
    start = planner_start(run)
    corner = mission_points(run)[0]
    i = np.flatnonzero(leg >= 1)[0]
    direction = (corner - start) / np.linalg.norm(corner - start)
    to_go = float((corner - p[i, :2]) @ direction) / L
    assert first_number(row["measured"]) == pytest.approx(to_go, abs=0.01)
    assert (row["result"] == "pass") == (abs(to_go - 2.62) <= 0.262)


def test_the_five_process_graph_prints_the_batch_engine_rows(tmp_path: Path) -> None:
    """F8 on --engine processes and on batch: the same bag, so the same figures, row for row."""
    processes = reproduce("F8", "--engine", "processes", "--out", str(tmp_path / "p"))
    batch = reproduce("F8", "--out", str(tmp_path / "b"))
    assert rows_of(processes) == rows_of(batch)
    assert processes.returncode == batch.returncode == (1 if any(r["result"] == "FAIL" for r in rows_of(batch))
                                                        else 0)
    assert "--engine processes" in (tmp_path / "p" / "index.html").read_text()


@pytest.mark.parametrize(("args", "words"), [
    (("F99",), ("unknown case 'F99'", "F2", "F16", "G1")),
    (("F2:kn2",), ("F2", "every run")),
    (("--seeds", "0"), ("--seeds",)),
    (("F8", "--jobs", "2", "--engine", "processes"), ("--jobs",)),
])
def test_bad_usage_exits_2_with_one_line(tmp_path: Path, args, words) -> None:
    result = reproduce(*args, "--out", str(tmp_path))
    assert result.returncode == 2 and result.stdout == ""
    line = result.stderr.strip()
    assert "\n" not in line and "Traceback" not in line
    for word in words:
        assert word in line, line


def test_list_names_every_case() -> None:
    result = reproduce("--list")
    assert result.returncode == 0
    for case in ("F2", "F3", "F4", "F5", "F6", "F7", "F8", "F9", "F10", "F11", "F12", "F13", "F16", "G1"):
        assert f"\n{case} " in "\n" + result.stdout
