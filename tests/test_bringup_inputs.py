"""Every input is checked before any node starts: one line naming the file (or option) and the field,
exit 2, no traceback, no node started. Plus the one run description every node is given.

The refusals are checked in-process (conftest.bringup_refusal: bringup's parser, then GraphRun's
construction, which checks everything before any node starts); one bringup process checks the
command-line contract itself (exit 2, one stderr line, no traceback, no run folder).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import REPO, bringup_refusal

from auv_bringup.graph import GraphRun, RunOptions, ros_environment
from auv_bringup.parameters import graph_parameter_specs
from auv_common.parameters import ParamSpec, check_params_data

pytestmark = pytest.mark.unit

VEHICLE = REPO / "ros_ws/src/auv_common/config/vehicles/ibubble.yaml"


def _refused(tmp: Path, *args: str, names: tuple[str, ...]) -> str:
    """bringup's one-line refusal of `--runs-dir tmp/runs --name bad --no-progress *args`, naming every one of names."""
    line = bringup_refusal(tmp / "runs", "--name", "bad", *args)
    assert "Traceback" not in line
    for name in names:
        assert name in line, line
    return line


def test_bad_option_exits_2_with_one_stderr_line_and_starts_no_node(tmp_path):
    """The command-line contract, once through a real bringup process: exit 2, exactly the one line
    the in-process check gives, no traceback, no run folder (no node was started)."""
    args = ("--name", "bad", "--params-file", str(tmp_path / "missing.yaml"))
    cmd = [sys.executable, "-m", "auv_bringup.bringup", "--runs-dir", str(tmp_path / "runs"), "--no-progress",
           *args]
    result = subprocess.run(cmd, env=ros_environment(), capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.count("\n") == 1, result.stderr
    assert result.stderr.rstrip("\n") == bringup_refusal(tmp_path / "runs", *args)
    assert "missing.yaml" in result.stderr and result.stdout == ""
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(("args", "names"), [
    (("--sim-time", "nan"), ("--sim-time", "finite")),
    (("--sim-time", "inf"), ("--sim-time",)),
    (("--sim-time", "1e308"), ("--sim-time",)),
    (("--sim-time", "0"), ("--sim-time",)),
    (("--sim-time", "-1"), ("--sim-time",)),
    (("--control-rate", "0"), ("--control-rate",)),
    (("--control-rate", "nan"), ("--control-rate",)),
    (("--physics-rate", "105"), ("--physics-rate", "105 Hz is not a whole multiple of --control-rate 10 Hz")),
    (("--initial-pose", "nan", "0", "0", "0"), ("--initial-pose",)),
    (("--initial-pose", "0", "0", "-1", "0"), ("--initial-pose", "DEPTH")),
    (("--current", "1e308", "0", "0"), ("--current",)),
    (("--seed", "-1"), ("--seed",)),
    (("--seed", "1.5"), ("--seed",)),
    (("--seed", "abc"), ("--seed",)),
    (("--stall-timeout", "0"), ("--stall-timeout",)),
    (("--controller", "nope"), ("--controller", "pid")),
    (("--scenario", "ibubble_current", "--control-rate", "30"), ("ibubble_current.yaml", "physics_rate")),
])
def test_bad_option_is_refused_before_any_node_starts(tmp_path, args, names):
    _refused(tmp_path, *args, names=names)


@pytest.mark.parametrize("value", ["abc", "-1", "", "300", "233", " 5", "1.5", "0x10", "\u0665"])
def test_ros_domain_id_outside_ros2s_range_is_refused_before_start(tmp_path, monkeypatch, value):
    monkeypatch.setenv("ROS_DOMAIN_ID", value)
    line = _refused(tmp_path, names=("ROS_DOMAIN_ID", "0-232", repr(value)))
    assert not (tmp_path / "runs").exists()
    assert line.count("ROS_DOMAIN_ID") == 1


@pytest.mark.parametrize("value", ["abc", "300"])
def test_ros_domain_id_refusal_from_a_real_bringup_exits_2(tmp_path, value):
    """Was a 16-line RCLError (abc) or exit 1 with run folders left behind (300)."""
    cmd = [sys.executable, "-m", "auv_bringup.bringup", "--runs-dir", str(tmp_path / "runs"), "--no-progress"]
    result = subprocess.run(cmd, env={**ros_environment(), "ROS_DOMAIN_ID": value}, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "ROS_DOMAIN_ID" in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("value", ["0", "96", "232"])
def test_ros_domain_id_in_range_is_accepted(tmp_path, monkeypatch, value):
    monkeypatch.setenv("ROS_DOMAIN_ID", value)
    assert GraphRun(RunOptions(name="ok", runs_dir=tmp_path, progress=False, engine="batch")).run_dir.is_dir()


SCENARIO = REPO / "ros_ws/src/auv_dynamics/config/scenarios/ibubble_current.yaml"


@pytest.mark.parametrize(("control", "field"), [
    ("control:\n  law: nn_backstepping\n", "field 'control.law'"),
    ("control:\n  law_schedule: [roc@5, nn_backstepping@10]\n", "field 'control.law_schedule'"),
])
def test_a_law_below_its_minimum_control_rate_is_refused_before_start(tmp_path, control, field):
    line = _refused(tmp_path, "--controller", "nn_backstepping", names=("--controller", ">= 200 Hz", "got 10 Hz",
                                                                       "--control-rate"))
    assert "K2" in line  # the reason
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(SCENARIO.read_text() + control)
    _refused(tmp_path, "--scenario", str(scenario), names=("scenario.yaml", field, ">= 200 Hz", "control_rate"))


def test_a_law_at_its_minimum_control_rate_is_accepted(tmp_path):
    run = GraphRun(RunOptions(name="ok", runs_dir=tmp_path, progress=False, engine="batch",
                              controller="nn_backstepping", control_rate=200.0, physics_rate=200.0))
    assert run.options.controller == "nn_backstepping"
    from auv_control.laws import CONTROL_LAWS, min_control_rate

    assert {law: min_control_rate(law) for law in CONTROL_LAWS if min_control_rate(law)} == {"nn_backstepping": 200.0}


@pytest.mark.parametrize("name", ["../../x", "a/b", ".hidden", "..", ""])
def test_run_name_must_stay_inside_the_runs_dir(tmp_path, name):
    _refused(tmp_path, "--name", name, names=("--name",))
    assert not (tmp_path / "x").exists()


def _vehicle(tmp: Path, old: str, new: str) -> Path:
    text = VEHICLE.read_text()
    assert old in text
    path = tmp / "vehicle.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(("old", "new", "field"), [
    ("mass: 24.0", "mass: 1.0e+308", "rigid_body.mass"),
    ("mass: 24.0", "mass: .nan", "rigid_body.mass"),
    ("mass: 24.0", "mass: 1.0e-300", "rigid_body.mass"),  # was accepted: below the 1 g minimum
    ("inertia: [1.04, 1.60, 2.00]", "inertia: [1.0e-12, 1.0e-12, 1.0e-12]", "rigid_body.inertia"),
    ("linear_damping: [", "linear_damping: [1.0e+300, ", "linear_damping"),
])
def test_vehicle_outside_physical_ranges_is_refused(tmp_path, old, new, field):
    line = _refused(tmp_path, "--vehicle", str(_vehicle(tmp_path, old, new)), names=("vehicle.yaml", field))
    assert "must" in line


