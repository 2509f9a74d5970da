"""Process supervision for the AUV graph: start, connect, record, run, stop, report.

Used by `bringup.py` (users), the integration tests and the benchmark, so all three run the
graph exactly the same way.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import weakref
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from auv_common import topics as _t  # pure (no rclpy): the graph's topic names
from auv_common.dds import PROFILE_VARIABLES  # pure: the DDS environment every process gets
from auv_common.limits import MAX_DEPTH, MAX_EXTENT, current_problem, physics_substeps  # pure: the graph's bounds

NODES = (
    ("simulator", "auv_dynamics.simulator_node"),
    ("thrusters", "auv_control.thruster_node"),
    ("estimator", "auv_estimation.estimator_node"),
    ("planner", "auv_guidance.planner_node"),
    ("controller", "auv_control.controller_node"),
)
DEFAULT_NAMESPACE = _t.DEFAULT_NAMESPACE
RUNS_DIR_VARIABLE = "AUV_RUNS_DIR"


def default_runs_dir() -> Path:
    """Where run folders go unless told: $AUV_RUNS_DIR, else ./runs (the installed package has no repo to sit in)."""
    return Path(os.environ.get(RUNS_DIR_VARIABLE) or Path.cwd() / "runs")
# The contract topics and who consumes each lockstep topic, as relative names (auv_common.topics);
# resolved under the run's --namespace by contract_topics() / lockstep_consumers().
_CONTRACT = (_t.CLOCK, _t.GROUND_TRUTH, _t.IMU, _t.DVL, _t.PRESSURE, _t.USBL, _t.GPS, _t.ESTIMATE, _t.MISSION_PATH,
             _t.REFERENCE, _t.LEG, _t.WRENCH, _t.ACTUATOR_COMMAND, _t.ACTUATOR_STATE, _t.DIAGNOSTICS)
# Everything the graph publishes that the bag must hold from the first step: bringup waits for each
# of these to exist and for its publisher to match the recorder before it releases the simulator.
_RECORDED = (*_CONTRACT, _t.SIM_STEP, _t.MISSION_STATUS, _t.MISSION_FIGURES, _t.ESTIMATOR_HEALTH, _t.WRENCH_ACHIEVED,
             _t.ACTUATOR_SATURATION)
_FINAL = _t.ACTUATOR_STATE
# Who consumes each lockstep topic (besides the recorder): a publisher is matched when it sees them all.
_CONSUMERS = {
    **dict.fromkeys(_t.SENSOR_TOPICS.values(), ("estimator",)),
    _t.SIM_STEP: ("estimator",),
    _t.ESTIMATE: ("planner", "controller"),
    _t.REFERENCE: ("controller",),
    _t.LEG: ("controller",),
    _t.ESTIMATOR_HEALTH: ("planner",),  # supervision's sensor-timeout monitor
    _t.WRENCH: ("thrusters",),
    _t.ACTUATOR_STATE: ("simulator",),
    _t.ACTUATOR_SATURATION: ("planner",),  # supervision's saturation monitor
}
_FINS_PROPELLER_CONSUMERS = {_t.ESTIMATE: ("planner", "controller", "thrusters")}
_OPTIONAL_TOPICS = (*(_t.SENSOR_TOPICS[k] for k in _t.OPTIONAL_SENSOR_KEYS), _t.CURRENT)


def contract_topics(namespace: str = DEFAULT_NAMESPACE) -> tuple[str, ...]:
    """The README's topic contract as resolved names under the namespace."""
    return tuple(_t.resolve(topic, namespace) for topic in _CONTRACT)


def recorded_topics(namespace: str = DEFAULT_NAMESPACE, optional: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Every topic of the graph the bag records from the first step, resolved under the namespace.

    optional: the vehicle's optional topics (topics.optional_topics: a water-track DVL, the current).
    """
    return tuple(_t.resolve(topic, namespace) for topic in (*_RECORDED, *optional))


def lockstep_consumers(namespace: str = DEFAULT_NAMESPACE, fins_propeller: bool = False,
                       optional: tuple[str, ...] = (), controller_current: bool = True) -> dict[str, tuple[str, ...]]:
    """Resolved lockstep topic -> the nodes that consume it (fins and propeller: the thrusters read the estimate too).

    A vehicle's optional sensor topics and the current appear only when it has them (`optional`); the
    current goes to the planner and, unless `controller_current` is False (its current_input off), the controller.
    """
    table = {**_CONSUMERS, **(_FINS_PROPELLER_CONSUMERS if fins_propeller else {})}
    table = {t: nodes for t, nodes in table.items() if t not in _OPTIONAL_TOPICS or t in optional}
    if _t.CURRENT in optional:
        table[_t.CURRENT] = ("planner", "controller") if controller_current else ("planner",)
    return {_t.resolve(topic, namespace): nodes for topic, nodes in table.items()}


CONTRACT_TOPICS = contract_topics()
FINAL_TOPIC = _t.resolve(_FINAL)


TRACEBACK_EXIT_CODE = 1  # what a node's run_node returns after printing an unhandled exception
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
MAX_SIM_TIME = 1e6  # s (11.6 days of simulated time)
MAX_CONTROL_RATE = 1000.0  # Hz
MAX_PHYSICS_RATE = 1e4  # Hz
MAX_SEED = 2**32 - 1  # numpy SeedSequence entropy is happy with any of these
MAX_TIMEOUT = 86_400.0  # s, stall and connect timeouts
MAX_NAME = 128
# Parameters bringup sets from the run description; a --params-file may not change them, or the
# nodes would disagree with each other and with the summary.
RUN_DESCRIPTION_PARAMETERS = {
    "vehicle": "--vehicle", "mission": "--mission", "scenario": "--scenario", "seed": "--seed",
    "control_rate": "--control-rate", "physics_rate": "--physics-rate", "duration": "--sim-time",
    "initial_pose": "--initial-pose", "current": "--current", "controller": "--controller",
    "paused": "bringup", "use_sim_time": "bringup", "failure_reports": "--scenario (faults.thrusters[].reported_after)",
    "law_schedule": "--scenario (control.law_schedule)",
    "command_schedule": "--scenario (commands)",
    "free_running": "--free-running", "free_running.real_time_factor": "--real-time-factor",
    # the graph's own lockstep wiring, from the nodes bringup starts (a wrong list hangs the start)
    "lockstep.expected_subscribers": "",
    "lockstep.graph_nodes": "",
    "current_input": "the estimator's ekf.estimate_current (with a vehicle whose DVL has a water track)",
}
MAX_REAL_TIME_FACTOR = 100.0


class GraphError(RuntimeError):
    """The run cannot start (bad input) or had to stop (crash, stall)."""


class SecondGraphError(GraphError):
    """Another graph holds this ROS domain: the run stops before it flies and keeps no bag."""


class Interrupted(KeyboardInterrupt):  # noqa: N818 - it is a KeyboardInterrupt, so every handler of Ctrl-C sees it
    """The run was asked to stop by a signal (SIGINT or SIGTERM)."""

    def __init__(self, signum: int) -> None:
        super().__init__(f"stopped by {signal.Signals(signum).name}")
        self.signum = signum


@dataclass
class RunOptions:
    """What a run is asked to be. None = from the scenario if one is given, else the built-in default.

    GraphRun resolves every None once (explicit options override the scenario) and keeps the
    resolved copy as `GraphRun.options`.
    """

    scenario: str | None = None
    vehicle: str | None = None
    mission: str | None = None
    controller: str | None = None  # None = the scenario's `controller`, else pid
    sim_time: float | None = None
    seed: int | None = None
    name: str = "run"
    runs_dir: Path = field(default_factory=default_runs_dir)
    record: bool = True
    params_files: list[Path] = field(default_factory=list)
    control_rate: float | None = None
    physics_rate: float | None = None
    initial_pose: list[float] | None = None
    current: list[float] | None = None
    stall_timeout: float = 30.0
    progress: bool = True
    connect_timeout: float = 60.0
    extra_parameters: dict[str, dict] = field(default_factory=dict)
    namespace: str = DEFAULT_NAMESPACE
    free_running: bool = False  # README "Free-running mode": timers instead of the lockstep, not reproducible
    real_time_factor: float = 1.0  # free-running only: sim seconds per wall second
    fleet: str | None = None  # fleet file (auv_bringup/fleet.py): several vehicles, one graph
    report: bool = False  # write report.html + metrics.json (auv_bringup.report) from the bag; bringup sets it
    composed: bool = False  # the five nodes in one process on one executor (auv_bringup.composed)
    # How the nodes are run: 'processes' (one process each, DDS), 'composed' (one process, DDS) or
    # 'batch' (this process, an in-process bus, no DDS: auv_bringup.batch). Same nodes, same bag.
    engine: str = "processes"
    print_events: bool = True  # each event as one line on stderr while the run flies (campaigns: off)
    # HOST:PORT of a Foxglove WebSocket server showing and steering the run (auv_bringup.foxglove); None: none
    foxglove: str | None = None
    foxglove_remote: bool = False  # a --foxglove address that is not loopback is allowed
    # Full names of further nodes whose publishers count as the graph's own (a test that injects
    # messages on purpose); every other node's messages on the lockstep topics are ignored.
    trusted_nodes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.composed:  # --composed is --engine composed
            self.engine = "composed"
        self.composed = self.engine == "composed"


DEFAULTS = {
    "vehicle": "ibubble", "mission": "default_survey", "sim_time": 160.0, "seed": 1,
    "control_rate": 10.0, "physics_rate": 100.0, "initial_pose": [0.0, 0.0, 0.0, 0.0],
}
# option -> (command-line flag, scenario field) for messages
_OPTION_NAMES = {
    "sim_time": ("--sim-time", "duration"), "seed": ("--seed", "seed"),
    "control_rate": ("--control-rate", "control_rate"), "physics_rate": ("--physics-rate", "physics_rate"),
    "initial_pose": ("--initial-pose", "initial_state"), "current": ("--current", "environment.current"),
    "stall_timeout": ("--stall-timeout", None), "connect_timeout": ("connect_timeout", None),
    "real_time_factor": ("--real-time-factor", None),
}


def scenario_defaults(name_or_path: str) -> dict:
    """Run options a scenario file sets (vehicle, mission, start, duration, seed, rates)."""
    from auv_common.config import ConfigError
    from auv_dynamics.scenario import load_scenario, scenario_file

    try:
        path = scenario_file(name_or_path).resolve()
        s = load_scenario(path)
    except (ConfigError, FileNotFoundError) as exc:
        raise GraphError(str(exc)) from exc
    values = {
        "scenario": str(path),
        "vehicle": s.vehicle,
        "sim_time": s.duration,
        "seed": s.seed,
        "control_rate": s.control_rate,
        "physics_rate": s.physics_rate,
        "initial_pose": s.initial_state.pose,
    }
    if s.mission:
        values["mission"] = s.mission
    return values


def _scenario_reference(raw: dict, key: str, base: Path, scenario_path: Path | None) -> str:
    """A scenario's vehicle/mission: a packaged name as is, a path made absolute against the scenario's folder."""
    from auv_common.config import ConfigError, file_reference

    text = raw.get(key)
    if not isinstance(text, str) or not text:
        raise ConfigError(str(scenario_path), key, f"must be a non-empty string, got {text!r}")
    return file_reference(text, base)


def _scenario_controller(explicit: str | None, raw: dict, scenario_path: Path | None, laws) -> str:
    """--controller, else the scenario's `control.law`, else pid; an unknown scenario law names the file."""
    from auv_common.config import ConfigError

    if explicit is not None:
        return explicit
    control = raw.get("control") if isinstance(raw.get("control"), dict) else {}
    name = control.get("law") or "pid"
    if name not in laws:
        raise ConfigError(str(scenario_path), "control.law", f"unknown control law {name!r}, known: {sorted(laws)}")
    return name


def _check_switching(mission, mission_path: Path, vehicle) -> None:
    """A switching mode the vehicle cannot fly (leading_track needs a cross-track law) stops start-up."""
    import numpy as np

    from auv_common.config import ConfigError
    from auv_guidance.tracker import WaypointTracker

    try:
        WaypointTracker(mission, np.zeros(3), vehicle)
    except ValueError as exc:
        raise ConfigError(str(mission_path), "switching", str(exc)) from None


def _check_monitor_matches_law(mission, mission_path: Path, law: str, gains: dict) -> None:
    """leading_track evaluates the controller's law for the next leg: same law, same parameters, or exit 2."""
    from auv_common.config import ConfigError
    from auv_control.laws import CONTROL_LAWS

    if mission.switching != "leading_track":
        return
    if mission.monitor_law != law:
        raise ConfigError(str(mission_path), "monitor_law", f"is '{mission.monitor_law}' but the controller flies "
                          f"'{law}': the leading-track monitor must evaluate the controller's law")
    cls = CONTROL_LAWS[law]
    flown = cls.default_params() | {k: float(v) for k, v in gains.items()}
    monitored = cls.default_params() | {k: float(v) for k, v in mission.monitor_params.items()}
    differ = sorted(k for k in flown if flown[k] != monitored.get(k))
    if differ:
        raise ConfigError(str(mission_path), "monitor_params", f"differ from the controller's '{law}' parameters "
                          f"in {differ} (controller {[flown[k] for k in differ]}, monitor "
                          f"{[monitored.get(k) for k in differ]})")


def check_run_name(name: object, runs_dir: Path) -> Path:
    """The run folder runs_dir/name, refused unless name is a plain folder name that stays inside runs_dir."""
    text = name if isinstance(name, str) else ""
    bad = (
        not text
        or len(text) > MAX_NAME
        or text.startswith(".")
        or any(sep in text for sep in ("/", "\\", os.sep))
        or any(ord(c) < 32 or ord(c) == 127 for c in text)
    )
    if bad:
        raise GraphError(f"--name: {name!r} is not a plain run name (no path separator, no leading '.', "
                         f"1-{MAX_NAME} printable characters)")
    root = Path(runs_dir).expanduser().resolve()
    run_dir = (root / text).resolve()
    if run_dir.parent != root:
        raise GraphError(f"--name: {name!r} resolves to {run_dir}, outside --runs-dir {root}")
    _check_runs_dir(root)
    if run_dir.exists() and not run_dir.is_dir():
        raise GraphError(f"--name: {name!r} names an existing file {run_dir}, not a run folder; pick another --name")
    return run_dir


def _check_runs_dir(root: Path) -> None:
    """--runs-dir is (or can be made) a folder bringup can write in; probed without leaving anything behind."""
    existing = root
    while not existing.exists():  # the deepest part of the path that exists: where the folders will be made
        existing = existing.parent
    if not existing.is_dir():
        kind = "a file" if existing.is_file() else "a device or special file"
        where = str(root) if existing == root else f"{root}: {existing}"
        raise GraphError(f"--runs-dir: {where} is {kind}, not a folder")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".bringup_probe_", dir=existing))
    except OSError as exc:
        raise GraphError(f"--runs-dir: {root} is not writable: cannot create a folder in {existing} "
                         f"({(exc.strerror or str(exc)).lower()})") from exc


