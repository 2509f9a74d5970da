"""`auv topic|param|diag|mission` on a live graph, each as a user runs it (.venv/bin/auv in a process of its own).

One run of ibubble_thruster_failure (T3 dead from 30 s) flies in the background on this test run's
domain, free-running at real time: a lockstep run flies as fast as the machine lets it, so the questions
below would race it (a fast machine ends the run before they are asked; the simulator's `paused` only
holds the start). At real time the run's sim time is the test's own wall time, and the run is stopped
(by its pid) once `auv diag` has shown the fault. The test asks the nodes' parameters, swaps the law
to roc, sends a replacement with a way-point above the surface, and measures rates; `auv diag`,
following from the start, must show the issue's three events: the thruster fault, the law swap and
the refused replacement.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.graph

AUV = str(Path(sys.executable).with_name("auv"))
SIM_TIME = 600.0  # s, an upper bound: the run is stopped once the fault at 30 s has been shown


def auv(*args: str, timeout: float = 180.0) -> subprocess.CompletedProcess:
    from auv_bringup.graph import ros_environment

    return subprocess.run([AUV, *args], env=ros_environment(), capture_output=True, text=True, timeout=timeout)


def start(*args: str, out: Path) -> subprocess.Popen:
    from auv_bringup.graph import ros_environment

    return subprocess.Popen([AUV, *args], env=ros_environment(), stdout=out.open("w"), stderr=subprocess.STDOUT,
                            start_new_session=True)


def stop(proc: subprocess.Popen, timeout: float = 60.0) -> int:
    """SIGINT to this child's pid (SIGKILL if it does not end within timeout); its exit status."""
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGINT)
        try:
            return proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
    return proc.wait()


def wait_for_line(path: Path, text: str, timeout: float, alive: subprocess.Popen | None = None) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if text in path.read_text():
            return True
        if alive is not None and alive.poll() is not None:
            return text in path.read_text()
        time.sleep(0.2)
    return text in path.read_text()


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    """The background run and `auv diag` following it; both stopped by pid at the end."""
    folder = tmp_path_factory.mktemp("cli_live")
    diag_out, run_out = folder / "diag.txt", folder / "run.txt"
    diag = start("diag", out=diag_out)
    run = start("run", "--engine", "processes", "--free-running", "--real-time-factor", "1",
                "--scenario", "ibubble_thruster_failure", "--sim-time",
                str(SIM_TIME), "--no-report", "--no-progress", "--runs-dir", str(folder / "runs"), "--name", "cli",
                out=run_out)
    try:
        # bringup releases the graph by setting the simulator's `paused` to false: diag shows it
        assert wait_for_line(diag_out, "parameter paused = False accepted", 600.0, alive=run), run_out.read_text()
        yield {"run": run, "diag": diag, "diag_out": diag_out, "run_out": run_out, "folder": folder}
    finally:
        stop(run)
        stop(diag)


def test_param_list_get_describe_and_set(flight) -> None:
    listed = auv("param", "list", "controller", "--json")
    assert listed.returncode == 0, listed.stderr
    names = json.loads(listed.stdout)
    assert {"controller", "pid.surge.kp", "use_sim_time"} <= set(names) and names == sorted(names)
    law = auv("param", "get", "controller", "controller")
    assert (law.returncode, law.stdout) == (0, "pid\n")  # the scenario's law until the swap below
    gain = auv("param", "set", "/auv/controller", "pid.surge.kp", "12")  # an integer for a double: sent as 12.0
    assert gain.returncode == 0 and "pid.surge.kp = 12.0" in gain.stdout, gain.stderr
    assert auv("param", "get", "controller", "pid.surge.kp", "--json").stdout.strip() == '{\n  "pid.surge.kp": 12.0\n}'
    described = auv("param", "describe", "controller", "controller", "pid.surge.kp", "--json")
    assert described.returncode == 0, described.stderr
    law_d, gain_d = json.loads(described.stdout)
    assert law_d["type"] == "string" and "roc" in law_d["additional_constraints"]
    assert gain_d["type"] == "double" and gain_d["floating_point_range"]["from_value"] >= 0.0


def test_refusals_are_one_line_with_the_reason(flight) -> None:
    typo = auv("param", "get", "controller", "pid.surge.kpp")
    assert typo.returncode == 1 and typo.stderr.count("\n") == 1 and "did you mean pid.surge.kp" in typo.stderr
    bad = auv("param", "set", "controller", "controller", "warp_drive")
    assert bad.returncode == 1 and bad.stderr.count("\n") == 1 and "refused" in bad.stderr, bad.stderr
    elsewhere = auv("param", "get", "controller", "controller", "--namespace", "auv1", "--timeout", "3")
    assert elsewhere.returncode == 1 and elsewhere.stderr.strip() == (
        "auv param get: node '/auv1/controller' not found; running: /auv/controller — "
        "pass --namespace or the full name")
    topic = auv("topic", "hz", "imu", "--timeout", "3")
    assert topic.returncode == 1 and "did you mean /auv/imu/data?" in topic.stderr


