"""A probe of malformed inputs: every one refused before start with ONE line naming the file (or option)
and the field, never another exception (a traceback).

The inputs are small edits of the shipped files (vehicle, mission, scenario, fleet, campaign) written to
tmp_path, ROS params files, command-line options and the ROS_DOMAIN_ID environment variable. Each file
edit replaces one numeric field with a value no field can hold (NaN, infinity, 1e400, an integer of
5000 digits, text, a list, a mapping) or adds an unknown key; the refusal must name the file and that
field (or the field holding it: an entry of a vector is reported as the vector). Run with -s for the counts.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections import Counter
from pathlib import Path

import pytest
import yaml
from conftest import REPO

pytestmark = pytest.mark.unit

SHIPPED = {
    "vehicle": REPO / "ros_ws/src/auv_common/config/vehicles/ibubble.yaml",
    "vehicle_rov": REPO / "ros_ws/src/auv_common/config/vehicles/jhurov.yaml",
    "mission": REPO / "ros_ws/src/auv_guidance/config/missions/square_small.yaml",
    "scenario": REPO / "ros_ws/src/auv_dynamics/config/scenarios/ibubble_thruster_failure.yaml",
    "fleet": REPO / "ros_ws/src/auv_bringup/config/fleets/ibubble_jhurov.yaml",
    "campaign": REPO / "ros_ws/src/auv_bringup/config/campaigns/pid_currents.yaml",
}
OPTION = {"vehicle": "--vehicle", "vehicle_rov": "--vehicle", "mission": "--mission", "scenario": "--scenario",
          "fleet": "--fleet", "params": "--params-file"}
HUGE = "9" * 5000
# (label, YAML text of a value that no numeric field accepts)
BAD_NUMBERS = [("nan", ".nan"), ("inf", "-.inf"), ("1e400", "1.0e+400"), ("huge_int", HUGE), ("text", "'abc'"),
               ("list", "[1, 2]"), ("mapping", "{a: 1}")]
MAX_LEAVES = 12  # numeric fields probed per file (spread over the file)


def _leaves(data, path=()):
    """(path, value) of every numeric leaf, depth first."""
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _leaves(value, (*path, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            yield from _leaves(value, (*path, i))
    elif isinstance(data, int | float) and not isinstance(data, bool):
        yield path, data


def _mappings(data, path=()):
    if isinstance(data, dict):
        yield path
        for key, value in data.items():
            yield from _mappings(value, (*path, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            yield from _mappings(value, (*path, i))


def _dotted(path) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _spread(items: list, n: int) -> list:
    return items if len(items) <= n else [items[round(i * (len(items) - 1) / (n - 1))] for i in range(n)]


def _set(data, path, value):
    target = data
    for part in path[:-1]:
        target = target[part]
    target[path[-1]] = value


def _file_cases() -> list[tuple[str, str, tuple, str]]:
    """(kind, case id, path, YAML value text or '<unknown key>')."""
    cases = []
    for kind, shipped in SHIPPED.items():
        data = yaml.safe_load(shipped.read_text())
        leaves = [p for p, _v in _leaves(data)]
        for path in _spread(leaves, MAX_LEAVES):
            for label, text in BAD_NUMBERS:
                cases.append((kind, f"{kind}:{_dotted(path)}={label}", path, text))
        for path in _spread(list(_mappings(data)), 6):
            cases.append((kind, f"{kind}:{_dotted(path) or '<root>'}+typo", (*path, "typo_key"), "1"))
    return cases


FILE_CASES = _file_cases()

# ROS params files: (case id, text, the field the line must name)
PARAMS_CASES = [
    ("kp_huge_int", f"controller:\n  ros__parameters:\n    pid.surge.kp: {HUGE}\n", "pid.surge.kp"),
    ("kp_400_digits", f"controller:\n  ros__parameters:\n    pid.surge.kp: {'9' * 400}\n", "pid.surge.kp"),
    ("kp_nan", "controller:\n  ros__parameters:\n    pid.surge.kp: .nan\n", "pid.surge.kp"),
    ("kp_text", "controller:\n  ros__parameters:\n    pid.surge.kp: fast\n", "pid.surge.kp"),
    ("kp_list", "controller:\n  ros__parameters:\n    pid.surge.kp: [1, 2]\n", "pid.surge.kp"),
    ("kp_negative", "controller:\n  ros__parameters:\n    pid.surge.kp: -1.0\n", "pid.surge.kp"),
    ("seed_64_bits", f"simulator:\n  ros__parameters:\n    seed: {2**64}\n", "seed"),
    ("seed_text", "simulator:\n  ros__parameters:\n    seed: abc\n", "seed"),
    ("failed_unknown", "thrusters:\n  ros__parameters:\n    failed_thrusters: [T99]\n", "failed_thrusters"),
    ("failed_not_list", "thrusters:\n  ros__parameters:\n    failed_thrusters: T1\n", "failed_thrusters"),
    ("failed_numbers", "thrusters:\n  ros__parameters:\n    failed_thrusters: [1]\n", "failed_thrusters"),
    ("expected_subs", "controller:\n  ros__parameters:\n    lockstep.expected_subscribers: ['/a=1']\n",
     "lockstep.expected_subscribers"),
    ("expected_subs_wild", "/**:\n  ros__parameters:\n    lockstep:\n      expected_subscribers: ['/a=1']\n",
     "lockstep.expected_subscribers"),
    ("watchdog_neg", "thrusters:\n  ros__parameters:\n    watchdog_timeout: -1.0\n", "watchdog_timeout"),
    ("unknown_node", "nobody:\n  ros__parameters:\n    x: 1\n", "nobody"),
    ("no_ros_parameters", "controller:\n  gains: 1\n", "controller"),
    ("ros_parameters_list", "controller:\n  ros__parameters: [1]\n", "controller.ros__parameters"),
    ("unknown_param", "controller:\n  ros__parameters:\n    pid.surge.kpp: 1.0\n", "pid.surge.kpp"),
    ("vehicle_param", "thrusters:\n  ros__parameters:\n    vehicle: sdv\n", "vehicle"),
    ("controller_param", "controller:\n  ros__parameters:\n    controller: roc\n", "controller"),
    ("control_rate_param", "/**:\n  ros__parameters:\n    control_rate: 20.0\n", "control_rate"),
    ("use_sim_time", "planner:\n  ros__parameters:\n    use_sim_time: false\n", "use_sim_time"),
    ("allocator", "thrusters:\n  ros__parameters:\n    allocator: magic\n", "allocator"),
    ("ekf_unknown", "estimator:\n  ros__parameters:\n    ekf.nope: 1.0\n", "ekf.nope"),
    ("force_limits", "controller:\n  ros__parameters:\n    pid.limits.force_x_min: 10.0\n", "force_x_min"),
]

# command-line options: (case id, args, the option the line must name)
CLI_CASES = [
    ("sim_time_nan", ("--sim-time", "nan"), "--sim-time"),
    ("sim_time_inf", ("--sim-time", "inf"), "--sim-time"),
    ("sim_time_zero", ("--sim-time", "0"), "--sim-time"),
    ("sim_time_text", ("--sim-time", "long"), "--sim-time"),
    ("sim_time_huge", ("--sim-time", HUGE), "--sim-time"),
    ("control_rate_zero", ("--control-rate", "0"), "--control-rate"),
    ("control_rate_neg", ("--control-rate", "-10"), "--control-rate"),
    ("control_rate_huge", ("--control-rate", "1e9"), "--control-rate"),
    ("physics_rate_not_multiple", ("--physics-rate", "105"), "--physics-rate"),
    ("physics_rate_below", ("--physics-rate", "5"), "--physics-rate"),
    ("pose_nan", ("--initial-pose", "nan", "0", "0", "0"), "--initial-pose"),
    ("pose_depth", ("--initial-pose", "0", "0", "-1", "0"), "--initial-pose"),
    ("pose_far", ("--initial-pose", "1e9", "0", "0", "0"), "--initial-pose"),
    ("pose_short", ("--initial-pose", "0", "0"), "--initial-pose"),
    ("current_huge", ("--current", "1e308", "0", "0"), "--current"),
    ("current_text", ("--current", "a", "0", "0"), "--current"),
    ("seed_neg", ("--seed", "-1"), "--seed"),
    ("seed_float", ("--seed", "1.5"), "--seed"),
    ("seed_huge", ("--seed", HUGE), "--seed"),
    ("stall_zero", ("--stall-timeout", "0"), "--stall-timeout"),
    ("controller_unknown", ("--controller", "nope"), "--controller"),
    ("controller_rate", ("--controller", "nn_backstepping"), "--controller"),
    ("vehicle_unknown", ("--vehicle", "nope"), "nope"),
    ("vehicle_missing", ("--vehicle", "/nonexistent/v.yaml"), "v.yaml"),
    ("mission_unknown", ("--mission", "nope"), "nope"),
    ("scenario_unknown", ("--scenario", "nope"), "nope"),
    ("fleet_unknown", ("--fleet", "nope"), "nope"),
    ("params_missing", ("--params-file", "/nonexistent/p.yaml"), "p.yaml"),
    ("namespace_bad", ("--namespace", "a b"), "--namespace"),
    ("engine_bad", ("--engine", "warp"), "--engine"),
    ("rtf_zero", ("--free-running", "--real-time-factor", "0"), "--real-time-factor"),
    ("name_escape", ("--name", "../x"), "--name"),
    ("composed_fleet", ("--composed", "--fleet", "ibubble_jhurov"), "--composed"),
    ("batch_free", ("--engine", "batch", "--free-running"), "--engine"),
]
DOMAIN_CASES = ["abc", "-1", "", "300", "233", "1.5", " 7"]


def _probe(runs: Path, args: tuple[str, ...], env: dict | None = None) -> tuple[str, str]:
    """('refused', its one line) | ('accepted', '') | ('traceback', the exception): bringup in-process."""
    import auv_bringup.bringup as bringup
    from auv_bringup.graph import GraphError, GraphRun

    stderr = io.StringIO()
    saved = {k: os.environ.get(k) for k in (env or {})}
    os.environ.update(env or {})
    try:
        with contextlib.redirect_stderr(stderr):
            try:
                options, _ = bringup.parse_cli(["--runs-dir", str(runs), "--no-progress", "--name", "probe", *args])
                GraphRun(options)
            except SystemExit as exc:
                return ("refused", stderr.getvalue().rstrip("\n")) if exc.code == 2 else ("traceback", f"exit {exc}")
            except GraphError as exc:
                return "refused", f"bringup: {' '.join(str(exc).split())}" if "\n" not in str(exc) else str(exc)
            except Exception as exc:  # noqa: BLE001 - the probe counts these: each one is a bug
                return "traceback", f"{type(exc).__name__}: {exc}"[:300]
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return "accepted", ""


def _probe_campaign(path: Path) -> tuple[str, str]:
    from auv_bringup.campaign import CampaignError, load_and_check

    try:
        load_and_check(path)
    except CampaignError as exc:
        return "refused", f"campaign: {exc}"
    except Exception as exc:  # noqa: BLE001
        return "traceback", f"{type(exc).__name__}: {exc}"[:300]
    return "accepted", ""


def _field_named(line: str, field: str) -> bool:
    """The line names `field` or a field holding it (thrusters[2].position for thrusters[2].position[1])."""
    candidates = [field]
    while "." in field or "[" in field:
        field = field[:max(field.rfind("."), field.rfind("["))]
        candidates.append(field)
    return any(f"'{c}'" in line or f"{c}:" in line or f"{c} " in line for c in candidates[:-1]) or (
        f"'{candidates[-1]}" in line)


def test_every_malformed_input_is_refused_with_one_named_line(tmp_path):
    outcomes: Counter = Counter()
    problems: list[str] = []
    runs = tmp_path / "runs"

    def record(case: str, status: str, line: str, names: tuple[str, ...], field: str | None = None) -> None:
        named = status == "refused" and line.count("\n") == 0 and all(n in line for n in names) and (
            field is None or _field_named(line, field))
        outcomes["inputs"] += 1
        outcomes[status] += 1
        outcomes["refused with a named line"] += named
        outcomes["naming the exact field"] += named and field is not None and f"'{field}'" in line
        if not named:
            problems.append(f"{case}: {status}: {line}")

    for kind, case, path, text in FILE_CASES:
        shipped = SHIPPED[kind]
        data = yaml.safe_load(shipped.read_text())
        _set(data, path, "__PROBE__")
        folder = tmp_path / case.replace("/", "_").replace(":", "_")[:120]
        folder.mkdir()
        file = folder / shipped.name
        file.write_text(yaml.safe_dump(data, sort_keys=False).replace("__PROBE__", text))
        field = _dotted(path)
        if kind == "campaign":
            status, line = _probe_campaign(file)
        else:
            status, line = _probe(runs, (OPTION[kind], str(file)))
        record(case, status, line, (shipped.name,), field)
    for case, text, field in PARAMS_CASES:
        file = tmp_path / f"params_{case}.yaml"
        file.write_text(text)
        status, line = _probe(runs, ("--params-file", str(file)))
        record(f"params:{case}", status, line, (file.name, field))
    for case, args, option in CLI_CASES:
        status, line = _probe(runs, args)
        record(f"cli:{case}", status, line, (option,))
    for value in DOMAIN_CASES:
        status, line = _probe(runs, (), env={"ROS_DOMAIN_ID": value})
        record(f"env:ROS_DOMAIN_ID={value!r}", status, line, ("ROS_DOMAIN_ID",))
    assert not runs.exists() or not any(runs.iterdir()), "a run folder was written"
    print(f"\ninput probe: {outcomes['inputs']} inputs, {outcomes['refused with a named line']} refused with one "
          f"line naming the file/option and the field, {outcomes['refused']} refused, "
          f"{outcomes['accepted']} accepted, tracebacks={outcomes['traceback']}; of the {len(FILE_CASES)} file edits "
          f"{outcomes['naming the exact field']} name the exact field, the others the field holding it")
    assert outcomes["inputs"] >= 150
    assert not problems, f"{len(problems)} of {outcomes['inputs']}:\n" + "\n".join(problems)