@pytest.mark.parametrize("digits", [400, 5000])
def test_vehicle_integer_of_thousands_of_digits_is_a_field_error(tmp_path, digits):
    """Python refuses to read an int over 4300 digits (ValueError) and a float() of 400 (OverflowError):
    both are a field error naming the file and the field, like any out-of-range number."""
    path = _vehicle(tmp_path, "mass: 24.0", "mass: " + "9" * digits)
    _refused(tmp_path, "--vehicle", str(path), names=("vehicle.yaml", "rigid_body.mass", "digits"))


@pytest.mark.parametrize(("digits", "key"), [(5000, "pid.surge.kp"), (400, "pid.surge.kp"), (30, "pid.surge.kp")])
def test_params_file_integer_of_thousands_of_digits_is_a_field_error(tmp_path, digits, key):
    path = tmp_path / "params.yaml"
    path.write_text(f"controller:\n  ros__parameters:\n    {key}: {'9' * digits}\n")
    _refused(tmp_path, "--params-file", str(path), names=("params.yaml", key))


def test_params_file_integer_beyond_64_bits_is_a_field_error(tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text(f"simulator:\n  ros__parameters:\n    seed: {2**64}\n")
    _refused(tmp_path, "--params-file", str(path), names=("params.yaml", "seed", "64-bit"))


def test_thruster_vehicle_without_thrusters_is_refused(tmp_path):
    text = VEHICLE.read_text()
    head, _sep, _rest = text.partition("\nthrusters:\n")
    path = tmp_path / "vehicle.yaml"
    path.write_text(head + "\nthrusters: []\n")
    _refused(tmp_path, "--vehicle", str(path), names=("vehicle.yaml", "'thrusters'", "no actuator"))


def test_sensor_faster_than_the_physics_rate_is_refused_before_start(tmp_path):
    text = VEHICLE.read_text()
    data = yaml.safe_load(text)
    rate = data["sensors"]["imu"]["rate"]
    path = tmp_path / "vehicle.yaml"
    path.write_text(text.replace(f"rate: {rate}", "rate: 500.0", 1))
    _refused(tmp_path, "--vehicle", str(path), names=("vehicle.yaml", "sensors.imu.rate", "physics rate"))


@pytest.mark.parametrize("kind", ["binary", "latin1", "huge", "list", "alias"])
@pytest.mark.parametrize("option", ["--vehicle", "--mission", "--scenario", "--params-file"])
def test_unreadable_files_are_refused_naming_the_file(tmp_path, option, kind):
    path = tmp_path / f"input_{kind}.yaml"
    content = {
        "binary": b"\x00\x01\x02name: x\n",
        "latin1": "name: caf\u00e9\n".encode("latin-1"),
        "huge": b"name: x\nunknown: [" + b"1, " * 600_000 + b"1]\n",
        "list": b"- 1\n- 2\n",
        "alias": b"a: &x 1\nb: *x\n",
    }[kind]
    path.write_bytes(content)
    _refused(tmp_path, option, str(path), names=(str(path), "<file>"))


@pytest.mark.parametrize(("text", "field"), [
    ("controller:\n  ros__parameters:\n    pid:\n      surge:\n        kpp: 1.0\n",
     "'controller.ros__parameters.pid.surge.kpp': unknown parameter (known: "),
    ("controller:\n  ros__parameters:\n    pid.surge.kp: 1.0e+9\n", "'controller.ros__parameters.pid.surge.kp'"),
    ("estimator:\n  ros__parameters:\n    ekf.not_a_key: 1.0\n", "'estimator.ros__parameters.ekf.not_a_key'"),
    ("simulator:\n  ros__parameters:\n    seed: \"abc\"\n", "'simulator.ros__parameters.seed'"),
    ("nobody:\n  ros__parameters:\n    x: 1\n", "'nobody': unknown node"),
    ("/**:\n  ros__parameters:\n    watchdog_timeout: 1.0\n", "'/**.ros__parameters.watchdog_timeout'"),
    ("thrusters:\n  ros__parameters:\n    vehicle: sdv\n", "use --vehicle"),
    ("thrusters:\n  ros__parameters:\n    allocator: magic\n", "'thrusters.ros__parameters.allocator'"),
    ("controller:\n  ros__parameters:\n    pid.limits.force_x_min: 10.0\n", "force_x_min"),
    ("thrusters:\n  ros__parameters:\n    failed_thrusters: [T99]\n",
     "'thrusters.ros__parameters.failed_thrusters': unknown thrusters ['T99']"),
    ("thrusters:\n  ros__parameters:\n    failed_thrusters: [T1, T1, nope]\n", "unknown thrusters ['nope']"),
    ("controller:\n  ros__parameters:\n    lockstep.expected_subscribers: ['/auv/x=1']\n",
     "'controller.ros__parameters.lockstep.expected_subscribers': is bringup's own lockstep wiring"),
    ("/**:\n  ros__parameters:\n    lockstep:\n      expected_subscribers: ['/auv/x=1']\n",
     "lockstep.expected_subscribers': is bringup's own lockstep wiring"),
])
def test_params_file_is_checked_against_what_each_node_declares(tmp_path, text, field):
    path = tmp_path / "params.yaml"
    path.write_text(text)
    _refused(tmp_path, "--params-file", str(path), names=("params.yaml", field))


def test_failed_thrusters_of_the_vehicle_are_accepted_and_a_fin_vehicle_has_none(tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text("thrusters:\n  ros__parameters:\n    failed_thrusters: [T1]\n")
    run = GraphRun(RunOptions(name="ok", runs_dir=tmp_path / "ok", progress=False, engine="batch",
                              params_files=[path]))
    assert run.params_values["thrusters"]["failed_thrusters"] == ["T1"]
    _refused(tmp_path, "--vehicle", "sdv", "--params-file", str(path),
             names=("params.yaml", "failed_thrusters", "no thrusters to fail"))


def test_param_spec_check_types_ranges_and_choices():
    gain = ParamSpec("kp", 1.0, "A gain.", minimum=0.0, maximum=10.0)
    assert gain.check(3) is None and gain.coerce(3) == 3.0  # an int is fine where a double is declared
    assert "finite" in gain.check(float("nan"))
    assert "[0, 10]" in gain.check(11.0)
    assert gain.check(True) and gain.check("1")
    law = ParamSpec("law", "pid", "A law.", choices=("pid",))
    assert law.check("pid") is None and "pid" in law.check("lqr")
    subs = ParamSpec("subs", [], "Subscribers.", type="string_array", pattern=r"/[a-z/]+=[0-9]+")
    assert subs.check([]) is None and subs.check(["/a=1"]) is None and subs.check(["nope"])
    assert ParamSpec("seed", 1, "Seed.", minimum=0).check(1.0)  # a double is not an integer


def test_generated_params_pass_their_own_specs(tmp_path):
    run = GraphRun(RunOptions(name="ok", runs_dir=tmp_path, progress=False))
    specs = graph_parameter_specs()
    values = check_params_data(run.parameters(), specs, "generated")
    assert set(values) == set(specs)
    assert set(run.parameters()) == {f"/auv/{node}" for node in specs}  # keyed by the nodes' full names
    # (the gains live in the law's defaults only: auv_control/config/controller.yaml is gone)
    assert check_params_data({"/auv/controller": {"ros__parameters": {"pid.surge.kp": 100}}}, specs,
                             "user.yaml")["controller"]["pid.surge.kp"] == 100.0
    wildcard = {"/**": {"ros__parameters": {"use_sim_time": True, "lockstep": {"invalid_grace": 2}}}}
    assert check_params_data(wildcard, specs, "w")["planner"]["lockstep.invalid_grace"] == 2.0


def test_default_run_gets_a_synthesised_scenario_and_verbatim_copies(tmp_path):
    run = GraphRun(RunOptions(name="ok", runs_dir=tmp_path, progress=False, current=[0.1, 0.0, 0.0]))
    config = tmp_path / "ok" / "config"
    assert (config / "vehicle.yaml").read_bytes() == VEHICLE.read_bytes()
    scenario = yaml.safe_load((config / "scenario.yaml").read_text())
    assert scenario["vehicle"] == str((config / "vehicle.yaml").resolve())
    assert scenario["mission"] == str((config / "mission.yaml").resolve())
    assert scenario["environment"]["current"] == {"type": "constant", "velocity": [0.1, 0.0, 0.0]}
    assert (scenario["duration"], scenario["seed"], scenario["control_rate"]) == (160.0, 1, 10.0)
    params = run.parameters()
    assert params["/auv/simulator"]["ros__parameters"]["scenario"] == str((config / "scenario.yaml").resolve())


def _read_only_folder(tmp: Path) -> Path | None:
    """A read-only tmpfs (root can write anywhere else); None if mounting is refused."""
    mount = tmp / "ro"
    mount.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m,ro", "tmpfs", str(mount)],
                      capture_output=True).returncode != 0:
        return None
    return mount


@pytest.mark.parametrize(("where", "names"), [
    ("file", ("--runs-dir", "a_file", "is a file, not a folder")),
    ("under_file", ("--runs-dir", "a_file/runs", "is a file, not a folder")),
    ("/dev/null", ("--runs-dir", "/dev/null", "not a folder")),
    ("/proc/1", ("--runs-dir", "/proc/1", "not writable")),
    ("/proc/1/runs", ("--runs-dir", "/proc/1", "not writable")),
    ("read_only", ("--runs-dir", "not writable", "read-only file system")),
])
def test_runs_dir_that_cannot_hold_runs_is_refused_before_start(tmp_path, where, names):
    (tmp_path / "a_file").write_text("x")
    mount = None
    if where == "read_only":
        mount = _read_only_folder(tmp_path)
        if mount is None:
            pytest.skip("cannot mount a read-only tmpfs (needs root)")
    runs = {"file": tmp_path / "a_file", "under_file": tmp_path / "a_file" / "runs",
            "read_only": mount / "runs" if mount else None}.get(where, Path(where))
    try:
        line = bringup_refusal(runs, "--name", "bad")
    finally:
        if mount is not None:
            subprocess.run(["umount", "-l", str(mount)], check=False)
    assert "Traceback" not in line
    for name in names:
        assert name in line, line
    assert (tmp_path / "a_file").read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["a_file"] + (["ro"] if mount else []))


def test_run_name_naming_an_existing_file_is_refused(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / "taken").write_text("x")
    line = bringup_refusal(runs, "--name", "taken")
    assert "--name" in line and "names an existing file" in line and str(runs / "taken") in line
    assert (runs / "taken").read_text() == "x"
