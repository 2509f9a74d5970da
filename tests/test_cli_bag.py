"""`auv bag info|report|play` on a recorded run (a 10 s batch-engine run: no DDS needed to make the bag)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.bag import message_counts

pytestmark = pytest.mark.graph

AUV = str(Path(sys.executable).with_name("auv"))
SIM_TIME = 10.0


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("cli_bag")
    summary = GraphRun(RunOptions(name="bag", sim_time=SIM_TIME, runs_dir=tmp, progress=False, engine="batch",
                                  report=False, print_events=False)).execute()
    assert not summary.get("error"), summary
    return tmp / "bag"


def auv(*args: str) -> subprocess.CompletedProcess:
    from auv_bringup.graph import ros_environment

    return subprocess.run([AUV, *args], capture_output=True, text=True, timeout=600, env=ros_environment())


def test_info_lists_what_the_bag_holds(run_dir: Path) -> None:
    done = auv("bag", "info", str(run_dir / "bag"), "--json")
    assert done.returncode == 0, done.stderr
    info = json.loads(done.stdout)
    counts = message_counts(run_dir / "bag", cache=False)
    assert {name: t["count"] for name, t in info["topics"].items()} == counts
    assert info["messages"] == sum(counts.values())
    assert info["topics"]["/auv/imu/data"]["type"] == "sensor_msgs/msg/Imu"
    assert info["topics"]["/auv/odometry/filtered"]["type"] == "nav_msgs/msg/Odometry"
    # log time is sim time: the span is the run's 10 s (first and last stamps one step or so inside)
    assert info["sim_time_start_s"] == pytest.approx(0.0, abs=0.2)
    assert info["sim_time_end_s"] == pytest.approx(SIM_TIME, abs=0.2)
    assert info["duration_s"] == pytest.approx(info["sim_time_end_s"] - info["sim_time_start_s"])
    # rates from counts over the span (n - 1 intervals): the vehicle file's 50 Hz IMU, the 10 Hz control rate
    assert info["topics"]["/auv/imu/data"]["rate_hz"] == pytest.approx(50.0, rel=0.01)
    assert info["topics"]["/auv/control/wrench"]["rate_hz"] == pytest.approx(10.0, rel=0.01)
    assert info["run"]["real_time_factor"] > 0


def test_info_as_text_takes_the_run_folder_too(run_dir: Path) -> None:
    done = auv("bag", "info", str(run_dir))
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith(f"bag:        {run_dir / 'bag'} (bag.mcap, ")
    assert any(line.startswith("duration:   ") and "s sim time" in line for line in lines)
    imu = next(line for line in lines if "/auv/imu/data" in line)
    assert imu.split()[1] == str(message_counts(run_dir / "bag")["/auv/imu/data"])
    assert imu.endswith("sensor_msgs/msg/Imu")


def test_info_refuses_what_is_not_a_bag(tmp_path: Path) -> None:
    done = auv("bag", "info", str(tmp_path))
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "not a rosbag2 folder" in done.stderr


def test_info_into_a_closed_pipe(run_dir: Path) -> None:
    """`auv bag info X --json | head -c 10`: the reader leaves first, auv ends quietly with 0."""
    done = subprocess.run(f"'{AUV}' bag info '{run_dir}' --json | head -c 10; exit ${{PIPESTATUS[0]}}", shell=True,
                          executable="/bin/bash", capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and done.stderr == "" and done.stdout == '{\n  "bag": '[:10]
    proc = subprocess.Popen([AUV, "bag", "info", str(run_dir), "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=600) == 0 and err == ""


def test_report_takes_the_mission_by_name(run_dir: Path, tmp_path: Path) -> None:
    """The name-or-path rule of --vehicle/--mission/--scenario, for `auv bag report --mission` too."""
    done = auv("bag", "report", str(run_dir / "bag"), "--mission", "default_survey", "--out", str(tmp_path), "--json")
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout)
    assert (tmp_path / "report.html").is_file() and metrics["mission_status"]
    unknown = auv("bag", "report", str(run_dir / "bag"), "--mission", "no_such_mission", "--out", str(tmp_path))
    assert unknown.returncode == 2 and unknown.stderr.count("\n") == 1
    assert "no_such_mission" in unknown.stderr and "default_survey" in unknown.stderr


def test_play_names_the_topics_nobody_listens_to(run_dir: Path) -> None:
    done = auv("bag", "play", str(run_dir / "bag"), "--topics", "/auv/usbl/pose", "--rate", "0", "--wait", "1")
    assert done.returncode == 0, done.stderr
    assert "replay: no subscriber on /auv/usbl/pose (published all the same)" in done.stderr
    sent = dict(line.split() for line in done.stdout.splitlines())
    assert int(sent["/auv/usbl/pose"]) == message_counts(run_dir / "bag")["/auv/usbl/pose"]