def open_recorder(recorder_class, node, bag_dir: Path, **options):  # noqa: ANN001, ANN201 - a BagRecorder
    """The run's recorder; a bag that cannot be created is a named error ('recording failed: ...')."""
    from auv_common.ros.recorder import describe_os_error

    try:
        return recorder_class(node, bag_dir, **options)
    except OSError as exc:
        raise GraphError(f"recording failed: {describe_os_error(exc)}") from exc


def raise_if_recording_failed(recorder) -> None:  # noqa: ANN001
    if recorder.failure is not None:
        raise GraphError(f"recording failed: {recorder.failure}")


def _number_problem(value: object, low: float, high: float, low_open: bool = True, unit: str = "") -> str | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return f"must be a number, got {value!r}"
    if not math.isfinite(value):
        return f"must be finite, got {value}"
    if (value <= low if low_open else value < low) or value > high:
        return f"must be in {'(' if low_open else '['}{low:g}, {high:g}]{unit}, got {value:g}"
    return None


def check_options(o: RunOptions, from_scenario: set[str] | None = None) -> None:
    """Every run option within its range; GraphError naming the flag (or the scenario field) otherwise."""
    from_scenario = from_scenario or set()
    try:
        _t.check_namespace(o.namespace)
    except ValueError as exc:
        raise GraphError(f"--namespace: {exc}") from None

    def fail(key: str, problem: str) -> GraphError:
        flag, scenario_field = _OPTION_NAMES[key]
        if key in from_scenario and scenario_field:
            return GraphError(f"{o.scenario}: field '{scenario_field}': {problem}")
        return GraphError(f"{flag}: {problem}")

    for key, high, unit in (("sim_time", MAX_SIM_TIME, " s"), ("control_rate", MAX_CONTROL_RATE, " Hz"),
                            ("physics_rate", MAX_PHYSICS_RATE, " Hz"), ("stall_timeout", MAX_TIMEOUT, " s"),
                            ("connect_timeout", MAX_TIMEOUT, " s")):
        problem = _number_problem(getattr(o, key), 0.0, high, unit=unit)
        if problem:
            raise fail(key, problem)
    problem = _number_problem(o.real_time_factor, 0.0, MAX_REAL_TIME_FACTOR)
    if problem:
        raise fail("real_time_factor", problem)
    try:
        physics_substeps(o.control_rate, o.physics_rate)
    except ValueError as exc:
        raise fail("physics_rate", str(exc).replace("the control rate", "--control-rate")) from None
    if isinstance(o.seed, bool) or not isinstance(o.seed, int) or not 0 <= o.seed <= MAX_SEED:
        raise fail("seed", f"must be an integer in [0, {MAX_SEED}], got {o.seed!r}")
    pose = list(o.initial_pose)
    bounds = (("X", MAX_EXTENT), ("Y", MAX_EXTENT), ("DEPTH", MAX_DEPTH), ("YAW", 2.0 * math.pi))
    if len(pose) != 4:
        raise fail("initial_pose", f"needs X Y DEPTH YAW, got {pose}")
    for (label, high), value in zip(bounds, pose, strict=True):
        low = 0.0 if label == "DEPTH" else -high
        problem = _number_problem(value, low, high, low_open=False)
        if problem:
            raise fail("initial_pose", f"{label} {problem}")
    if o.current is not None and current_problem(list(o.current)):
        raise fail("current", current_problem(list(o.current)))


def monitor_failures(summary: dict) -> list[str]:
    """'vehicle: monitor at t s: message' of every ERROR-level supervision trip (a failed run)."""
    groups = summary.get("vehicles") or {"": summary}
    return [f"{ns + ': ' if ns else ''}{trip['monitor']} at {trip['t']:g} s: {trip['message']}"
            for ns, report in groups.items() for trip in report.get("monitor_trips", []) if trip["level"] == "ERROR"]


def scenario_command_schedule(scenario) -> list[str]:
    """The planner's `command_schedule` from the scenario's `commands` ('pause@40', ...)."""
    from auv_guidance.parameters import command_schedule_parameter

    return command_schedule_parameter(scenario.commands)


def process_age_s() -> float | None:
    """Seconds since this process started (Linux /proc), for start-up figures measured from a user's view."""
    try:
        start_ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
    except (OSError, IndexError, ValueError):
        return None
    return round(uptime - start_ticks / os.sysconf("SC_CLK_TCK"), 3)


def ros_environment(domain_id: int | None = None) -> dict[str, str]:
    """The child environment: DDS on loopback only, on our own domain, with the project's Fast DDS profile."""
    from auv_common.dds import dds_environment

    env = dds_environment()
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    # A node killed by SIGSEGV/SIGABRT/SIGBUS/SIGFPE (once the thruster node, while shutting down) leaves
    # every thread's Python traceback in its log, from the first import on (issue 20 item 6).
    env["PYTHONFAULTHANDLER"] = "1"
    return env


# Every node is started through this: it sets PR_SET_PDEATHSIG (SIGTERM) and execs the node, so
# even a SIGKILLed bringup leaves no node behind.
DIE_WITH_PARENT = Path(__file__).resolve().with_name("die_with_parent.py")
ENGINES = ("processes", "composed", "batch")
COMPOSED_GRAPH = "auv_bringup.composed"  # --composed: the five nodes in one process (a module run with -m)
COMPOSED_LABEL = "graph"
BATCH_LABEL = "batch"  # the batch engine's entry in exit_codes (bringup's own process)


