"""Simulator node: owns /clock, advances physics in lockstep with the control graph, for a list of vehicles.

Each control step k it publishes the sensor samples of (t_{k-1}, t_k], the ground truth, a step
manifest (the stamps of the samples that went out for each sensor, keyed by sensor: imu, dvl, ...)
and /clock = t_k, then waits for `actuators/state` stamped t_k before integrating to t_{k+1}.
Topic names are relative (auv_common.topics), so they live in the namespace bringup starts the
node in (`/auv`); frame ids are the read-only `frames.map` / `frames.base_link` parameters. Results therefore
never depend on machine speed or message scheduling. A state with another stamp (stale,
duplicate, injected) is refused and counted on /diagnostics; a NaN one is refused and, if no valid
one follows within the lockstep grace, the last good actuators are held for the step.

The node hosts a list of vehicles; a single run is a list of one. With `vehicles` empty (the
default) that one vehicle is the node's own: it lives in the node's namespace (`/auv/simulator`,
relative topics, the run's seed, unprefixed diagnostics), from `scenario` (or `vehicle`,
`initial_pose`, `current`). A fleet gives `vehicles` (namespaces) and `scenarios` (one each):
bringup starts the node as `/simulator`, each vehicle gets its own `Simulator` core seeded with
`auv_common.seeds.vehicle_seed(seed, namespace)`, its topics as absolute names under its namespace
(`/<ns>/imu/data`, ..., `/<ns>/sim/step`, subscribed `/<ns>/actuators/state`) and its diagnostics
keys prefixed `<ns>.`. Lockstep: one StepJoin over every vehicle's `actuators/state`; step t_k is
answered only when each has arrived, then every vehicle integrates to t_{k+1} and publishes its
samples, truth and manifest (in the order of `vehicles`), and finally the one `/clock = t_{k+1}`.
Free-running flies one vehicle only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock as RclpyClock
from rclpy.clock import ClockType
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState, NavSatFix, NavSatStatus

from auv_common import frames, topics
from auv_common.actuation import JOINT_FIELD, wire_value
from auv_common.finite import non_finite_fields
from auv_common.lockstep import MANIFEST_STATUS, StepJoin, encode_manifest
from auv_common.nav_types import NavState
from auv_common.parameters import ParamSpec, spec_table
from auv_common.ros.conversions import nav_state_to_odometry, time_msg
from auv_common.ros.diagnostics import Diagnostics, key_values
from auv_common.ros.fast_messages import new
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.lockstep_port import LockstepPort
from auv_common.ros.node_main import run_node
from auv_common.ros.parameters import (
    check_against_specs,
    declare_from_specs,
    frame_ids,
    guard_live_parameters,
    spec_values,
)
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.rotations import quaternion_from_euler
from auv_common.samples import DvlSample, GpsSample, ImuSample, PressureSample, UsblSample, WaterTrackSample
from auv_common.seeds import vehicle_seed
from auv_common.stamp_order import ForwardStamps
from auv_common.stamps import stamp_to_ns
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_dynamics.environment import ConstantCurrent
from auv_dynamics.models import VehicleModel
from auv_dynamics.pacing import LoopLead, RealTimePacer
from auv_dynamics.parameters import SIMULATOR_PARAMETERS
from auv_dynamics.scenario import load_scenario, scenario_file
from auv_dynamics.simulator import Disturbances, SimClock, Simulator, disturbances_from_scenario

NOT_MEASURED = -1.0  # REP/sensor_msgs convention: a covariance of -1 marks an absent quantity
# Which JointState array carries each actuator kind's value: thrust (N) is an effort, a fin
# deflection (rad) a position, a propeller's shaft speed a velocity (rad/s by ROS convention).
HOSTED_VEHICLES_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("vehicles", [], "Namespaces of the vehicles the simulator hosts (a fleet), in order; empty: "
              "one vehicle, the node's own, in the node's namespace.", type="string_array", read_only=True),
    ParamSpec("scenarios", [], "Scenario YAML of each vehicle of `vehicles` (same order).",
              type="string_array", read_only=True),
)
NODE_PARAMETERS = (*SIMULATOR_PARAMETERS, *HOSTED_VEHICLES_PARAMETERS)
SIMULATOR_SPECS = spec_table(NODE_PARAMETERS)
SENSOR_TYPES = {"imu": Imu, "dvl": TwistWithCovarianceStamped, "dvl_water": TwistWithCovarianceStamped,
                "pressure": FluidPressure, "usbl": PoseWithCovarianceStamped, "gps": NavSatFix}


def unpublished_reason(sample: object) -> str | None:
    """The diagnostics counter of a sample a real driver would not publish (no velocity), else None."""
    if isinstance(sample, DvlSample) and not sample.bottom_lock:
        return "dvl_no_bottom_lock"
    if isinstance(sample, WaterTrackSample) and not sample.valid:
        return "dvl_water_invalid"
    return None


def sensor_publishers(port: LockstepPort, configured: object, namespace: str | None = None) -> dict:
    """Sensor key -> publisher for every key the vehicle puts on the wire (topics.flown_sensor_keys)."""
    return {key: port.publisher(SENSOR_TYPES[key], topics.SENSOR_TOPICS[key] if namespace is None
                                else topics.resolve(topics.SENSOR_TOPICS[key], namespace))
            for key in topics.flown_sensor_keys(configured)}


def _diag9(var: np.ndarray) -> np.ndarray:
    m = np.zeros((3, 3))
    np.fill_diagonal(m, var)
    return m.reshape(-1)  # the field's setter copies it into its own float64 array


def _diag36(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    m = np.zeros((6, 6))
    np.fill_diagonal(m, np.concatenate([first, second]))
    return m.reshape(-1)


def _set_vec(target, v: np.ndarray) -> None:
    target.x, target.y, target.z = (float(c) for c in v)


def actuators_from_joint_state(model: VehicleModel, msg: JointState) -> tuple[np.ndarray | None, str]:
    """(vector in model.actuator_names order: thrust N, fin rad, propeller rpm; "") or (None, problem).

    Each actuator is looked up by name in the array its kind uses (JOINT_FIELD); a missing name,
    an array that is not one value per name, or any non-finite number rejects the whole message.
    """
    bad = non_finite_fields(msg)
    if bad:
        return None, f"non-finite {', '.join(bad[:3])}"
    index = {name: i for i, name in enumerate(msg.name)}
    values: list[float] = []
    missing: list[str] = []
    for name, kind in zip(model.actuator_names, model.actuator_kinds, strict=True):
        field = JOINT_FIELD[kind]
        array = getattr(msg, field)
        if name not in index or len(array) != len(msg.name):
            missing.append(f"{name}.{field}")
            continue
        value = float(array[index[name]])
        values.append(wire_value(kind, value))
    if missing:
        return None, f"missing actuators {missing}"
    return np.array(values, dtype=float), ""


PAUSED_AFTER_START = ("'paused' is refused: the simulator has started and 'paused' only holds its start; "
                      "pause the mission through the planner's ~/pause instead")
CLOCK_RESEND_NS = 100_000_000  # free-running: a wait for the loop this long (wall) re-sends /clock


@dataclass
class HostedVehicle:
    """One vehicle the simulator hosts: its core, its topics and its diagnostics names.

    namespace None: the node's own vehicle (relative topics, keys and events as they are); else
    absolute topics under /<namespace>, keys `<namespace>.<key>`, events `<namespace>: <text>`.
    """

    namespace: str | None
    sim: Simulator
    state_topic: str
    truth_pub: object = None
    step_pub: object = None
    sensor_pubs: dict = field(default_factory=dict)
    dvl_lost: int = 0
    unpublished: dict = field(default_factory=lambda: {"dvl_no_bottom_lock": 0})

    def topic(self, relative: str) -> str:
        return relative if self.namespace is None else topics.resolve(relative, self.namespace)

    def key(self, name: str) -> str:
        return name if self.namespace is None else f"{self.namespace}.{name}"

    def event_text(self, text: str) -> str:
        return text if self.namespace is None else f"{self.namespace}: {text}"


class SimulatorNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("simulator")
        declare_from_specs(self, NODE_PARAMETERS)

        seed = int(self.get_parameter("seed").value)
        clock = SimClock.from_rates(self.get_parameter("control_rate").value, self.get_parameter("physics_rate").value)
        duration = float(self.get_parameter("duration").value)
        self.last_step = math.inf if duration <= 0.0 else round(duration * 1e9 / clock.step_ns)

        self.diagnostics = Diagnostics(self)
        self.port = LockstepPort(self, self.diagnostics)
        if self.port.step_ns != clock.step_ns:
            raise ValueError("parameter 'control_rate' gives a step that the physics clock cannot keep")
        self.map_frame, self.base_frame = frame_ids(self)
        self.clock_pub = self.port.publisher(Clock, topics.CLOCK)
        self.vehicles: list[HostedVehicle] = []
        for namespace, sim, origin in self._vehicle_cores(seed, clock):
            self._host(namespace, sim)
            self.get_logger().info(origin)
        self.sim = self.vehicles[0].sim  # the shared clock: every core steps on the same grid
        self.vehicle = self.sim.vehicle
        self.origin = self.vehicle.geodetic_origin
        self.join = StepJoin(tuple(v.state_topic for v in self.vehicles), clock.step_ns)
        self.port.waiting_for = self._waiting_for
        guard_live_parameters(self, self._on_set_parameters)

        self.started = False
        self.finished = False
        self.free_running = bool(self.get_parameter("free_running").value)
        if self.free_running:
            if len(self.vehicles) != 1:
                raise ValueError("parameter 'free_running': one vehicle only (a fleet flies in lockstep)")
            self._init_free_running()
        # Start gate on the wall clock: only decides *when* step 0 goes out, never what it holds.
        self._start_timer = self.create_timer(0.05, self._try_start)
        hosted = "" if self.vehicles[0].namespace is None else (
            f"{len(self.vehicles)} vehicles {[v.namespace for v in self.vehicles]}, ")
        self.get_logger().info(f"{hosted}control {clock.step_ns / 1e6:g} ms, {clock.substeps} physics steps each, "
                               f"seed {seed}")

    def _vehicle_cores(self, seed: int, clock: SimClock) -> list[tuple[str | None, Simulator, str]]:
        """(namespace or None, core, a log line) of each hosted vehicle: the `vehicles` list, else the node's own."""
        namespaces = [topics.check_namespace(n) for n in self.get_parameter("vehicles").value]
        scenarios = list(self.get_parameter("scenarios").value)
        if not namespaces:
            if scenarios:
                raise ValueError("parameter 'scenarios' is given without 'vehicles' (use 'scenario' for one vehicle)")
            return [self._own_vehicle(seed, clock)]
        if len(scenarios) != len(namespaces) or len(set(namespaces)) != len(namespaces):
            raise ValueError(f"parameters 'vehicles' {namespaces} and 'scenarios' must be unique namespaces with "
                             f"one scenario each ({len(scenarios)} given)")
        cores = []
        for ns, name in zip(namespaces, scenarios, strict=True):
            scenario = load_scenario(scenario_file(name))
            own_seed = vehicle_seed(seed, ns)
            sim = Simulator(scenario.plant(), clock, own_seed, scenario.initial_nav_state(),
                            disturbances_from_scenario(scenario, own_seed))
            origin = f"/{ns}: vehicle '{sim.vehicle.name}' from {Path(scenario.source)}, seed {own_seed}"
            cores.append((ns, sim, origin))
        return cores

    def _own_vehicle(self, seed: int, clock: SimClock) -> tuple[None, Simulator, str]:
        """The node's own vehicle: from `scenario`, else from `vehicle`, `initial_pose` and `current`."""
        scenario_name = str(self.get_parameter("scenario").value)
        if scenario_name:
            scenario = load_scenario(scenario_file(scenario_name))
            path = Path(scenario.source)
            vehicle = scenario.plant()
            initial = scenario.initial_nav_state()
            environment = disturbances_from_scenario(scenario, seed)
        else:
            path = vehicle_file(self.get_parameter("vehicle").value)
            vehicle = load_vehicle(path)
            initial = self._initial_from_parameters()
            current_ned = frames.enu_to_ned(np.array(self.get_parameter("current").value, dtype=float))
            environment = Disturbances(current=ConstantCurrent(current_ned))
        return None, Simulator(vehicle, clock, seed, initial, environment), f"vehicle '{vehicle.name}' from {path}"

    def _host(self, namespace: str | None, sim: Simulator) -> None:
        """Publishers and the actuator-state subscription of one vehicle (in the order of `vehicles`)."""
        v = HostedVehicle(namespace, sim, "")
        v.state_topic = v.topic(topics.ACTUATOR_STATE)
        v.truth_pub = self.port.publisher(Odometry, v.topic(topics.GROUND_TRUTH))
        v.step_pub = self.port.publisher(DiagnosticArray, v.topic(topics.SIM_STEP))
        v.sensor_pubs = sensor_publishers(self.port, sim.sensors.rates, namespace)
        if "dvl_water" in v.sensor_pubs:
            v.unpublished["dvl_water_invalid"] = 0
        self.port.subscription(JointState, v.state_topic, lambda msg, v=v: self._on_vehicle_state(v, msg))
        self.vehicles.append(v)

    @property
    def dvl_lost(self) -> int:
        """Samples without bottom lock so far (every hosted vehicle)."""
        return sum(v.dvl_lost for v in self.vehicles)

    def _initial_from_parameters(self) -> NavState:
        x, y, depth, yaw_enu = (float(v) for v in self.get_parameter("initial_pose").value)
        if depth < 0.0 or not all(map(math.isfinite, (x, y, depth, yaw_enu))):
            raise ValueError(f"parameter 'initial_pose': depth must be >= 0 and values finite, got {[x, y, depth]}")
        return NavState(
            position_ned=frames.enu_to_ned(np.array([x, y, -depth])),
            quaternion=quaternion_from_euler(0.0, 0.0, frames.yaw_enu_to_ned(yaw_enu)),
        )

    # ------------------------------------------------------------------ start / stop

    def _on_set_parameters(self, params) -> SetParametersResult:
        return self._refuse_after_start(params) or check_against_specs(SIMULATOR_SPECS, params)

    def _refuse_after_start(self, params) -> SetParametersResult | None:
        """`paused` only gates the start: once released, a live change is refused with the way to pause."""
        if getattr(self, "started", False) and any(p.name == "paused" for p in params):
            return SetParametersResult(successful=False, reason=PAUSED_AFTER_START)
        return None

    def _waiting_for(self) -> str:
        if not self.started:
            return "paused:=false" if self.get_parameter("paused").value else "its own endpoints to match"
        if self.finished:
            return f"nothing (finished at {self.sim.t_ns / 1e9:.3f} s)"
        missing = ", ".join(self.port.resolve(topic) for topic in self.join.missing())
        return f"{missing} stamped {self.join.expected_ns / 1e9:.3f} s"

    def _try_start(self) -> None:
        if self.started or self.get_parameter("paused").value or self.port.unmatched():
            return
        self.started = True
        self._start_timer.cancel()
        self.diagnostics.set_status(DiagnosticStatus.OK, "running")
        self._publish_step([v.sim.initial_samples() for v in self.vehicles])
        if self.free_running:
            self._start_pacing()

    # ------------------------------------------------------------------ lockstep

    def _on_vehicle_state(self, v: HostedVehicle, msg: JointState) -> None:
        if self.free_running:
            self._on_actuator_state_free(msg)
            return
        t_ns = stamp_to_ns(msg.header.stamp)
        if not self.started or self.finished:
            self.port.refuse(v.state_topic, f"stamp {t_ns / 1e9:.3f} s arrived while not running")
            return
        values, problem = actuators_from_joint_state(v.sim.model, msg)
        self.port.offer(v.state_topic, t_ns, msg, lambda: self.join.offer(v.state_topic, t_ns, values, problem))
        self.port.settle(self.join, self._advance)

    def _advance(self) -> None:
        """Step t_k is answered by every vehicle (once): finish, or integrate each to t_{k+1} and publish.

        Actuators that never came valid for the step (given up after the grace) hold their last value.
        """
        _t_ns, inputs = self.join.take()
        for v in self.vehicles:
            if inputs[v.state_topic] is not None:
                v.sim.set_actuators(inputs[v.state_topic])
        if self.sim.step_index >= self.last_step:
            self.finished = True
            self.diagnostics.set_status(DiagnosticStatus.OK, "finished", step=self.sim.step_index)
            self.diagnostics.tick(self.sim.t_ns, force=True)
            self.get_logger().info(f"finished at sim time {self.sim.t_ns / 1e9:.3f} s")
            return
        self._publish_step([v.sim.advance() for v in self.vehicles])

    def _publish_step(self, samples: list[list]) -> None:
        """Every vehicle's samples, truth and manifest of this step (in order), the diagnostics, then /clock."""
        t_ns = self.sim.t_ns
        values: dict[str, object] = {"sim_time": t_ns / 1e9, "step": self.sim.step_index}
        for v, vehicle_samples in zip(self.vehicles, samples, strict=True):
            self._publish_vehicle(v, vehicle_samples, t_ns)
            values.update({v.key(name): n for name, n in v.unpublished.items()})
            values.update({v.key(f"{name}_dropouts"): n for name, n in sorted(v.sim.sensors.dropouts.items())})
            values.update({v.key(k): x for k, x in v.sim.fault_values().items()})
            for text in v.sim.fault_events():
                self.diagnostics.event(DiagnosticStatus.WARN, v.event_text(text))
        self.diagnostics.update_values(**values)
        self.diagnostics.tick(t_ns)
        self.clock_pub.publish(Clock(clock=time_msg(t_ns)))

    def _publish_vehicle(self, v: HostedVehicle, samples: list, t_ns: int) -> None:
        listed: dict[str, list[int]] = {key: [] for key in v.sensor_pubs}
        for sample in samples:
            reason = unpublished_reason(sample)
            if reason is not None:  # no bottom lock / no water layer: a real DVL reports no velocity
                v.unpublished[reason] += 1
                v.dvl_lost = v.unpublished["dvl_no_bottom_lock"]
                continue
            key, message = self._sensor_message(sample)
            v.sensor_pubs[key].publish(message)
            listed[key].append(stamp_to_ns(message.header.stamp))
        v.truth_pub.publish(nav_state_to_odometry(v.sim.state(), t_ns, map_frame=self.map_frame,
                                                  base_frame=self.base_frame))
        manifest = DiagnosticArray()
        manifest.header.stamp = time_msg(t_ns)
        manifest.status = [
            DiagnosticStatus(
                level=DiagnosticStatus.OK,
                name=MANIFEST_STATUS,
                message="stamps (ns) of the sensor samples published in this step",
                hardware_id=self.get_name() if v.namespace is None else f"{self.get_name()}/{v.namespace}",
                values=key_values({"step": v.sim.step_index, **encode_manifest(listed)}),
            )
        ]
        v.step_pub.publish(manifest)

    # ------------------------------------------------------------------ free-running

    def _init_free_running(self) -> None:
        """Free-running: steps paced on the wall clock at `free_running.real_time_factor`, never more than
        `free_running.max_lead` ahead of the loop's answers (actuator state, reference) unless one is
        silent for `free_running.max_wait` wall seconds (pacing.py `LoopLead`)."""
        self.rtf = float(self.get_parameter("free_running.real_time_factor").value)
        self.actuators_in = ForwardStamps(self.port.resolve(topics.ACTUATOR_STATE), strict=False)
        self.latest_actuators: np.ndarray | None = None
        self.pacer: RealTimePacer | None = None
        self._pace_timer = None
        self.loop: LoopLead | None = None
        self._held = False
        free = spec_values(self, SIMULATOR_PARAMETERS, "free_running.")
        self._max_lead_ns = round(float(free.get("max_lead", 0.0)) * 1e9)
        self._max_wait_ns = round(float(free.get("max_wait", 1.0)) * 1e9)
        if self._max_wait_ns > 0:
            # Not a port subscription: the world may start (and run, after max_wait) without a planner.
            self.create_subscription(Odometry, topics.REFERENCE, self._on_reference_free, LOCKSTEP_QOS)
        self.port.waiting_for = lambda: (
            "nothing (free-running: paced by the wall clock)" if self.started
            else "paused:=false" if self.get_parameter("paused").value else "its own endpoints to match")

    def _start_pacing(self) -> None:
        steady = RclpyClock(clock_type=ClockType.STEADY_TIME)
        self.pacer = RealTimePacer(self.rtf, self.sim.clock.step_ns, lambda: steady.now().nanoseconds)
        if self._max_wait_ns > 0:
            self.loop = LoopLead(("actuators", "reference"), self.sim.clock.step_ns, self._max_lead_ns,
                                 self._max_wait_ns, start_ns=self.sim.t_ns)
        period_s = self.sim.clock.step_ns / 1e9 / self.rtf / 2.0  # twice per step: a step is late by < half a period
        self._pace_timer = self.create_timer(period_s, self._on_pace, clock=steady)

    def _on_actuator_state_free(self, msg: JointState) -> None:
        """Latest valid actuator state (stamp not older than the last accepted); the next due step applies it."""
        t_ns = stamp_to_ns(msg.header.stamp)
        values, problem = actuators_from_joint_state(self.sim.model, msg)
        if not self.started or self.finished:
            problem = problem or f"stamp {t_ns / 1e9:.3f} s arrived while not running"
        reason = self.actuators_in.offer(t_ns, problem)
        if reason:
            self.port.refuse(topics.ACTUATOR_STATE, reason)
            return
        self.latest_actuators = values
        self._loop_heard("actuators", t_ns)

    def _on_reference_free(self, msg: Odometry) -> None:
        """The guidance reference answers each estimate with its stamp: how far the estimate chain has got."""
        if self.started and not self.finished:
            self._loop_heard("reference", stamp_to_ns(msg.header.stamp))

    def _loop_heard(self, stream: str, t_ns: int) -> None:
        """An answer of the loop; if the world was waiting for it, step now rather than at the next poll."""
        if self.loop is not None and self.loop.heard(stream, t_ns) and self._held:
            self._on_pace()

    def _on_pace(self) -> None:
        if self.pacer is None or self.finished:
            return
        pace = self.pacer.poll(None if self.loop is None else self.loop.limit(self.sim.t_ns))
        self._held = pace.held
        if self.loop is not None:
            wall = self.pacer.clock()
            if not pace.held:
                self.loop.released(wall)
            else:
                for stream in self.loop.held(self.sim.t_ns, wall):
                    self.diagnostics.event(DiagnosticStatus.WARN, (
                        f"at {self.sim.t_ns / 1e9:.3f} s: no {stream} answer for {self._max_wait_ns / 1e9:g} s wall "
                        f"(newest {self.loop.newest[stream] / 1e9:.3f} s): running on without waiting for it"))
                if pace.steps == 0 and wall - (self.loop.waiting_since or wall) >= CLOCK_RESEND_NS:
                    # /clock is read best effort: a node that lost t_k would never tick nor answer. The same
                    # time again fires no timer twice, and the recorder drops the exact copy.
                    self.clock_pub.publish(Clock(clock=time_msg(self.sim.t_ns)))
        for _ in range(pace.steps):
            if self.finished:
                break
            self._free_step()
        achieved = pace.achieved_factor
        self.diagnostics.update_values(lag_steps=pace.lag_steps, slipped_steps=pace.slipped_steps,
                                       real_time_factor=self.rtf,
                                       achieved_real_time_factor=-1.0 if achieved is None else round(achieved, 3))
        if self.loop is not None:
            self.diagnostics.update_values(loop_waits=self.loop.waits,
                                           loop_waited_wall_s=round(self.loop.waiting_ns(self.pacer.clock()) / 1e9, 3),
                                           loop_given_up=len(self.loop.give_ups))

    def _free_step(self) -> None:
        """One due step: integrate t_k -> t_{k+1} on the latest actuators and publish it (or finish)."""
        if self.latest_actuators is not None:
            self.sim.set_actuators(self.latest_actuators)
        if self.sim.step_index >= self.last_step:
            self.finished = True
            if self._pace_timer is not None:
                self._pace_timer.cancel()
            self.diagnostics.set_status(DiagnosticStatus.OK, "finished", step=self.sim.step_index)
            self.diagnostics.tick(self.sim.t_ns, force=True)
            self.get_logger().info(f"finished at sim time {self.sim.t_ns / 1e9:.3f} s (free-running)")
            return
        self._publish_step([self.sim.advance()])

    # ------------------------------------------------------------------ sensor messages

    def _sensor_message(self, s) -> tuple[str, object]:
        """(sensor key, message) of one sample."""
        stamp = time_msg(round(s.t * 1e9))
        if isinstance(s, ImuSample):
            m = new(Imu)
            m.header.stamp, m.header.frame_id = stamp, self.base_frame
            q = frames.quat_ned_frd_to_enu_flu(s.quaternion)
            m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z = (float(c) for c in q)
            _set_vec(m.angular_velocity, frames.frd_to_flu(s.angular_velocity))
            _set_vec(m.linear_acceleration, frames.frd_to_flu(s.linear_acceleration))
            m.orientation_covariance = _diag9(np.full(3, s.orientation_var))
            m.angular_velocity_covariance = _diag9(np.full(3, s.gyro_var))
            m.linear_acceleration_covariance = _diag9(np.full(3, s.accel_var))
            return "imu", m
        if isinstance(s, DvlSample):
            m = new(TwistWithCovarianceStamped)
            m.header.stamp, m.header.frame_id = stamp, self.base_frame
            _set_vec(m.twist.twist.linear, frames.frd_to_flu(s.velocity))
            m.twist.covariance = _diag36(np.full(3, s.var), np.full(3, NOT_MEASURED))
            return "dvl", m
        if isinstance(s, WaterTrackSample):
            m = new(TwistWithCovarianceStamped)
            m.header.stamp, m.header.frame_id = stamp, self.base_frame
            _set_vec(m.twist.twist.linear, frames.frd_to_flu(s.velocity))
            m.twist.covariance = _diag36(np.full(3, s.var), np.full(3, NOT_MEASURED))
            return "dvl_water", m
        if isinstance(s, PressureSample):
            m = new(FluidPressure)
            m.header.stamp, m.header.frame_id = stamp, self.base_frame
            m.fluid_pressure = float(s.pressure_pa)
            m.variance = float(s.var)
            return "pressure", m
        if isinstance(s, UsblSample):
            m = new(PoseWithCovarianceStamped)
            m.header.stamp, m.header.frame_id = stamp, self.map_frame
            _set_vec(m.pose.pose.position, frames.ned_to_enu(s.position_ned))
            m.pose.pose.orientation.w = 1.0
            var_enu = np.abs(frames.ned_to_enu(np.asarray(s.var, dtype=float)))
            m.pose.covariance = _diag36(var_enu, np.full(3, NOT_MEASURED))
            return "usbl", m
        if isinstance(s, GpsSample):
            m = new(NavSatFix)
            m.header.stamp, m.header.frame_id = stamp, self.base_frame
            m.status.status = NavSatStatus.STATUS_FIX
            m.status.service = NavSatStatus.SERVICE_GPS
            m.latitude, m.longitude, m.altitude = float(s.latitude), float(s.longitude), float(s.altitude)
            m.position_covariance = _diag9(np.array([s.var_horizontal, s.var_horizontal, 4.0 * s.var_horizontal]))
            m.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
            return "gps", m
        raise TypeError(f"unknown sensor sample {type(s).__name__}")


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(SimulatorNode, args))


if __name__ == "__main__":
    main()