def test_law_swap_and_refused_replacement(flight) -> None:
    swap = auv("param", "set", "controller", "controller", "roc")
    assert swap.returncode == 0, swap.stderr
    replace = auv("mission", "replace", "--point", "0", "5", "2", "--point", "5", "5", "-1")  # 1 m above the surface
    assert replace.returncode == 0 and "published on /auv/mission/replace" in replace.stdout, replace.stderr


def test_pause_and_resume_by_service(flight) -> None:
    paused = auv("mission", "pause")
    assert (paused.returncode, paused.stdout) == (0, "pause queued for the next step\n"), paused.stderr
    again = auv("mission", "pause")  # the planner answers for the state the queued pause leads to
    assert again.returncode == 1 and again.stderr == "auv mission pause: pause refused: mission paused, not active: " \
                                                     "nothing to pause\n", again.stderr
    resumed = auv("mission", "resume")
    assert resumed.returncode == 0, resumed.stderr


def test_topic_hz_in_sim_time_and_echo_once(flight) -> None:
    """The IMU at the vehicle file's 50 Hz, the estimate at the scenario's 10 Hz control rate, by stamps."""
    imu = subprocess.Popen([AUV, "topic", "hz", "imu/data", "--duration", "4", "--json"], stdout=subprocess.PIPE,
                           text=True, env=_env())
    odom = subprocess.Popen([AUV, "topic", "hz", "/auv/odometry/filtered", "--duration", "4", "--json"],
                            stdout=subprocess.PIPE, text=True, env=_env())
    echo = auv("topic", "echo", "odometry/filtered", "--once")
    assert echo.returncode == 0, echo.stderr
    assert echo.stdout.startswith("header:\n  stamp:\n    sec: ") and "child_frame_id: base_link" in echo.stdout
    assert echo.stdout.endswith("---\n") and echo.stdout.count("---") == 1
    rates = {}
    for name, proc in (("imu", imu), ("odom", odom)):
        out, _ = proc.communicate(timeout=180)
        assert proc.returncode == 0, out
        rates[name] = json.loads(out)
    assert rates["imu"]["clock"] == "header stamps" and rates["imu"]["min_s"] == pytest.approx(0.02, abs=1e-6)
    assert rates["odom"]["min_s"] == pytest.approx(0.1, abs=1e-6)  # the spacing of the stamps, exactly
    # a free-running graph on a busy machine may lose a sample now and then (best-effort sensor streams)
    assert rates["imu"]["rate_hz"] == pytest.approx(50.0, rel=0.03)
    assert rates["odom"]["rate_hz"] == pytest.approx(10.0, rel=0.03)


def test_topic_list_and_echo_n_as_json(flight) -> None:
    listed = subprocess.Popen([AUV, "topic", "list", "--namespace", "auv", "-t"], stdout=subprocess.PIPE, text=True,
                              env=_env())
    echoed = auv("topic", "echo", "/diagnostics", "-n", "2", "--json")
    assert echoed.returncode == 0, echoed.stderr
    messages = [json.loads(line) for line in echoed.stdout.splitlines()]
    assert len(messages) == 2 and all(m["status"] and {"level", "name", "message"} <= set(m["status"][0])
                                      for m in messages)
    out, _ = listed.communicate(timeout=180)
    assert listed.returncode == 0
    lines = out.splitlines()
    wanted = {"/auv/imu/data [sensor_msgs/msg/Imu]", "/auv/odometry/filtered [nav_msgs/msg/Odometry]"}
    deadline = time.monotonic() + 120.0
    while not wanted <= set(lines) and time.monotonic() < deadline:  # a list shows what discovery has seen so far
        again = auv("topic", "list", "--namespace", "auv", "-t")
        assert again.returncode == 0, again.stderr
        lines = again.stdout.splitlines()
    assert wanted <= set(lines), lines
    assert all(line.startswith("/auv/") for line in lines)  # /clock and /diagnostics are not in the namespace


def test_diag_shows_the_fault_the_law_swap_and_the_refused_replacement(flight) -> None:
    diag_out: Path = flight["diag_out"]
    assert wait_for_line(diag_out, "failed thrusters: T3", 600.0, alive=flight["run"]), diag_out.read_text()
    wait_for_line(diag_out, "mission replacement refused", 30.0)  # (the law swap was earlier, if not yet shown)
    assert flight["run"].poll() is None, "the run ended before it was stopped: " + flight["run_out"].read_text()
    stop(flight["run"])
    assert stop(flight["diag"]) == 0
    lines = diag_out.read_text().splitlines()
    fault = [line for line in lines if "WARN  thrusters: failed thrusters: T3" in line]
    swap = [line for line in lines if "controller: control law changed from 'pid' to 'roc'" in line]
    refused = [line for line in lines if "ERROR planner: mission replacement refused" in line]
    assert fault and fault[0].startswith("[   30.000 s]"), lines
    states = [line.split("mission: ")[1] for line in lines if " mission: state " in line]
    assert states[:3] == ["state active", "state active -> paused", "state paused -> active"], lines
    assert len(swap) == 1 and len(refused) == 1 and "waypoints[1].depth" in refused[0], lines
    assert not any("\033[" in line for line in lines)  # not a terminal: no colour
    assert len(lines) == len(set(lines)), "a repeat is not an event"


def _env() -> dict[str, str]:
    from auv_bringup.graph import ros_environment

    return ros_environment()