MAX_DOMAIN_ID = 232  # ROS 2's limit for a DDS domain id (its port formula); 0-101 also leaves Linux's ephemeral ports
GRAPH_LOCKS = Path(tempfile.gettempdir()) / "auv_ros_graphs"  # <id>.lock: held by the bringup flying on domain <id>
_held_domains: dict[int, list] = {}  # domain -> [open lock file, how many GraphRuns of this process hold it]


def check_domain_id() -> int:
    """The ROS_DOMAIN_ID this run will use (the environment's, else ros_environment's default), checked:
    a whole number in 0-232, else GraphError naming ROS_DOMAIN_ID (rcl would refuse it with a traceback)."""
    text = os.environ.get("ROS_DOMAIN_ID")
    text = ros_environment()["ROS_DOMAIN_ID"] if text is None else text
    if not (text.isascii() and text.isdigit() and len(text) <= 3 and int(text) <= MAX_DOMAIN_ID):
        raise GraphError(f"ROS_DOMAIN_ID: must be a whole number in ROS 2's valid range 0-{MAX_DOMAIN_ID} "
                         f"(0-101 also keeps clear of Linux's ephemeral ports), got {text!r}")
    return int(text)


def claim_domain(domain: int) -> None:
    """Hold <temp>/auv_ros_graphs/<domain>.lock (a POSIX lock: this process's, gone with it) for this run,
    or GraphError when another process on this host holds it: another graph flies on this domain.
    Immediate and race-free on one host; a graph on another host is caught once the nodes meet
    (_refuse_a_second_graph). GraphRuns of one process share the claim (release_domain)."""
    held = _held_domains.get(domain)
    if held is not None:
        held[1] += 1
        return
    GRAPH_LOCKS.mkdir(parents=True, exist_ok=True)
    path = GRAPH_LOCKS / f"{domain}.lock"
    try:
        handle = open(path, "a+")  # noqa: SIM115 - held until release_domain (or the process ends)
    except OSError as exc:
        raise GraphError(f"ROS_DOMAIN_ID {domain}: cannot open its lock {path}: {exc.strerror}") from None
    try:
        fcntl.lockf(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.seek(0)
        holder = handle.read().strip() or "?"
        handle.close()
        raise GraphError(f"ROS_DOMAIN_ID {domain}: another graph runs on it (bringup pid {holder} holds {path}): "
                         "stop it or give this run its own ROS_DOMAIN_ID") from None
    handle.seek(0)
    handle.truncate()
    handle.write(f"{os.getpid()}\n")
    handle.flush()
    _held_domains[domain] = [handle, 1]


def release_domain(domain: int) -> None:
    held = _held_domains.get(domain)
    if held is None:
        return
    held[1] -= 1
    if held[1] <= 0:
        del _held_domains[domain]
        held[0].close()  # releases the lock


def _refuse_a_second_graph(nodes: list[tuple[str, str]], ours: set[tuple[str, str]]) -> None:
    """Two nodes of one of our names on the domain: another graph runs there (a second bringup with the
    same ROS_DOMAIN_ID). Lockstep would mix the two graphs' messages; the run stops before it starts."""
    twice = sorted(f"{ns.rstrip('/')}/{name}" for (name, ns), count in Counter(nodes).items()
                   if count > 1 and (name, ns) in ours)
    if twice:
        raise SecondGraphError(f"another graph runs on ROS_DOMAIN_ID {os.environ.get('ROS_DOMAIN_ID', '0')} (its "
                         f"{', '.join(twice)} is already there): stop it or give this run its own ROS_DOMAIN_ID")


class LockstepStatus:
    """Bringup's view of every node's `~/lockstep_status` (std_srvs/Trigger): ready, or what it waits for."""

    def __init__(self, node, names: list[str], namespace: str = DEFAULT_NAMESPACE) -> None:
        from std_srvs.srv import Trigger

        self._request = Trigger.Request
        ns = _t.check_namespace(namespace)
        # each node's ~/lockstep_status, i.e. /<namespace>/<node>/lockstep_status (a full name '/x/node' as is)
        self.clients = {name: node.create_client(
            Trigger, f"{name if name.startswith('/') else f'/{ns}/{name}'}/{_t.LOCKSTEP_STATUS_SERVICE[2:]}")
            for name in names}
        self.answers: dict[str, str] = dict.fromkeys(names, "no answer yet")
        self._ready: dict[str, bool] = dict.fromkeys(names, False)
        self._futures: dict[str, object] = {}

    def _poll(self) -> None:
        for name, client in self.clients.items():
            future = self._futures.get(name)
            if future is not None and future.done():
                result = future.result()
                self._ready[name] = bool(result.success)
                self.answers[name] = result.message
                future = None
            if future is None and client.service_is_ready():
                self._futures[name] = client.call_async(self._request())
            elif future is None:
                self._futures.pop(name, None)

    def all_ready(self, _executor) -> bool:
        """Ask again (non-blocking); True once every node last answered ready."""
        self._poll()
        return all(self._ready.values())

    def describe(self) -> str:
        return "; ".join(f"{name}: {answer}" for name, answer in self.answers.items())

    def waits(self, executor, timeout: float = 3.0) -> dict[str, str]:
        """Fresh answers from every node (what each one waits for), within `timeout` wall seconds."""
        self._futures = {}
        for answer in self.answers:
            self.answers[answer] = "no answer"
        asked = {name: client.call_async(self._request()) for name, client in self.clients.items()
                 if client.service_is_ready()}
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not all(f.done() for f in asked.values()):
            executor.spin_once(timeout_sec=0.05)
        for name, future in asked.items():
            if future.done():
                self.answers[name] = future.result().message
        return dict(self.answers)


def report_stall(recorder, waits: dict[str, str]) -> None:
    """An ERROR on /diagnostics (recorded) naming what each node waits for, stamped at the last /clock."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from auv_common.ros.conversions import time_msg
    from auv_common.ros.qos import LOCKSTEP_QOS

    pub = recorder.node.create_publisher(DiagnosticArray, _t.DIAGNOSTICS, LOCKSTEP_QOS)
    msg = DiagnosticArray()
    msg.header.stamp = time_msg(recorder.clock_ns)
    msg.status = [DiagnosticStatus(level=DiagnosticStatus.ERROR, name="bringup", message="graph stalled",
                                   hardware_id="bringup",
                                   values=[KeyValue(key=n, value=w) for n, w in waits.items()])]
    pub.publish(msg)


def fatal_signal_lines(codes: dict[str, int | None], log_dir: Path) -> dict[str, str]:
    """One line per node killed by a signal nobody sent (SIGSEGV, SIGABRT, ...), naming the log where
    faulthandler wrote its traceback: a crash while stopping is not counted, but must not go unseen."""
    lines = {}
    for name, code in codes.items():
        if code is None or code >= 0:
            continue
        try:
            what = signal.Signals(-code).name
        except ValueError:
            what = f"signal {-code}"
        lines[name] = f"died by {what} while stopping; its traceback (faulthandler) is in {log_dir / (name + '.log')}"
    return lines


class LiveEvents:
    """The run's events (auv_common.events) printed as they happen, one line each, above the progress bar.

    Fed the graph's /diagnostics by a subscription of bringup's own; the summary and the report list the
    same events from the bag afterwards (the same EventLog), so all three agree.
    """

    COLOURS = {"WARN": "\033[33m", "ERROR": "\033[31m", "OK": "\033[32m"}

    def __init__(self, enabled: bool = True) -> None:
        from auv_common.events import EventLog

        self.enabled = enabled
        self.log = EventLog()
        self.bar = None  # the tqdm bar while one is shown
        self._colour = sys.stderr.isatty()

    def offer(self, msg) -> None:  # noqa: ANN001 - a DiagnosticArray
        for event in self.log.offer(msg):
            if self.enabled:
                self._print(event.line(), event.level)

    def _print(self, line: str, level: str) -> None:
        if self._colour and level in self.COLOURS:
            line = f"{self.COLOURS[level]}{line}\033[0m"
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr, flush=True)

    def subscribe(self, node) -> None:  # noqa: ANN001 - a GraphNode (DDS or bus)
        from diagnostic_msgs.msg import DiagnosticArray

        from auv_common.ros.qos import LOCKSTEP_QOS

        self._subscription = node.create_subscription(DiagnosticArray, _t.DIAGNOSTICS, self.offer, LOCKSTEP_QOS)

    def poll(self) -> None:
        """Take what DDS queued since the last look, without an executor pass (as the recorder's taps do):
        in flight bringup's node is not spun. On the bus every message was delivered already."""
        from auv_common.ros.qos import take_queued

        if getattr(self, "_subscription", None) is not None:
            for msg in take_queued(self._subscription):
                self.offer(msg)


def start_foxglove(options: RunOptions, processes: list, namespaces: list[str]):  # noqa: ANN201
    """The run's Foxglove server (auv_bringup.foxglove.live.LiveSession) with --foxglove, else None."""
    if options.foxglove is None:
        return None
    from auv_bringup.foxglove.live import start

    return start(options, processes, namespaces)


class GraphRun:
    """One supervised run of the graph. Construction validates every input before any node starts.

    Construction resolves the run description once (scenario, then explicit options over it),
    checks every option, file and params file, and writes runs/<name>/config/: verbatim copies of
    the vehicle and mission files and the resolved scenario.yaml that every node is given.
    """

    live = None  # the Foxglove server while the run executes (--foxglove), else None

    def __init__(self, options: RunOptions) -> None:
        from auv_common.config import ConfigError

        self.stop_signal: int | None = None
        self._stopping = False
        self._exited_before_stop: dict[str, int] = {}
        self._stop_signal_used: dict[str, str] = {}
        self._graph_connected = False  # every node joined the graph: from here a traceback exit is a crash
        self.children: dict[str, subprocess.Popen] = {}
        self.sim_time_ns = 0  # last /clock the recorder saw: progress, for the bar and for tests
        self.live_events = LiveEvents(options.print_events)
        self._logs: list = []
        self._domain_release = None
        domain = check_domain_id()
        run_dir = check_run_name(options.name, options.runs_dir)
        self.fleet = None  # the fleet file's description; None: one vehicle from the command line, a fleet of one
        self._fleet_members: dict[str, GraphRun] = {}  # a fleet file's: namespace -> that vehicle's run description
        if options.fleet is not None and options.free_running:
            raise GraphError("--free-running: not available with --fleet yet (a fleet flies in lockstep)")
        if options.engine not in ENGINES:
            raise GraphError(f"--engine: unknown engine {options.engine!r}, known: {', '.join(ENGINES)}")
        if options.composed and (options.fleet is not None or options.free_running):
            raise GraphError("--composed: a single vehicle in lockstep only (not with --fleet or --free-running)")
        if options.engine == "batch" and options.free_running:
            raise GraphError("--engine batch: lockstep only (free-running follows the wall clock: use processes)")
        try:
            if options.fleet is not None:
                self._resolve_fleet(options)
            else:
                self._resolve(options)
        except (ConfigError, FileNotFoundError) as exc:
            raise GraphError(str(exc)) from exc
        self.run_dir = run_dir
        if self.run_dir.exists() and any(self.run_dir.iterdir()):
            raise GraphError(f"run folder {self.run_dir} already exists; pick another --name")
        if options.engine != "batch":  # the batch engine flies on an in-process bus, not on the domain
            claim_domain(domain)
            self._domain_release = weakref.finalize(self, release_domain, domain)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.bag_dir = (
            self.run_dir / "bag" if self.options.record else Path(tempfile.mkdtemp(prefix="auv_bag_")) / "bag"
        )
        self._write_run_config()
        self.log_dir = self.run_dir / "logs"
        self.log_dir.mkdir(exist_ok=True)

    # ------------------------------------------------------------------ inputs

    def _resolve(self, options: RunOptions) -> None:
        """Scenario + explicit options -> one run description, every piece checked, nothing written."""
        from auv_common.config import load_yaml
        from auv_common.vehicle import load_vehicle, vehicle_file
        from auv_control.laws import CONTROL_LAWS
        from auv_dynamics.scenario import scenario_file
        from auv_guidance.mission import load_mission, mission_file

        if options.controller is not None and options.controller not in CONTROL_LAWS:
            raise GraphError(f"--controller: unknown control law '{options.controller}', known: {sorted(CONTROL_LAWS)}")
        raw: dict = {}
        base = Path.cwd()
        scenario_path = None
        if options.scenario:
            scenario_path = scenario_file(options.scenario).resolve()
            raw = dict(load_yaml(scenario_path)[0].data)
            base = scenario_path.parent
        values = {}
        from_scenario: set[str] = set()
        scenario_keys = {"sim_time": "duration", "seed": "seed", "control_rate": "control_rate",
                         "physics_rate": "physics_rate"}
        for key, default in DEFAULTS.items():
            explicit = getattr(options, key)
            if explicit is not None:
                values[key] = explicit
                continue
            if key == "initial_pose" and isinstance(raw.get("initial_state"), dict):
                state = raw["initial_state"]
                values[key] = [state.get("x", 0.0), state.get("y", 0.0), state.get("depth", 0.0), state.get("yaw", 0.0)]
                from_scenario.add(key)
            elif key in scenario_keys and scenario_keys[key] in raw:
                values[key] = raw[scenario_keys[key]]
                from_scenario.add(key)
            elif key in ("vehicle", "mission") and raw.get(key) is not None:
                values[key] = _scenario_reference(raw, key, base, scenario_path)
            else:
                values[key] = default
        values["controller"] = _scenario_controller(options.controller, raw, scenario_path, CONTROL_LAWS)
        self.options = dataclasses.replace(options, scenario=str(scenario_path) if scenario_path else None, **values)
        check_options(self.options, from_scenario)
        self.vehicle_path = vehicle_file(self.options.vehicle).resolve()
        self.vehicle = load_vehicle(self.vehicle_path)
        self.mission_path = mission_file(self.options.mission).resolve()
        self.mission = load_mission(self.mission_path)
        _check_switching(self.mission, self.mission_path, self.vehicle)
        self.scenario_data = self._resolved_scenario(raw, options)
        self.scenario = self._check_scenario(scenario_path)
        self._check_law_schedule(scenario_path)
        self._check_law_rates(options, scenario_path, from_scenario)
        self._check_sensor_rates()
        self.params_values = self._check_params_files()

    def _resolve_fleet(self, options: RunOptions) -> None:
        """A fleet file -> one resolved member run description per vehicle (each checked as a single run).

        Seed, sim time and rates are global (explicit, else the defaults) and written over every member's
        scenario; the simulator derives each vehicle's noise seed from (seed, namespace).
        """
        from auv_bringup.fleet import load_fleet

        for flag, value in (("--scenario", options.scenario), ("--vehicle", options.vehicle),
                            ("--mission", options.mission), ("--initial-pose", options.initial_pose)):
            if value is not None:
                raise GraphError(f"{flag}: not with --fleet (give it per vehicle in the fleet file)")
        if options.namespace != DEFAULT_NAMESPACE:
            raise GraphError("--namespace: not with --fleet (each vehicle's namespace is in the fleet file)")
        self.fleet = load_fleet(options.fleet)
        shared = {k: DEFAULTS[k] if getattr(options, k) is None else getattr(options, k)
                  for k in ("sim_time", "seed", "control_rate", "physics_rate")}
        for entry in self.fleet.vehicles:
            member = GraphRun.__new__(GraphRun)
            member.fleet, member._fleet_members = None, {}
            member._resolve(dataclasses.replace(
                options, fleet=None, scenario=entry.scenario, vehicle=entry.vehicle, mission=entry.mission,
                initial_pose=list(entry.initial_pose) if entry.initial_pose else None, namespace=entry.namespace,
                **shared))
            self._fleet_members[entry.namespace] = member
        first_member = next(iter(self.members.values()))
        first = first_member.options
        # the same params files, checked against every member's vehicle; keys reach every vehicle's node
        self.checked_params_files, self.params_values = first_member.checked_params_files, first_member.params_values
        self.options = dataclasses.replace(first, fleet=str(Path(self.fleet.source).resolve()), scenario=None,
                                           vehicle=None, mission=None, initial_pose=None,
                                           namespace=DEFAULT_NAMESPACE)

    @property
    def members(self) -> dict[str, GraphRun]:
        """namespace -> that vehicle's run description, in order; a fleet of one is this run. Made on each
        call rather than held: a run holding itself would be a reference cycle, kept (with its ROS domain
        lock, released when the run is collected) until the next cyclic collection, so a run only built,
        never flown, would keep its domain from the next bringup."""
        return self._fleet_members or {_t.check_namespace(self.options.namespace): self}

    def namespaces(self) -> list[str]:
        """The vehicles' namespaces in order (a fleet of one: the run's namespace)."""
        return list(self.members)

    def _members_by_namespace(self) -> list[tuple[str, GraphRun]]:
        """(namespace, the GraphRun describing that vehicle), in order (a fleet of one: this run)."""
        return list(self.members.items())

    @property
    def hosts_own_vehicle(self) -> bool:
        """One vehicle from the command line (no fleet file): the simulator is that vehicle's own node.

        It lives in the vehicle's namespace (`/auv/simulator`, relative topics, the run's seed as it is),
        frame ids stay unprefixed and the summary is flat: the bags and summaries of single-vehicle runs
        are those of before fleets existed. A fleet file's vehicles share `/simulator` at the root, each
        with a seed of its own (seed, namespace), and frames prefixed with their namespace.
        """
        return self.fleet is None

    def _resolved_scenario(self, raw: dict, explicit: RunOptions) -> dict:
        """The scenario mapping every node is given: the file's, with the resolved options written over it."""
        o = self.options
        data = dict(raw)
        if not raw:
            data["name"] = o.name
            data["description"] = "synthesised by bringup from the command-line options"
        data["vehicle"] = str(self.vehicle_path)
        data["mission"] = str(self.mission_path)
        data["duration"] = float(o.sim_time)
        data["seed"] = int(o.seed)
        data["control_rate"] = float(o.control_rate)
        data["physics_rate"] = float(o.physics_rate)
        state = raw.get("initial_state")
        state = dict(state) if isinstance(state, dict) else ({} if state is None else state)
        if isinstance(state, dict):
            x, y, depth, yaw = (float(v) for v in o.initial_pose)
            state.update(x=x, y=y, depth=depth, yaw=yaw)
        data["initial_state"] = state
        environment = raw.get("environment")
        environment = dict(environment) if isinstance(environment, dict) else (
            {} if environment is None else environment)
        if isinstance(environment, dict) and (explicit.current is not None or "current" not in environment):
            velocity = [float(v) for v in (explicit.current if explicit.current is not None else (0.0, 0.0, 0.0))]
            environment["current"] = {"type": "constant", "velocity": velocity}
        data["environment"] = environment
        return data

    def _check_scenario(self, scenario_path: Path | None):
        """Validate the resolved scenario with the loader the simulator uses; errors name the user's file."""
        from auv_common.config import ConfigError
        from auv_dynamics.scenario import load_scenario

        with tempfile.TemporaryDirectory(prefix="auv_scenario_") as tmp:
            staged = Path(tmp) / "scenario.yaml"
            staged.write_text(yaml.safe_dump(self.scenario_data, sort_keys=False))
            try:
                return load_scenario(staged)
            except ConfigError as exc:
                source = str(scenario_path) if scenario_path else "<scenario from the command line>"
                raise ConfigError(source if exc.source == str(staged) else exc.source, exc.field, exc.problem) from None

    def scenario_law_params(self) -> dict:
        """The scenario's control.parameters of the law this run flies ('<law>.' removed)."""
        scenario = getattr(self, "scenario", None)
        law = self.options.controller
        values = dict(getattr(scenario, "control_parameters", {}) or {})
        return {k.removeprefix(f"{law}."): v for k, v in values.items() if k.startswith(f"{law}.")}

    def _check_sensor_rates(self) -> None:
        """Each sensor fires at most once per physics step (the simulator's rule), checked before it starts."""
        vehicle = self.scenario.vehicle_params()
        sensors = vehicle.sensors if isinstance(vehicle.sensors, dict) else {}
        for name, cfg in sensors.items():
            rate = cfg.get("rate") if isinstance(cfg, dict) else None
            if isinstance(rate, int | float) and rate > self.options.physics_rate * (1.0 + 1e-9):
                raise GraphError(f"{self.vehicle_path}: field 'sensors.{name}.rate': {rate:g} Hz exceeds the "
                                 f"physics rate {self.options.physics_rate:g} Hz (a sensor fires at most once per "
                                 f"physics step)")

    def _check_params_files(self) -> dict:
        """Every --params-file checked against the parameters each node declares (auv_*/parameters.py).

        Unknown node or key, wrong type, out of range: ConfigError naming the file and the field. Keys
        bringup sets from the run description are refused (the nodes must agree with each other). The
        merged law gains and EKF settings are then built by their cores, which check the combinations.
        """
        from auv_bringup.parameters import graph_parameter_specs
        from auv_common.config import ConfigError
        from auv_common.parameters import load_params_file
        from auv_control.laws import make_control_law
        from auv_estimation.ekf_config import ekf_config_from_params

        specs = graph_parameter_specs()
        merged: dict[str, dict] = {}
        self.checked_params_files: list[tuple[Path, dict[str, dict]]] = []
        for f in self.options.params_files:
            values = load_params_file(Path(f), specs)
            for node, params in values.items():
                for name in params:
                    if name in RUN_DESCRIPTION_PARAMETERS:
                        hint = RUN_DESCRIPTION_PARAMETERS[name]
                        raise ConfigError(str(f), f"{node}.ros__parameters.{name}", "is set by bringup from the run "
                                          f"description; use {hint}" if hint else "is bringup's own lockstep wiring "
                                          "(from the nodes it starts), not settable from a params file")
                merged.setdefault(node, {}).update(params)
            self.checked_params_files.append((Path(f), values))
            self._check_failed_thrusters(f, values.get("thrusters", {}).get("failed_thrusters"))
        law = self.options.controller
        controller = merged.get("controller", {})
        gains = {**self.scenario_law_params(),
                 **{k.removeprefix(f"{law}."): v for k, v in controller.items() if k.startswith(f"{law}.")}}
        try:
            make_control_law(law, gains, self.vehicle)
        except ValueError as exc:
            raise GraphError(f"controller '{law}' (--controller/--params-file): {exc}") from None
        _check_monitor_matches_law(self.mission, self.mission_path, law, gains)
        ekf = {k.removeprefix("ekf."): v for k, v in merged.get("estimator", {}).items() if k.startswith("ekf.")}
        ekf_config_from_params(ekf, self.vehicle if self.vehicle.actuation == "thrusters" else None,
                               source="--params-file estimator ekf.*")
        return merged

    def _write_config(self, config_dir: Path | None = None) -> None:
        """runs/<name>/config/: the vehicle and mission files verbatim and the resolved scenario.yaml."""
        self.config_dir = config_dir or self.run_dir / "config"
        self.config_dir.mkdir(parents=True, exist_ok=True)
        vehicle = self.config_dir / "vehicle.yaml"
        mission = self.config_dir / "mission.yaml"
        shutil.copyfile(self.vehicle_path, vehicle)
        shutil.copyfile(self.mission_path, mission)
        data = {**self.scenario_data, "vehicle": str(vehicle.resolve()), "mission": str(mission.resolve())}
        self.scenario_path = self.config_dir / "scenario.yaml"
        self.scenario_path.write_text(
            "# The run description every node is given, resolved by bringup (scenario + options).\n"
            + yaml.safe_dump(data, sort_keys=False)
        )
        self.config_vehicle, self.config_mission = vehicle.resolve(), mission.resolve()
        self.estimator_vehicle = self._write_estimator_vehicle(vehicle)

    def _write_estimator_vehicle(self, vehicle: Path) -> Path:
        """The vehicle file with the scenario's sensor overrides merged in, for the estimator.

        The estimator reads sensor geometry, IMU bias figures and delays from its vehicle file, so
        it must see the sensors the simulator flies; without overrides it is the verbatim copy.
        """
        flown = self.scenario.vehicle_params().sensors
        if flown == self.vehicle.sensors:
            return vehicle.resolve()
        data = yaml.safe_load(vehicle.read_text())
        data["sensors"] = flown
        path = vehicle.with_name("vehicle_estimator.yaml")
        path.write_text("# The vehicle file with the scenario's sensor overrides, as the estimator reads it.\n"
                        + yaml.safe_dump(data, sort_keys=False))
        return path.resolve()

    def _write_run_config(self) -> None:
        """runs/<name>/config/: each vehicle's run description (config/<ns>/ when the vehicles share a
        simulator, else config/ itself), and a fleet file verbatim as config/fleet.yaml."""
        self.config_dir = self.run_dir / "config"
        self.config_dir.mkdir(parents=True, exist_ok=True)
        if self.fleet is not None:
            shutil.copyfile(self.fleet.source, self.config_dir / "fleet.yaml")
        for ns, member in self.members.items():
            member.run_dir = self.run_dir
            member._write_config(self.config_dir if self.hosts_own_vehicle else self.config_dir / ns)

    # ------------------------------------------------------------------ parameters

    def expected_subscribers(self) -> list[str]:
        """`topic=count` for every lockstep topic: its consumer nodes plus the recorder."""
        optional = self.optional_topics()
        consumers = lockstep_consumers(self.options.namespace,
                                       fins_propeller=self.vehicle.actuation == "fins_propeller",
                                       optional=optional, controller_current=self.controller_joins_current())
        counts = {topic: len(nodes) + 1 for topic, nodes in consumers.items()}
        for topic in recorded_topics(self.options.namespace, optional):
            counts.setdefault(topic, 1)
        return [f"{topic}={n}" for topic, n in sorted(counts.items())]

    def graph_node_names(self) -> list[str]:
        """Full names of the graph's nodes (bringup's own too): lockstep inputs come only from their publishers."""
        from auv_bringup.allow_list import graph_node_names

        return sorted(set(graph_node_names(self.processes())) | set(self.options.trusted_nodes))
    def estimates_current(self) -> bool:
        """The estimator will estimate (and publish) the current: flown water track, ekf.estimate_current not off."""
        from auv_estimation.ekf_config import estimates_current

        ekf = {k.removeprefix("ekf."): v for k, v in {**getattr(self, "params_values", {}).get("estimator", {}),
                                                        **self.options.extra_parameters.get("estimator", {})}.items()
               if k.startswith("ekf.")}
        return estimates_current(ekf, self.scenario.vehicle_params().sensors)

    def controller_joins_current(self) -> bool:
        """The controller takes the estimated current (current_input): whenever it is estimated, unless the
        run's programmatic extra parameters turn it off (a with/without comparison; params files cannot)."""
        wanted = self.options.extra_parameters.get("controller", {}).get("current_input", True)
        return self.estimates_current() and bool(wanted)

    def optional_topics(self) -> tuple[str, ...]:
        """This vehicle's optional topics (relative): its water-track DVL's and, if estimated, the current."""
        topics = _t.optional_topics(self.scenario.vehicle_params().sensors)
        return tuple(t for t in topics if t != _t.CURRENT or self.estimates_current())

    def lockstep_expected_subscribers(self) -> list[str]:
        """Every vehicle's `topic=count` entries together (each node checks only its own endpoints)."""
        entries = [entry for m in self.members.values() for entry in m.expected_subscribers()]
        return entries if len(self.members) == 1 else sorted(set(entries))

    def _simulator_parameters(self) -> dict:
        """The one simulator: the vehicles it hosts (its own one's files, or the fleet's namespaces and
        scenarios), the clock and the run's length; it starts paused until bringup releases it."""
        o = self.options
        members = list(self.members.values())
        hosted = ({"vehicle": str(members[0].config_vehicle), "scenario": str(members[0].scenario_path.resolve())}
                  if self.hosts_own_vehicle else
                  {"vehicles": list(self.members), "scenarios": [str(m.scenario_path.resolve()) for m in members]})
        return {**hosted, "seed": o.seed, "control_rate": float(o.control_rate),
                "physics_rate": float(o.physics_rate), "duration": float(o.sim_time), "paused": True}

    def _vehicle_parameters(self) -> dict[str, dict]:
        """This vehicle's four autopilot nodes (short name -> values): its vehicle, mission, law and schedules."""
        from auv_control.parameters import failure_reports_parameter

        o = self.options
        # Fresh values per node: a shared list would be written as a YAML alias, which rcl refuses.
        sim_time = {"use_sim_time": True, "control_rate": float(o.control_rate)}
        vehicle, mission = str(self.config_vehicle), str(self.config_mission)
        params = {
            "thrusters": {"vehicle": vehicle, **sim_time},
            "estimator": {"vehicle": str(getattr(self, "estimator_vehicle", vehicle)), **sim_time},
            "planner": {"mission": mission, "vehicle": vehicle, **sim_time},
            "controller": {"controller": o.controller, "vehicle": vehicle, **sim_time},
        }
        if self.estimates_current():  # absent otherwise: the nodes' default (False), the params as before
            params["planner"]["current_input"] = True
            params["controller"]["current_input"] = self.controller_joins_current()
        reports = failure_reports_parameter(self.scenario.faults.reports())
        if reports:  # an empty list in a params file has no type for rcl; the default is already []
            params["thrusters"]["failure_reports"] = reports
        self._law_schedule_parameter(params)
        commands = scenario_command_schedule(self.scenario)
        if commands:
            params["planner"]["command_schedule"] = commands
        return params

    def parameters(self) -> dict:
        """Every node's parameters keyed by its full name: the simulator, then each vehicle's four nodes."""
        o = self.options
        expected = self.lockstep_expected_subscribers()
        graph_nodes = self.graph_node_names()
        nodes: dict[str, tuple[GraphRun | None, str, dict]] = {  # full name -> (member, short name, values)
            self.node_name("simulator"): (None, "simulator", self._simulator_parameters())}
        for member in self.members.values():
            for short, values in member._vehicle_parameters().items():
                nodes[member.node_name(short)] = (member, short, values)
        for _member, _short, values in nodes.values():
            values["lockstep.expected_subscribers"] = list(expected)
            values["lockstep.graph_nodes"] = list(graph_nodes)
        if o.free_running:
            self._free_running_parameters({short: values for _m, short, values in nodes.values()})
        for node, extra in o.extra_parameters.items():
            names = self._full_names(node)
            for name in names:
                nodes.setdefault(name, (None, node, {}))[2].update(extra)
        return {name: {"ros__parameters": values} for name, (_m, _s, values) in nodes.items()}

    def _check_law_rates(self, options: RunOptions, scenario_path: Path | None, from_scenario: set[str]) -> None:
        """The law (and every law of control.law_schedule) can run at the control rate (its min_control_rate)."""
        from auv_control.laws import control_rate_problem
        from auv_control.parameters import parse_law_schedule

        rate = float(self.options.control_rate)
        rate_from = f"{scenario_path} control_rate" if "control_rate" in from_scenario else "--control-rate"
        law = self.options.controller
        problem = control_rate_problem(law, rate)
        if problem:
            where = "--controller" if options.controller is not None else f"{scenario_path}: field 'control.law'"
            raise GraphError(f"{where}: {problem} (raise {rate_from} or pick another law)")
        for _t_ns, scheduled in parse_law_schedule(self.scenario.law_schedule):
            problem = control_rate_problem(scheduled, rate)
            if problem:
                raise GraphError(f"{scenario_path}: field 'control.law_schedule': {problem} "
                                 f"(raise {rate_from} or pick another law)")

    def _check_law_schedule(self, scenario_path: Path | None) -> None:
        """control.law_schedule names registered laws (the scenario schema checks only the form)."""
        from auv_control.parameters import parse_law_schedule

        try:
            parse_law_schedule(self.scenario.law_schedule)
        except ValueError as exc:
            raise GraphError(f"{scenario_path}: field 'control.law_schedule': {exc}") from None
        self._check_control_parameters(scenario_path)

    def _check_control_parameters(self, scenario_path: Path | None) -> None:
        """control.parameters: each a declared law parameter in range, and every law they touch builds."""
        from auv_common.parameters import spec_table
        from auv_control.laws import make_control_law
        from auv_control.parameters import CONTROLLER_PARAMETERS

        specs = spec_table(CONTROLLER_PARAMETERS)
        values = dict(getattr(self.scenario, "control_parameters", {}) or {})
        for name, value in values.items():
            spec = specs.get(name)
            problem = "is not a control-law parameter" if spec is None or "." not in name else spec.check(value)
            if problem:
                raise GraphError(f"{scenario_path}: field 'control.parameters.{name}': {problem}")
        for law in sorted({name.split(".", 1)[0] for name in values}):
            gains = {k.removeprefix(f"{law}."): v for k, v in values.items() if k.startswith(f"{law}.")}
            try:
                make_control_law(law, gains, self.vehicle)
            except ValueError as exc:
                raise GraphError(f"{scenario_path}: field 'control.parameters': {exc}") from None

    def _law_schedule_parameter(self, params: dict) -> None:
        """The scenario's control.law_schedule -> the controller's law_schedule (law names checked)."""
        from auv_control.parameters import law_schedule_parameter, parse_law_schedule

        params["controller"].update({k: float(v) for k, v in self.scenario.control_parameters.items()})
        if self.scenario.law_schedule:  # an empty list has no type for rcl; the default is already []
            schedule = parse_law_schedule(self.scenario.law_schedule)
            params["controller"]["law_schedule"] = law_schedule_parameter(schedule)

    def _free_running_parameters(self, params: dict) -> None:
        """Free-running: every node gets `free_running: true`; the simulator its real-time factor. The
        autopilot nodes keep `use_sim_time: true` so that timers and ages follow the simulator's clock."""
        manifest = _t.resolve(_t.SIM_STEP, self.options.namespace)  # no node waits for it: the recorder only
        expected = [f"{manifest}=1" if entry.startswith(f"{manifest}=") else entry
                    for entry in self.expected_subscribers()]
        for values in params.values():
            values["free_running"] = True
            values["lockstep.expected_subscribers"] = list(expected)
        params["simulator"]["free_running.real_time_factor"] = float(self.options.real_time_factor)

    def node_name(self, node: str) -> str:
        """A node's fully qualified name in the run's namespace ('controller' -> '/auv/controller')."""
        if node == "simulator" and not self.hosts_own_vehicle:
            return "/simulator"  # the fleet's one simulator, outside every vehicle's namespace
        return f"/{_t.check_namespace(self.options.namespace)}/{node}"

    def _check_failed_thrusters(self, source, failed: list | None) -> None:
        """thrusters.failed_thrusters names thrusters of this vehicle (the node would refuse it at start)."""
        from auv_common.config import ConfigError

        if not failed:
            return
        field = "thrusters.ros__parameters.failed_thrusters"
        thrusters = getattr(self.vehicle, "thrusters", None)
        if thrusters is None:
            raise ConfigError(str(source), field, f"vehicle {self.vehicle_path} has fins and a propeller, "
                                                  "no thrusters to fail")
        names = [t.name for t in thrusters]
        unknown = [n for n in failed if n not in names]
        if unknown:
            raise ConfigError(str(source), field, f"unknown thrusters {unknown} for vehicle {self.vehicle_path}, "
                                                  f"known: {names}")

    def _params_files(self) -> list[Path]:
        """params.yaml (generated), then each --params-file as checked, keyed by the nodes' full names.

        rcl matches a params file's node keys against the fully qualified node name (or /**), so a
        user's `controller:` would not reach /auv/controller: bringup writes the checked values of
        each file, in order, to params/<n>_<file>.yaml under the resolved names.
        """
        generated = self.run_dir / "params.yaml"
        generated.write_text(yaml.safe_dump(self.parameters(), sort_keys=True))
        files = [generated]
        folder = self.run_dir / "params"
        for i, (source, values) in enumerate(self.checked_params_files):
            folder.mkdir(exist_ok=True)
            # an empty list has no type for rcl (and every array default that may be empty is [] already)
            data = {name: {"ros__parameters": {k: v for k, v in p.items() if v != []}}
                    for node, p in values.items() for name in self._full_names(node)}
            path = folder / f"{i:02d}_{source.stem}.yaml"
            path.write_text(f"# {source}, checked and keyed by the nodes' full names by bringup\n"
                            + yaml.safe_dump(data, sort_keys=True))
            files.append(path)
        return files

    def _full_names(self, node: str) -> list[str]:
        """The full names a params file's node key reaches: the one simulator, or that node of every vehicle."""
        if node == "simulator":
            return [self.node_name(node)]
        return [m.node_name(node) for m in self.members.values()]

    # ------------------------------------------------------------------ processes

    def processes(self) -> list[tuple[str, str, str]]:
        """(label, module, namespace) of every node: the one simulator hosting every vehicle, then each
        vehicle's four nodes in its namespace. The simulator is the vehicle's own node in its namespace
        (labels 'simulator', 'planner', ...) or, for a fleet, `/simulator` (labels 'auv1/planner', ...)."""
        own = self.hosts_own_vehicle
        sim_ns = "/" + self.namespaces()[0] if own else "/"
        out = [(name, module, sim_ns) for name, module in NODES if name == "simulator"]
        for ns in self.members:
            out += [(name if own else f"{ns}/{name}", module, f"/{ns}")
                    for name, module in NODES if name != "simulator"]
        return out

    def _status_names(self) -> list[str]:
        """Each node as LockstepStatus names it: its label when that resolves in the run's namespace, else its
        full name (what the stall reports print)."""
        run_ns = _t.check_namespace(self.options.namespace)
        names = []
        for label, _module, ns in self.processes():
            full = f"{ns.rstrip('/')}/{label.rsplit('/', 1)[-1]}"
            names.append(label if full == f"/{run_ns}/{label}" else full)
        return names

    def request_stop(self, signum: int) -> None:
        """Signal handler side: remember the first stop signal; the supervision loop acts on it."""
        if self.stop_signal is None:
            self.stop_signal = signum

    def _raise_if_stop_requested(self) -> None:
        if self.stop_signal is not None and not self._stopping:
            raise Interrupted(self.stop_signal)

    def _start_composed(self, env: dict[str, str], files: list[Path]) -> None:
        """One child holding the five nodes (their default names, the run's namespace, the same params)."""
        namespace = "/" + _t.check_namespace(self.options.namespace)
        cmd = [sys.executable, str(DIE_WITH_PARENT), str(os.getpid()), sys.executable, "-m", COMPOSED_GRAPH,
               "--ros-args", "-r", f"__ns:={namespace}"]
        for f in files:
            cmd += ["--params-file", str(f)]
        log = open(self.log_dir / f"{COMPOSED_LABEL}.log", "w")  # noqa: SIM115 - closed in _stop_children
        self._logs.append(log)
        self.children[COMPOSED_LABEL] = subprocess.Popen(
            cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        self._write_pids()

    def _start_children(self, env: dict[str, str]) -> None:
        files = self._params_files()
        if self.options.composed:
            self._start_composed(env, files)
            return
        for name, module, namespace in self.processes():
            self._raise_if_stop_requested()
            cmd = [sys.executable, str(DIE_WITH_PARENT), str(os.getpid()), sys.executable, "-m", module,
                   "--ros-args", "-r", f"__node:={name.rpartition('/')[2]}", "-r", f"__ns:={namespace}"]
            for f in files:
                cmd += ["--params-file", str(f)]
            (self.log_dir / f"{name}.log").parent.mkdir(parents=True, exist_ok=True)
            log = open(self.log_dir / f"{name}.log", "w")  # noqa: SIM115 - closed in _stop_children
            self._logs.append(log)
            self.children[name] = subprocess.Popen(
                cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True
            )
        self._write_pids()

    def _write_pids(self) -> None:
        pids = {"bringup": os.getpid(), **{name: p.pid for name, p in self.children.items()}}
        (self.run_dir / "pids.yaml").write_text(yaml.safe_dump(pids, sort_keys=False))

    def _stop_children(self) -> dict[str, int | None]:
        """SIGINT, then SIGTERM, then SIGKILL, each only to our own child pids.

        Which children had already exited when the stop began is kept: those died on their own.
        """
        self._stopping = True
        self._exited_before_stop = {n: p.returncode for n, p in self.children.items() if p.poll() is not None}
        for sig, grace in ((signal.SIGINT, 5.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 2.0)):
            alive = [(n, p) for n, p in self.children.items() if p.poll() is None]
            if not alive:
                break
            for n, p in alive:
                with contextlib.suppress(ProcessLookupError):
                    p.send_signal(sig)
                    self._stop_signal_used[n] = sig.name
            deadline = time.monotonic() + grace
            while time.monotonic() < deadline and any(p.poll() is None for _n, p in alive):
                time.sleep(0.05)
        for p in self.children.values():
            if p.poll() is None:  # SIGKILL was sent: reap it
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(timeout=5.0)
        for log in self._logs:
            log.close()
        return {name: p.returncode for name, p in self.children.items()}

    def crashed(self, codes: dict[str, int | None]) -> dict[str, int | None]:
        """Nodes that died on their own before the stop began, or exited with the traceback code
        after a stop bringup began by itself (end of run, another node's crash, a stall).

        Exits caused by our stop signals are not crashes, nor is an error while shutting down; after
        a user's SIGINT/SIGTERM a node may be interrupted mid-import, which Python reports with a
        traceback, so there the traceback code does not count either (see shutdown_errors); nor does
        it while the graph was still starting (a node crashed at start-up, the others were stopped
        mid-import).
        """
        user_stop = self.stop_signal is not None
        return {
            n: c for n, c in codes.items()
            if n in self._exited_before_stop or (c == TRACEBACK_EXIT_CODE and not user_stop and self._graph_connected)
        }

    def shutdown_errors(self, codes: dict[str, int | None]) -> dict[str, int | None]:
        """Non-zero exits after our stop began that are not crashes (reported, not counted)."""
        crashed = self.crashed(codes)
        stopped_by = {-signal.SIGINT, -signal.SIGTERM, -signal.SIGKILL, 0, 130, 143}
        return {n: c for n, c in codes.items() if n not in crashed and c not in stopped_by}

    def _dead_child(self) -> tuple[str, int] | None:
        for name, p in self.children.items():
            code = p.poll()
            if code is not None:
                return name, code
        return None

    def log_tail(self, name: str, lines: int = 15) -> str:
        path = self.log_dir / f"{name}.log"
        if not path.exists():
            return ""
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])

    # ------------------------------------------------------------------ run

    def execute(self) -> dict:
        if self.options.engine == "batch":
            return self._execute_batch()
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        from auv_bringup.allow_list import ForeignReporter
        from auv_common.ros.graph_node import GraphNode
        from auv_common.ros.publisher_filter import PublisherFilter
        from auv_common.ros.recorder import BagRecorder

        env = ros_environment()
        os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "RMW_IMPLEMENTATION",
                                                *PROFILE_VARIABLES) if k in env})
        context = Context()
        rclpy.init(context=context, args=["bringup"], signal_handler_options=SignalHandlerOptions.NO)
        node = GraphNode("bringup", context=context, start_parameter_services=False)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        recorder: BagRecorder | None = None
        outcome = {"ok": False, "error": None, "interrupted": False, "stall": None, "release_wall_time": None}
        wall_start = wall_run_start = time.monotonic()
        end_ns = round(self.options.sim_time * 1e9 / round(1e9 / self.options.control_rate)) * round(
            1e9 / self.options.control_rate
        )
        try:
            self.live = start_foxglove(self.options, self.processes(), self.namespaces())
            self._start_children(env)
            self._wait_for_graph(node, executor)
            self._graph_connected = True
            map_frame = self.params_values.get("simulator", {}).get("frames.map", "map")
            reporter = ForeignReporter(node, lambda: recorder.clock_ns if recorder is not None else 0)
            node.publisher_filter = PublisherFilter(node, self.graph_node_names(), on_foreign=reporter)
            recorder = open_recorder(BagRecorder, node, self.bag_dir, prefix_frames=not self.hosts_own_vehicle,
                                     map_frame=map_frame, publisher_filter=node.publisher_filter)
            if self.live is not None:
                self.live.attach_recorder(recorder)
            for topic, types in sorted(node.get_topic_names_and_types()):
                if node.count_publishers(topic) >= 1:  # not a subscribed-only input (the planner's mission/replace)
                    recorder.add_topic(topic, types[0])
            if self.live is not None:  # after the topics are chosen: its publishers are not the graph's
                self.live.attach_dds(context)
            status = LockstepStatus(node, self._status_names(), self.options.namespace)
            self.live_events.subscribe(node)
            # Another graph's node may be discovered only now (a busy machine): still refused before release.
            self._spin_until(executor, lambda: (self._graph_alone(node) and recorder.matched()
                                                and status.all_ready(executor)),
                             "every lockstep link to match", status.describe)
            self._unpause(node, executor)
            wall_run_start = time.monotonic()
            outcome["release_wall_time"] = round(wall_run_start - wall_start, 3)
            outcome["release_since_process_start"] = process_age_s()
            self._run_loop(executor, recorder, end_ns, status, outcome)
            outcome["ok"] = True
        except KeyboardInterrupt:
            outcome["interrupted"] = True
            outcome["error"] = "interrupted by the user"
        except GraphError as exc:
            outcome["error"] = str(exc)
            outcome["second_graph"] = isinstance(exc, SecondGraphError)
        finally:
            wall_end = time.monotonic()
            codes = self._stop_children()
            if recorder is not None:
                recorder.close()
                if outcome.get("second_graph"):
                    shutil.rmtree(self.bag_dir, ignore_errors=True)  # opened before the refusal, holds no flight
            if self.live is not None:
                self.live.close()
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=context)
            if self._domain_release is not None:
                self._domain_release()  # the domain is free again
        return self._summary(outcome, codes, recorder, wall_end - wall_run_start, wall_end - wall_start)

    def _execute_batch(self) -> dict:
        """The run on the batch engine: the same nodes, params files and recorder, on an in-process bus."""
        import traceback

        from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

        from auv_bringup.allow_list import ForeignReporter
        from auv_bringup.batch import BatchGraph, BatchStallError, NodeCrashError
        from auv_common.ros import transport
        from auv_common.ros.recorder import BagRecorder

        env = ros_environment()
        os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "RMW_IMPLEMENTATION",
                                                *PROFILE_VARIABLES) if k in env})
        graph = BatchGraph(self.processes(), self._params_files(), self.log_dir)
        recorder: BagRecorder | None = None
        bringup = None
        outcome = {"ok": False, "error": None, "interrupted": False, "stall": None, "release_wall_time": None}
        # Every node's exit figure as in the multi-process graph: 0, or the traceback code for the one that crashed.
        codes: dict[str, int | None] = {label: 0 for label, _m, _ns in self.processes()}
        wall_start = wall_run_start = time.monotonic()
        step_ns = round(1e9 / self.options.control_rate)
        end_ns = round(self.options.sim_time * 1e9 / step_ns) * step_ns
        try:
            self.live = start_foxglove(self.options, self.processes(), self.namespaces())
            graph.start_rclpy()
            try:
                graph.build()
            except (ValueError, InvalidParameterValueException, InvalidParameterTypeException) as exc:
                codes = {BATCH_LABEL: 2}
                raise GraphError(f"start-up failed: {exc}") from exc
            self._graph_connected = True
            bringup = graph.make_node("bringup")
            graph.bus.graph_nodes = frozenset(self.graph_node_names())
            graph.bus.on_foreign = ForeignReporter(bringup, lambda: recorder.clock_ns if recorder is not None else 0)
            self.live_events.subscribe(bringup)
            map_frame = self.params_values.get("simulator", {}).get("frames.map", "map")
            with transport.use(graph.bus):
                recorder = open_recorder(BagRecorder, bringup, self.bag_dir, prefix_frames=not self.hosts_own_vehicle,
                                         map_frame=map_frame)
                if self.live is not None:
                    self.live.attach_recorder(recorder)
                for topic, types in sorted(bringup.get_topic_names_and_types()):
                    if bringup.count_publishers(topic) >= 1:
                        recorder.add_topic(topic, types[0])
            if self.live is not None:
                self.live.attach_bus(graph)
            graph.release()
            wall_run_start = time.monotonic()
            outcome["release_wall_time"] = round(wall_run_start - wall_start, 3)
            outcome["release_since_process_start"] = process_age_s()
            self._batch_loop(graph, recorder, end_ns)
            outcome["ok"] = True
        except KeyboardInterrupt:
            outcome["interrupted"] = True
            outcome["error"] = "interrupted by the user"
        except GraphError as exc:
            outcome["error"] = str(exc)
        except BatchStallError as exc:
            outcome["stall"] = graph.waits()
            outcome["error"] = f"graph stalled at sim time {recorder.clock_ns / 1e9:.3f} s: {exc}"
        except NodeCrashError as exc:
            codes[exc.node] = TRACEBACK_EXIT_CODE
            self._exited_before_stop = {exc.node: TRACEBACK_EXIT_CODE}
            outcome["error"] = str(exc)
            (self.log_dir / f"{exc.node.replace('/', '_')}.log").write_text(
                "".join(traceback.format_exception(exc.original)))
        finally:
            wall_end = time.monotonic()
            if recorder is not None:
                recorder.close()
            if self.live is not None:
                self.live.close()
            graph.shutdown(extra_nodes=(bringup,) if bringup is not None else ())
        return self._summary(outcome, codes, recorder, wall_end - wall_run_start, wall_end - wall_start)

    def _batch_loop(self, graph, recorder, end_ns: int) -> None:  # noqa: ANN001
        """Deliver until every vehicle's final topic reached end_ns; progress bar and stop requests between slices."""
        from auv_common.stamps import NS_PER_S

        bar = None
        if self.options.progress:
            from tqdm import tqdm

            bar = tqdm(total=round(self.options.sim_time), unit="sim s", desc=self.options.name, mininterval=0.5)
            self.live_events.bar = bar
        finals = [recorder.topics[_t.resolve(_FINAL, ns)] for ns in self.namespaces()]
        shown = 0

        def on_slice() -> None:
            nonlocal shown
            self._raise_if_stop_requested()
            raise_if_recording_failed(recorder)
            if self.live is not None:
                self.live.poll()  # a Foxglove client's requests, on the bus's one thread
            self.sim_time_ns = recorder.clock_ns
            if bar is not None and recorder.clock_ns // NS_PER_S > shown:
                bar.update(recorder.clock_ns // NS_PER_S - shown)
                shown = recorder.clock_ns // NS_PER_S

        try:
            graph.run(lambda: min(final.last_ns for final in finals) >= end_ns, on_slice)
            self.sim_time_ns = recorder.clock_ns
        finally:
            if bar is not None:
                self.live_events.bar = None
                bar.close()

    def _spin_until(self, executor, condition, what: str, details=None) -> None:
        deadline = time.monotonic() + self.options.connect_timeout
        while not condition():
            self._check_children()
            if time.monotonic() > deadline:
                extra = f": {details()}" if details is not None else ""
                raise GraphError(f"timed out waiting for {what}{extra}")
            executor.spin_once(timeout_sec=0.05)



    def _check_children(self) -> None:
        self._raise_if_stop_requested()
        dead = self._dead_child()
        if dead:
            name, code = dead
            raise GraphError(f"node '{name}' exited with code {code}:\n{self.log_tail(name)}")

    def _graph_alone(self, node) -> bool:  # noqa: ANN001 - bringup's GraphNode
        """True, or SecondGraphError when a node of one of our names is on the domain twice."""
        expected = {(label.rpartition("/")[2], namespace) for label, _m, namespace in self.processes()}
        _refuse_a_second_graph(node.get_node_names_and_namespaces(),
                               expected | {(node.get_name(), node.get_namespace())})
        return True

    def _wait_for_graph(self, node, executor) -> None:
        expected = {(label.rpartition("/")[2], namespace) for label, _m, namespace in self.processes()}
        recorded = [t for ns, member in self._members_by_namespace()
                    for t in recorded_topics(ns, member.optional_topics())]

        def connected() -> bool:
            nodes = node.get_node_names_and_namespaces()
            _refuse_a_second_graph(nodes, expected | {(node.get_name(), node.get_namespace())})
            if not expected <= set(nodes):
                return False
            names = {t for t, _ in node.get_topic_names_and_types()}
            return all(t in names and node.count_publishers(t) >= 1 for t in recorded)

        self._spin_until(executor, connected, "all five nodes and every recorded topic")

    def _unpause(self, node, executor) -> None:
        from rclpy.parameter import Parameter
        from rclpy.parameter_client import AsyncParameterClient

        client = AsyncParameterClient(node, self.node_name("simulator"))
        if not client.wait_for_services(timeout_sec=self.options.connect_timeout):
            raise GraphError("simulator parameter service not available")
        future = client.set_parameters([Parameter("paused", Parameter.Type.BOOL, False)])
        self._spin_until(executor, future.done, "the simulator to accept paused:=false")
        result = future.result().results[0]
        if not result.successful:
            raise GraphError(f"simulator refused to start: {result.reason}")

    def _run_loop(self, executor, recorder, end_ns: int, status: LockstepStatus, outcome: dict) -> None:
        from auv_common.stamps import NS_PER_S

        bar = None
        if self.options.progress:
            from tqdm import tqdm

            bar = tqdm(total=round(self.options.sim_time), unit="sim s", desc=self.options.name, mininterval=0.5)
            self.live_events.bar = bar
        finals = [recorder.topics[_t.resolve(_FINAL, ns)] for ns in self.namespaces()]
        last_progress = (recorder.total(), time.monotonic())
        shown = 0

        def running() -> bool:
            if self.options.free_running:  # nothing waits for the thrusters: the run ends on sim time
                return recorder.clock_ns < end_ns
            return min(final.last_ns for final in finals) < end_ns

        try:
            while running():
                recorder.spin_once(timeout_sec=0.02)
                raise_if_recording_failed(recorder)
                self.live_events.poll()
                self._check_children()
                total = recorder.total()
                now = time.monotonic()
                if total != last_progress[0]:
                    last_progress = (total, now)
                elif now - last_progress[1] > self.options.stall_timeout:
                    waits = status.waits(executor)
                    outcome["stall"] = waits
                    report_stall(recorder, waits)
                    self._drain(executor, recorder)
                    described = "; ".join(f"{n} waits for {w}" for n, w in waits.items())
                    raise GraphError(f"graph stalled for {self.options.stall_timeout:g} s wall at sim time "
                                     f"{recorder.clock_ns / 1e9:.3f} s: {described}")
                self.sim_time_ns = recorder.clock_ns
                if bar is not None and recorder.clock_ns // NS_PER_S > shown:
                    bar.update(recorder.clock_ns // NS_PER_S - shown)
                    shown = recorder.clock_ns // NS_PER_S
            self._drain(executor, recorder)
        finally:
            if bar is not None:
                self.live_events.bar = None
                bar.close()

    @staticmethod
    def _drain(executor, recorder) -> None:
        """Take what is still in flight (final diagnostics) until the graph is quiet."""
        quiet_since, count = time.monotonic(), recorder.total()
        while time.monotonic() - quiet_since < 0.5:
            recorder.spin_once(timeout_sec=0.02)
            if recorder.total() != count:
                quiet_since, count = time.monotonic(), recorder.total()

    # ------------------------------------------------------------------ report

    def _summary(self, outcome: dict, codes: dict, recorder, wall_run: float, wall_total: float) -> dict:
        from auv_bringup.run_report import run_events

        # the summary's shape: a run of its own vehicle is flat (as always), a fleet's names its file
        head = {
            "scenario": self.options.scenario,
            "vehicle": self.vehicle.name,
            "mission": self.mission.name,
        } if self.hosts_own_vehicle else {"fleet": self.options.fleet}
        summary: dict = {
            "run": self.options.name,
            **head,
            "controller": self.options.controller,
            "seed": self.options.seed,
            **({"namespace": "/" + self.namespaces()[0]} if self.hosts_own_vehicle else {}),
            "mode": "free_running" if self.options.free_running else "lockstep",
            "engine": self.options.engine,
            **({"composed": True} if self.options.composed else {}),
            "exit_codes": codes,
            "error": outcome["error"],
            "release_wall_time": outcome["release_wall_time"],
            "release_since_process_start": outcome.get("release_since_process_start"),
        }
        if outcome["stall"]:
            summary["stall"] = outcome["stall"]
        if self.stop_signal is not None:
            summary["signal"] = signal.Signals(self.stop_signal).name
            if outcome["interrupted"]:
                summary["error"] = f"stopped by {summary['signal']}"
        summary["stop_signals"] = dict(self._stop_signal_used)
        summary["pids"] = {name: p.pid for name, p in self.children.items()}
        summary["config"] = str(self.config_dir)
        crashed = self.crashed(codes)
        summary["shutdown_errors"] = self.shutdown_errors(codes)
        for name, line in fatal_signal_lines(summary["shutdown_errors"], self.log_dir).items():
            print(f"{name}: {line}", file=sys.stderr, flush=True)
        if recorder is not None and recorder.failure is not None:  # the bag is not finalised: no figures
            summary["error"] = f"recording failed: {recorder.failure}"
            summary["recording_failed"] = recorder.failure
            summary["recover"] = f"auv bag recover {self.run_dir}"
        elif recorder is not None and recorder.total() > 0:
            report = self._report()
            summary.update(report)
            summary.update(run_events(self.bag_dir))
            sim = report.get("sim_time", 0.0)
            summary["wall_time"] = round(wall_run, 3)
            summary["wall_time_total"] = round(wall_total, 3)
            summary["real_time_factor"] = round(sim / wall_run, 2) if wall_run > 0 else None  # achieved
            if self.options.free_running:  # the world follows the loop: a late graph achieves less than asked
                summary["real_time_factor_requested"] = float(self.options.real_time_factor)
            summary["bag"] = str(self.bag_dir) if self.options.record else None
        completed = summary.get("mission_status") == "completed"
        summary["crashed_nodes"] = crashed
        failed_monitors = monitor_failures(summary)
        if failed_monitors:
            summary["failed_monitors"] = failed_monitors
        summary["ok"] = bool(outcome["ok"] and completed and not crashed and not failed_monitors)
        if self.options.record and self.options.report and summary.get("bag"):
            self._write_report(summary)
        if not self.options.record:
            shutil.rmtree(self.bag_dir.parent, ignore_errors=True)
        try:
            (self.run_dir / "summary.yaml").write_text(yaml.safe_dump(summary, sort_keys=False))
        except OSError as exc:  # the disk the bag filled, or a read-only run folder: no torn summary left
            with contextlib.suppress(OSError):
                (self.run_dir / "summary.yaml").unlink(missing_ok=True)
            summary["summary_error"] = f"{(exc.strerror or str(exc)).lower()} (summary.yaml)"
        return summary

    def _write_report(self, summary: dict) -> None:
        """report.html + metrics.json in the run folder (a fleet: reports/<ns>/ per vehicle); the summary
        gains `report` (the page's path). A report that cannot be drawn is noted, never fails the run."""
        from auv_bringup.report import REPORT_FILE, write_report

        run_figures = {k: summary.get(k) for k in ("run", "vehicle", "mission", "controller", "seed", "mode", "ok",
                                                     "error", "wall_time", "real_time_factor") if k in summary}
        try:
            for ns, member in self.members.items():
                folder = self.run_dir if self.hosts_own_vehicle else self.run_dir / "reports" / ns
                title = f"AUV run report: {self.options.name}" + ("" if self.hosts_own_vehicle else f", {ns}")
                metrics = write_report(self.bag_dir, folder, member.mission, namespace=member.options.namespace,
                                       run_figures={**run_figures, "vehicle": member.vehicle.name,
                                                    "mission": member.mission.name},
                                       title=title, vehicle=member.vehicle)
                if self.hosts_own_vehicle:  # the report's own figures join a flat summary
                    for key, value in metrics.items():
                        summary.setdefault(key, value)
            summary["report"] = str(self.run_dir / (REPORT_FILE if self.hosts_own_vehicle else "reports"))
        except Exception as exc:  # noqa: BLE001 - a figure problem must not lose the run's summary
            summary["report_error"] = f"{type(exc).__name__}: {exc}"

    def _report(self) -> dict:
        """Each vehicle's figures from the bag: a run of its own vehicle has them flat (as always); a fleet
        as `vehicles: {ns: {...}}`, mission_status 'completed' only if every vehicle completed."""
        from auv_bringup.run_report import analyse_bag

        reports = {ns: analyse_bag(self.bag_dir, member.mission, namespace=member.options.namespace)
                   for ns, member in self.members.items()}
        if self.hosts_own_vehicle:
            return next(iter(reports.values()))
        vehicles: dict[str, dict] = {}
        counts: dict = {}
        for ns, report in reports.items():
            member = self.members[ns]
            counts = report.pop("message_counts")
            vehicles[ns] = {"scenario": member.options.scenario, "vehicle": member.vehicle.name,
                            "mission": member.mission.name, **report}
        unfinished = [f"{ns}: {v['mission_status']}" for ns, v in vehicles.items()
                      if v["mission_status"] != "completed"]
        return {
            "message_counts": counts,
            "sim_time": min(v.get("sim_time", 0.0) for v in vehicles.values()),
            "mission_status": "completed" if not unfinished else "; ".join(unfinished),
            "vehicles": vehicles,
        }
