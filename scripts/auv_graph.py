"""Process supervision for the AUV graph: start, connect, record, run, stop, report.

Used by `bringup.py` (users), the integration tests and the benchmark, so all three run the
graph exactly the same way.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
NODES = (
    ("simulator", "auv_dynamics.simulator_node"),
    ("thrusters", "auv_control.thruster_node"),
    ("estimator", "auv_estimation.estimator_node"),
    ("planner", "auv_guidance.planner_node"),
    ("controller", "auv_control.controller_node"),
)
PACKAGE_PARAMS = (REPO / "ros_ws/src/auv_control/config/controller.yaml",)
CONTRACT_TOPICS = (
    "/clock",
    "/auv/ground_truth/odometry",
    "/auv/imu/data",
    "/auv/dvl/twist",
    "/auv/pressure",
    "/auv/usbl/pose",
    "/auv/gps/fix",
    "/auv/odometry/filtered",
    "/auv/mission/path",
    "/auv/guidance/reference",
    "/auv/control/wrench",
    "/auv/actuators/command",
    "/auv/actuators/state",
    "/diagnostics",
)
FINAL_TOPIC = "/auv/actuators/state"
SENSOR_TOPICS = ("/auv/imu/data", "/auv/dvl/twist", "/auv/pressure", "/auv/usbl/pose", "/auv/gps/fix")
# Who consumes each lockstep topic (besides the recorder): a publisher is matched when it sees them all.
LOCKSTEP_CONSUMERS = {
    **dict.fromkeys(SENSOR_TOPICS, ("estimator",)),
    "/auv/sim/step": ("estimator",),
    "/auv/odometry/filtered": ("planner", "controller"),
    "/auv/guidance/reference": ("controller",),
    "/auv/control/wrench": ("thrusters",),
    "/auv/actuators/state": ("simulator",),
}
TORPEDO_CONSUMERS = {"/auv/odometry/filtered": ("planner", "controller", "thrusters")}


class GraphError(RuntimeError):
    """The run cannot start (bad input) or had to stop (crash, stall)."""


@dataclass
class RunOptions:
    scenario: str | None = None
    vehicle: str = "ibubble"
    mission: str = "default_survey"
    controller: str = "pid"
    sim_time: float = 160.0
    seed: int = 1
    name: str = "run"
    runs_dir: Path = REPO / "runs"
    record: bool = True
    params_files: list[Path] = field(default_factory=list)
    control_rate: float = 10.0
    physics_rate: float = 100.0
    initial_pose: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    current: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    stall_timeout: float = 30.0
    progress: bool = True
    connect_timeout: float = 60.0
    extra_parameters: dict[str, dict] = field(default_factory=dict)


def scenario_defaults(name_or_path: str) -> dict:
    """Run options a scenario file sets (vehicle, mission, start, duration, seed, rates)."""
    from auv_dynamics.config import ConfigError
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


def ros_environment(domain_id: int | None = None) -> dict[str, str]:
    """The child environment: DDS on loopback only, on our own domain."""
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    return env


class LockstepStatus:
    """Bringup's view of every node's `~/lockstep_status` (std_srvs/Trigger): ready, or what it waits for."""

    def __init__(self, node, names: list[str]) -> None:
        from std_srvs.srv import Trigger

        self._request = Trigger.Request
        self.clients = {name: node.create_client(Trigger, f"/{name}/lockstep_status") for name in names}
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

    from auv_dynamics.ros_common import LOCKSTEP_QOS, time_msg

    pub = recorder.node.create_publisher(DiagnosticArray, "/diagnostics", LOCKSTEP_QOS)
    msg = DiagnosticArray()
    msg.header.stamp = time_msg(recorder.clock_ns)
    msg.status = [DiagnosticStatus(level=DiagnosticStatus.ERROR, name="bringup", message="graph stalled",
                                   hardware_id="bringup",
                                   values=[KeyValue(key=n, value=w) for n, w in waits.items()])]
    pub.publish(msg)


class GraphRun:
    """One supervised run of the graph. Construction validates every input file."""

    def __init__(self, options: RunOptions) -> None:
        from auv_control.laws import CONTROL_LAWS
        from auv_dynamics.config import ConfigError
        from auv_dynamics.vehicle import load_vehicle, vehicle_file
        from auv_guidance.mission import load_mission, mission_file

        self.options = options
        try:
            self.vehicle_path = vehicle_file(options.vehicle).resolve()
            self.vehicle = load_vehicle(self.vehicle_path)
            self.mission_path = mission_file(options.mission).resolve()
            self.mission = load_mission(self.mission_path)
        except (ConfigError, FileNotFoundError) as exc:
            raise GraphError(str(exc)) from exc
        if options.controller not in CONTROL_LAWS:
            raise GraphError(f"--controller: unknown control law '{options.controller}', known: {sorted(CONTROL_LAWS)}")
        if options.sim_time <= 0.0:
            raise GraphError(f"--sim-time must be > 0, got {options.sim_time}")
        for extra in options.params_files:
            if not Path(extra).is_file():
                raise GraphError(f"--params-file {extra}: no such file")
        self.run_dir = Path(options.runs_dir) / options.name
        if self.run_dir.exists() and any(self.run_dir.iterdir()):
            raise GraphError(f"run folder {self.run_dir} already exists; pick another --name")
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.bag_dir = self.run_dir / "bag" if options.record else Path(tempfile.mkdtemp(prefix="auv_bag_")) / "bag"
        self.log_dir = self.run_dir / "logs"
        self.log_dir.mkdir(exist_ok=True)
        self.children: dict[str, subprocess.Popen] = {}
        self.sim_time_ns = 0  # last /clock the recorder saw: progress, for the bar and for tests
        self._logs: list = []

    # ------------------------------------------------------------------ parameters

    def expected_subscribers(self) -> list[str]:
        """`topic=count` for every lockstep topic: its consumer nodes plus the recorder."""
        from auv_dynamics.nps_auv2 import NpsAuv2Params

        consumers = dict(LOCKSTEP_CONSUMERS)
        if isinstance(self.vehicle, NpsAuv2Params):
            consumers.update(TORPEDO_CONSUMERS)
        counts = {topic: len(nodes) + 1 for topic, nodes in consumers.items()}
        for topic in CONTRACT_TOPICS:
            counts.setdefault(topic, 1)
        return [f"{topic}={n}" for topic, n in sorted(counts.items())]

    def parameters(self) -> dict:
        o = self.options
        expected = self.expected_subscribers()
        # Fresh values per node: a shared list would be written as a YAML alias, which rcl refuses.
        lockstep = {"control_rate": float(o.control_rate)}
        sim_time = {"use_sim_time": True, **lockstep}
        params = {
            "simulator": {
                "vehicle": str(self.vehicle_path),
                "seed": o.seed,
                "control_rate": float(o.control_rate),
                "physics_rate": float(o.physics_rate),
                "duration": float(o.sim_time),
                "paused": True,
                "initial_pose": [float(v) for v in o.initial_pose],
                "current": [float(v) for v in o.current],
                "scenario": o.scenario or "",
                **lockstep,
            },
            "thrusters": {"vehicle": str(self.vehicle_path), **sim_time,
                          "scenario": o.scenario or ""},  # its faults.thrusters reported_after schedule
            "estimator": {"vehicle": str(self.vehicle_path), **sim_time},
            "planner": {"mission": str(self.mission_path), **sim_time},
            "controller": {"controller": o.controller, **sim_time},
        }
        for values in params.values():
            values["lockstep.expected_subscribers"] = list(expected)
        for node, extra in o.extra_parameters.items():
            params.setdefault(node, {}).update(extra)
        return {node: {"ros__parameters": values} for node, values in params.items()}

    def _params_files(self) -> list[Path]:
        generated = self.run_dir / "params.yaml"
        generated.write_text(yaml.safe_dump(self.parameters(), sort_keys=True))
        return [*[p for p in PACKAGE_PARAMS if p.is_file()], generated, *self.options.params_files]

    # ------------------------------------------------------------------ processes

    def _start_children(self, env: dict[str, str]) -> None:
        files = self._params_files()
        for name, module in NODES:
            cmd = [sys.executable, "-m", module, "--ros-args", "-r", f"__node:={name}"]
            for f in files:
                cmd += ["--params-file", str(f)]
            log = open(self.log_dir / f"{name}.log", "w")  # noqa: SIM115 - closed in _stop_children
            self._logs.append(log)
            self.children[name] = subprocess.Popen(
                cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True, cwd=str(REPO)
            )

    def _stop_children(self) -> dict[str, int | None]:
        """SIGINT, then SIGTERM, then SIGKILL, each only to our own child pids."""
        for sig, grace in ((signal.SIGINT, 5.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 2.0)):
            alive = [p for p in self.children.values() if p.poll() is None]
            if not alive:
                break
            for p in alive:
                with contextlib.suppress(ProcessLookupError):
                    p.send_signal(sig)
            deadline = time.monotonic() + grace
            while time.monotonic() < deadline and any(p.poll() is None for p in alive):
                time.sleep(0.05)
        for log in self._logs:
            log.close()
        return {name: p.returncode for name, p in self.children.items()}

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
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        from auv_dynamics.recorder import BagRecorder

        env = ros_environment()
        os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "RMW_IMPLEMENTATION")})
        context = Context()
        rclpy.init(context=context, args=["bringup"])
        node = rclpy.create_node("bringup", context=context, start_parameter_services=False)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        recorder: BagRecorder | None = None
        outcome = {"ok": False, "error": None, "interrupted": False, "stall": None, "release_wall_time": None}
        wall_start = wall_run_start = time.monotonic()
        end_ns = round(self.options.sim_time * 1e9 / round(1e9 / self.options.control_rate)) * round(
            1e9 / self.options.control_rate
        )
        try:
            self._start_children(env)
            self._wait_for_graph(node, executor)
            recorder = BagRecorder(node, self.bag_dir)
            for topic, types in sorted(node.get_topic_names_and_types()):
                recorder.add_topic(topic, types[0])
            status = LockstepStatus(node, [name for name, _ in NODES])
            self._spin_until(executor, lambda: recorder.matched() and status.all_ready(executor),
                             "every lockstep link to match", status.describe)
            self._unpause(node, executor)
            wall_run_start = time.monotonic()
            outcome["release_wall_time"] = round(wall_run_start - wall_start, 3)
            self._run_loop(executor, recorder, end_ns, status, outcome)
            outcome["ok"] = True
        except KeyboardInterrupt:
            outcome["interrupted"] = True
            outcome["error"] = "interrupted by the user"
        except GraphError as exc:
            outcome["error"] = str(exc)
        finally:
            wall_end = time.monotonic()
            codes = self._stop_children()
            if recorder is not None:
                recorder.close()
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=context)
        return self._summary(outcome, codes, recorder, wall_end - wall_run_start, wall_end - wall_start)

    def _spin_until(self, executor, condition, what: str, details=None) -> None:
        deadline = time.monotonic() + self.options.connect_timeout
        while not condition():
            self._check_children()
            if time.monotonic() > deadline:
                extra = f": {details()}" if details is not None else ""
                raise GraphError(f"timed out waiting for {what}{extra}")
            executor.spin_once(timeout_sec=0.05)

    def _check_children(self) -> None:
        dead = self._dead_child()
        if dead:
            name, code = dead
            raise GraphError(f"node '{name}' exited with code {code}:\n{self.log_tail(name)}")

    def _wait_for_graph(self, node, executor) -> None:
        expected = {name for name, _ in NODES}

        def connected() -> bool:
            names = {n for n, _ns in node.get_node_names_and_namespaces()}
            if not expected <= names:
                return False
            topics = {t for t, _ in node.get_topic_names_and_types()}
            return all(t in topics and node.count_publishers(t) >= 1 for t in CONTRACT_TOPICS)

        self._spin_until(executor, connected, "all five nodes and the contract topics")

    def _unpause(self, node, executor) -> None:
        from rclpy.parameter import Parameter
        from rclpy.parameter_client import AsyncParameterClient

        client = AsyncParameterClient(node, "simulator")
        if not client.wait_for_services(timeout_sec=self.options.connect_timeout):
            raise GraphError("simulator parameter service not available")
        future = client.set_parameters([Parameter("paused", Parameter.Type.BOOL, False)])
        self._spin_until(executor, future.done, "the simulator to accept paused:=false")
        result = future.result().results[0]
        if not result.successful:
            raise GraphError(f"simulator refused to start: {result.reason}")

    def _run_loop(self, executor, recorder, end_ns: int, status: LockstepStatus, outcome: dict) -> None:
        bar = None
        if self.options.progress:
            from tqdm import tqdm

            bar = tqdm(total=round(self.options.sim_time), unit="sim s", desc=self.options.name, mininterval=0.5)
        final = recorder.topics[FINAL_TOPIC]
        last_progress = (recorder.total(), time.monotonic())
        shown = 0
        try:
            while final.last_ns < end_ns:
                executor.spin_once(timeout_sec=0.02)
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
                if bar is not None and recorder.clock_ns // 1_000_000_000 > shown:
                    bar.update(recorder.clock_ns // 1_000_000_000 - shown)
                    shown = recorder.clock_ns // 1_000_000_000
            self._drain(executor, recorder)
        finally:
            if bar is not None:
                bar.close()

    @staticmethod
    def _drain(executor, recorder) -> None:
        """Take what is still in flight (final diagnostics) until the graph is quiet."""
        quiet_since, count = time.monotonic(), recorder.total()
        while time.monotonic() - quiet_since < 0.5:
            executor.spin_once(timeout_sec=0.02)
            if recorder.total() != count:
                quiet_since, count = time.monotonic(), recorder.total()

    # ------------------------------------------------------------------ report

    def _summary(self, outcome: dict, codes: dict, recorder, wall_run: float, wall_total: float) -> dict:
        from auv_guidance.run_report import analyse_bag

        summary: dict = {
            "run": self.options.name,
            "scenario": self.options.scenario,
            "vehicle": self.vehicle.name,
            "mission": self.mission.name,
            "controller": self.options.controller,
            "seed": self.options.seed,
            "exit_codes": codes,
            "error": outcome["error"],
            "release_wall_time": outcome["release_wall_time"],
        }
        if outcome["stall"]:
            summary["stall"] = outcome["stall"]
        crashed = {n: c for n, c in codes.items() if c not in (0, None, -signal.SIGINT)}
        if recorder is not None and recorder.total() > 0:
            report = analyse_bag(self.bag_dir, self.mission)
            summary.update(report)
            sim = report.get("sim_time", 0.0)
            summary["wall_time"] = round(wall_run, 3)
            summary["wall_time_total"] = round(wall_total, 3)
            summary["real_time_factor"] = round(sim / wall_run, 2) if wall_run > 0 else None
            summary["bag"] = str(self.bag_dir) if self.options.record else None
        completed = summary.get("mission_status") == "completed"
        summary["crashed_nodes"] = crashed
        summary["ok"] = bool(outcome["ok"] and completed and not crashed)
        if not self.options.record:
            shutil.rmtree(self.bag_dir.parent, ignore_errors=True)
        (self.run_dir / "summary.yaml").write_text(yaml.safe_dump(summary, sort_keys=False))
        return summary
