"""Campaigns (python -m auv_bringup.campaign): a malformed file is refused before any run, naming the entry; a small
campaign runs on a Dask LocalCluster, records a failed run as failed and goes on, and a re-run skips
what finished.

The small campaign: default scenario, pid, 3 seeds x 2 perturbations (nominal, a 0.2 m/s cross
current), 20 s each, on two workers (ROS_DOMAIN_ID 100 and 101, or the next free ones), plus one perturbation whose runs
cannot finish (a run timeout shorter than any run), in a second campaign file of the same folder.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

from auv_bringup.campaign import DOMAIN_SPAN
from auv_bringup.graph import ros_environment

pytestmark = pytest.mark.graph

CAMPAIGN = ("-m", "auv_bringup.campaign")
GOOD = """\
name: small
sim_time: 20
scenarios: [default]
laws: [pid]
seeds: [1, 2, 3]
perturbations:
  - {name: nominal}
  - {name: current_02, current: [0.0, 0.2, 0.0]}
"""


def _campaign(path: Path, out: Path, *extra: str, timeout: float = 900) -> subprocess.CompletedProcess:
    cmd = [sys.executable, *CAMPAIGN, str(path), "--out", str(out), "--workers", "2", "--domain-base", "100",
           "--no-progress", *extra]
    return subprocess.run(cmd, env=ros_environment(), capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize(("edit", "entry"), [
    (("laws: [pid]", "laws: [pid, no_such_law]"), "field 'laws[1]': unknown control law 'no_such_law'"),
    (("scenarios: [default]", "scenarios: [default, nowhere]"), "field 'scenarios[1]'"),
    (("sim_time: 20", "sim_time: 20\nspeed: 3"), "field 'speed': unknown field"),
    (("seeds: [1, 2, 3]", "seeds: []"), "field 'seeds': must have at least 1"),
    (("seeds: [1, 2, 3]", "seeds: [1, 2, 1]"), "field 'seeds[2]': repeats 1"),
    (("{name: nominal}", "{name: nominal, params: {controller: {pid.surge.kp: -5.0}}}"),
     "field 'perturbations[0]': params: field 'controller.ros__parameters.pid.surge.kp'"),
    (("current: [0.0, 0.2, 0.0]", "current: [0.0, 0.2]"), "field 'perturbations[1].current'"),
])
def test_malformed_campaign_is_refused_before_any_run_naming_the_entry(tmp_path, edit, entry):
    path = tmp_path / "campaign.yaml"
    assert edit[0] in GOOD
    path.write_text(GOOD.replace(*edit))
    out = tmp_path / "out"
    result = _campaign(path, out, timeout=120)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and str(path) in result.stderr and entry in result.stderr, result.stderr
    assert not out.exists(), "nothing may be written before the file is accepted"


def _first_and_last(run_dir: Path, topic: str) -> tuple[bytes, bytes]:
    with Reader(run_dir / "bag") as reader:
        raw = [bytes(data) for _c, _t, data in reader.messages(
            connections=[c for c in reader.connections if c.topic == topic])]
    return raw[0], raw[-1]


def _table(path: Path) -> list[dict]:
    with path.open() as f:
        return list(csv.DictReader(f))


def test_small_campaign_runs_every_cell_records_failures_and_skips_finished_runs_on_a_rerun(tmp_path):
    from matplotlib.image import imread

    path = tmp_path / "campaign.yaml"
    path.write_text(GOOD)
    out = tmp_path / "out"
    first = _campaign(path, out)
    assert first.returncode == 0, first.stderr[-3000:]
    rows = _table(out / "campaign.csv")
    assert [(r["perturbation"], int(r["seed"])) for r in rows] == [
        (p, s) for p in ("nominal", "current_02") for s in (1, 2, 3)]
    assert {r["status"] for r in rows} == {"finished"}
    # slots 100 and 101 (the workers' own), or the next free ones while another suite's campaign holds them
    assert {int(r["ros_domain_id"]) for r in rows} <= set(range(100, 100 + DOMAIN_SPAN))
    for r in rows:
        run_dir = out / "runs" / r["run_id"]
        metrics = json.loads((run_dir / "metrics.json").read_text())
        assert float(r["sim_time"]) == pytest.approx(20.0) == metrics["sim_time"]
        assert float(r["cross_track_rms_straight"]) == metrics["cross_track_rms_straight"]
        assert int(r["seed"]) == metrics["seed"] and (run_dir / "report.html").is_file()
    # each cell is its own run: the seed changes the noise, the current changes the flight
    first_imu = {(r["perturbation"], r["seed"]): _first_and_last(out / "runs" / r["run_id"], "/auv/imu/data")[0]
                 for r in rows}
    for perturbation in ("nominal", "current_02"):
        assert len({first_imu[(perturbation, seed)] for seed in ("1", "2", "3")}) == 3
    for seed in ("1", "2", "3"):
        end = {p: _first_and_last(out / "runs" / f"default__pid__{p}__seed{seed}", "/auv/ground_truth/odometry")[1]
               for p in ("nominal", "current_02")}
        assert end["nominal"] != end["current_02"]
    boxes = imread(out / "boxplots.png")
    assert boxes.shape[0] > 500 and boxes[:, :, :3].std() > 0.05

    # re-run: every run is finished, nothing is run again (run folders untouched), same table
    stamps = {r["run_id"]: os.stat(out / "runs" / r["run_id"] / "summary.yaml").st_mtime_ns for r in rows}
    again = _campaign(path, out)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "6 already finished, 0 to run" in again.stderr
    assert _table(out / "campaign.csv") == rows
    assert stamps == {r["run_id"]: os.stat(out / "runs" / r["run_id"] / "summary.yaml").st_mtime_ns for r in rows}

    # a matrix that grows: the new cells run, and runs that cannot finish are recorded, the others kept
    path.write_text(GOOD.replace("seeds: [1, 2, 3]", "seeds: [1, 2, 3, 4]") + "run_timeout: 0.2\n")
    grown = _campaign(path, out)
    assert grown.returncode == 1, grown.stderr[-3000:]
    assert "6 already finished, 2 to run" in grown.stderr
    rows = _table(out / "campaign.csv")
    assert len(rows) == 8
    late = [r for r in rows if r["seed"] == "4"]
    assert [r["status"] for r in late] == ["timeout", "timeout"]
    assert all("still running after 0.2 s" in r["error"] for r in late)
    assert [r["status"] for r in rows if r["seed"] != "4"] == ["finished"] * 6


def test_runs_on_one_host_never_share_a_domain(tmp_path):
    """Each run holds a lock per ROS_DOMAIN_ID: a worker gets its own slot when it is free, else the
    next free id (two workers whose names map to one slot, or two campaigns with one base)."""
    from auv_bringup.campaign import claimed_domain

    with (claimed_domain(100, 0, tmp_path) as first, claimed_domain(100, 0, tmp_path) as second,
          claimed_domain(100, 5, tmp_path) as own_slot):
        assert (first, second, own_slot) == (100, 101, 105)
        with (claimed_domain(100, DOMAIN_SPAN - 1, tmp_path) as last,
              claimed_domain(100, DOMAIN_SPAN - 1, tmp_path) as wrapped):
            assert (last, wrapped) == (100 + DOMAIN_SPAN - 1, 102)  # past the end: from the base on
    with claimed_domain(100, 0, tmp_path) as again:
        assert again == 100  # released with the block
    held = subprocess.Popen([sys.executable, "-c", (
        "import fcntl, sys\n"
        f"f = open({str(tmp_path / '100.lock')!r}, 'w'); fcntl.flock(f, fcntl.LOCK_EX)\n"
        "print('held', flush=True); sys.stdin.read()\n")], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert held.stdout.readline().strip() == "held"
        with claimed_domain(100, 0, tmp_path) as beside_another_process:
            assert beside_another_process == 101
    finally:
        held.stdin.close()
        held.wait(timeout=60)


def test_campaign_cells_fly_again_in_the_multi_process_graph_to_the_same_bag(tmp_path):
    """A campaign flies on the batch engine; each cell's own command line, on the five-process DDS graph,
    gives the same bag byte for byte (two cells: nominal and a cross current)."""
    from auv_bringup.campaign import bringup_arguments, load_and_check, run_specs

    path = tmp_path / "campaign.yaml"
    path.write_text(GOOD.replace("seeds: [1, 2, 3]", "seeds: [2]"))
    out = tmp_path / "out"
    first = _campaign(path, out)
    assert first.returncode == 0, first.stderr[-3000:]
    rows = _table(out / "campaign.csv")
    assert [r["engine"] for r in rows] == ["batch", "batch"]
    for spec in run_specs(load_and_check(path), out):
        again = {**spec, "engine": "processes", "run_id": spec["run_id"] + "__processes"}
        result = subprocess.run([sys.executable, "-m", "auv_bringup.bringup", *bringup_arguments(again, out),
                                 "--no-report"], env=ros_environment(), capture_output=True, text=True, timeout=600)
        assert result.returncode in (0, 1), result.stderr[-3000:]  # 1: a 20 s run does not complete the survey
        assert "error: null" in (out / again["run_id"] / "summary.yaml").read_text()
        for name in ("bag.mcap", "metadata.yaml"):
            batch = (out / "runs" / spec["run_id"] / "bag" / name).read_bytes()
            graph = (out / again["run_id"] / "bag" / name).read_bytes()
            assert batch == graph, f"{spec['run_id']}: {name} differs between the campaign and the graph"
