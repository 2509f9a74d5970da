"""Fleet simulator node: ONE simulator hosting N vehicles, one /clock, one lockstep for all.

The node lives outside any vehicle namespace (bringup starts it as `/simulator`). Its read-only
parameter `vehicles` lists the namespaces and `scenarios` the resolved scenario of each (same
order). Each vehicle has its own `Simulator` core (its own plant, environment and sensor noise
streams, seeded from `auv_common.seeds.vehicle_seed(seed, namespace)`), and its own topics
under its namespace as absolute names: `/<ns>/imu/data`, ..., `/<ns>/ground_truth/odometry`,
`/<ns>/sim/step`, subscribed `/<ns>/actuators/state`.

Lockstep: one StepJoin whose inputs are the vehicles' `actuators/state` topics. Step t_k is
answered only when every vehicle's delivered thrust stamped t_k has arrived; then every vehicle
integrates to t_{k+1}, publishes its samples, truth and manifest (in the order of `vehicles`) and
finally the one `/clock = t_{k+1}`. Refusals, the invalid-input grace and the readiness service
are the single-vehicle node's (auv_common.ros.lockstep_port). One vehicle in namespace `auv` is
run by `simulator_node` (unchanged); this node is used for fleets only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from auv_common import topics
from auv_common.lockstep import MANIFEST_STATUS, StepJoin, encode_manifest
from auv_common.parameters import ParamSpec, spec_table
from auv_common.ros.conversions import nav_state_to_odometry, time_msg
from auv_common.ros.diagnostics import Diagnostics, key_values
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.lockstep_port import LockstepPort
from auv_common.ros.node_main import run_node
from auv_common.ros.parameters import declare_from_specs, frame_ids, guard_live_parameters
from auv_common.seeds import vehicle_seed
from auv_common.stamps import stamp_to_ns
from auv_dynamics.parameters import SIMULATOR_PARAMETERS
from auv_dynamics.scenario import load_scenario, scenario_file
from auv_dynamics.simulator import SimClock, Simulator, disturbances_from_scenario
from auv_dynamics.simulator_node import SimulatorNode, actuators_from_joint_state, sensor_publishers, unpublished_reason

FLEET_SIMULATOR_PARAMETERS: tuple[ParamSpec, ...] = (
    *SIMULATOR_PARAMETERS,
    ParamSpec("vehicles", [], "Namespaces of the vehicles the simulator hosts (fleet), in order.",
              type="string_array", read_only=True),
    ParamSpec("scenarios", [], "Scenario YAML of each vehicle of `vehicles` (same order).",
              type="string_array", read_only=True),
)
FLEET_SIMULATOR_SPECS = spec_table(FLEET_SIMULATOR_PARAMETERS)


@dataclass
class _Vehicle:
    """One hosted vehicle: its core, its publishers (absolute names under its namespace)."""

    namespace: str
    sim: Simulator
    state_topic: str
    truth_pub: object = None
    step_pub: object = None
    sensor_pubs: dict = field(default_factory=dict)
    dvl_lost: int = 0
    unpublished: dict = field(default_factory=lambda: {"dvl_no_bottom_lock": 0})


class FleetSimulatorNode(SimulatorNode):
    """N vehicles, one clock; message conversion is the single-vehicle node's (`_sensor_message`)."""

    def __init__(self) -> None:  # noqa: D107 - the module docstring describes the node
        GraphNode.__init__(self, "simulator")
        declare_from_specs(self, FLEET_SIMULATOR_PARAMETERS)
        namespaces = [topics.check_namespace(n) for n in self.get_parameter("vehicles").value]
        scenarios = list(self.get_parameter("scenarios").value)
        if not namespaces or len(scenarios) != len(namespaces) or len(set(namespaces)) != len(namespaces):
            raise ValueError(f"parameters 'vehicles' {namespaces} and 'scenarios' must be non-empty, unique "
                             f"namespaces with one scenario each ({len(scenarios)} given)")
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
        self.fleet: list[_Vehicle] = []
        for ns, name in zip(namespaces, scenarios, strict=True):
            scenario = load_scenario(scenario_file(name))
            own_seed = vehicle_seed(seed, ns)
            sim = Simulator(scenario.plant(), clock, own_seed, scenario.initial_nav_state(),
                            disturbances_from_scenario(scenario, own_seed))
            v = _Vehicle(ns, sim, topics.resolve(topics.ACTUATOR_STATE, ns))
            v.truth_pub = self.port.publisher(Odometry, topics.resolve(topics.GROUND_TRUTH, ns))
            v.step_pub = self.port.publisher(DiagnosticArray, topics.resolve(topics.SIM_STEP, ns))
            v.sensor_pubs = sensor_publishers(self.port, sim.sensors.rates, ns)
            if "dvl_water" in v.sensor_pubs:
                v.unpublished["dvl_water_invalid"] = 0
            self.port.subscription(JointState, v.state_topic, lambda msg, v=v: self._on_vehicle_state(v, msg))
            self.fleet.append(v)
            self.get_logger().info(f"/{ns}: vehicle '{sim.vehicle.name}' "
                                   f"from {Path(scenario.source)}, seed {own_seed}")
        self.sim = self.fleet[0].sim  # the shared clock: every core steps on the same grid
        self.join = StepJoin(tuple(v.state_topic for v in self.fleet), clock.step_ns)
        self.port.waiting_for = self._waiting_for
        guard_live_parameters(self, self._on_set_parameters)
        self.started = False
        self.finished = False
        self._start_timer = self.create_timer(0.05, self._try_start)
        self.get_logger().info(f"{len(self.fleet)} vehicles {namespaces}, control {clock.step_ns / 1e6:g} ms, "
                               f"{clock.substeps} physics steps each, seed {seed}")

    def _on_set_parameters(self, params):
        from auv_common.ros.parameters import check_against_specs

        return self._refuse_after_start(params) or check_against_specs(FLEET_SIMULATOR_SPECS, params)

    def _waiting_for(self) -> str:
        if not self.started or self.finished:
            return super()._waiting_for()
        return f"{', '.join(self.join.missing())} stamped {self.join.expected_ns / 1e9:.3f} s"

    def _try_start(self) -> None:
        if self.started or self.get_parameter("paused").value or self.port.unmatched():
            return
        self.started = True
        self._start_timer.cancel()
        self.diagnostics.set_status(DiagnosticStatus.OK, "running")
        self._publish_all([v.sim.initial_samples() for v in self.fleet])

    def _on_vehicle_state(self, v: _Vehicle, msg: JointState) -> None:
        t_ns = stamp_to_ns(msg.header.stamp)
        if not self.started or self.finished:
            self.port.refuse(v.state_topic, f"stamp {t_ns / 1e9:.3f} s arrived while not running")
            return
        values, problem = actuators_from_joint_state(v.sim.model, msg)
        self.port.offer(v.state_topic, t_ns, msg, lambda: self.join.offer(v.state_topic, t_ns, values, problem))
        self.port.settle(self.join, self._advance)

    def _advance(self) -> None:
        """Every vehicle answered step t_k: finish, or integrate each to t_{k+1} and publish."""
        _t_ns, inputs = self.join.take()
        for v in self.fleet:
            if inputs[v.state_topic] is not None:
                v.sim.set_actuators(inputs[v.state_topic])
        if self.sim.step_index >= self.last_step:
            self.finished = True
            self.diagnostics.set_status(DiagnosticStatus.OK, "finished", step=self.sim.step_index)
            self.diagnostics.tick(self.sim.t_ns, force=True)
            self.get_logger().info(f"finished at sim time {self.sim.t_ns / 1e9:.3f} s")
            return
        self._publish_all([v.sim.advance() for v in self.fleet])

    def _publish_all(self, samples: list[list]) -> None:
        t_ns = self.sim.t_ns
        values: dict[str, object] = {"sim_time": t_ns / 1e9, "step": self.sim.step_index}
        for v, vehicle_samples in zip(self.fleet, samples, strict=True):
            self._publish_vehicle(v, vehicle_samples, t_ns)
            values.update({f"{v.namespace}.{name}": n for name, n in v.unpublished.items()})
            values.update({f"{v.namespace}.{name}_dropouts": n for name, n in sorted(v.sim.sensors.dropouts.items())})
            values.update({f"{v.namespace}.{k}": x for k, x in v.sim.fault_values().items()})
            for text in v.sim.fault_events():
                self.diagnostics.event(DiagnosticStatus.WARN, f"{v.namespace}: {text}")
        self.diagnostics.update_values(**values)
        self.diagnostics.tick(t_ns)
        self.clock_pub.publish(Clock(clock=time_msg(t_ns)))

    def _publish_vehicle(self, v: _Vehicle, samples: list, t_ns: int) -> None:
        listed: dict[str, list[int]] = {key: [] for key in v.sensor_pubs}
        for sample in samples:
            reason = unpublished_reason(sample)
            if reason is not None:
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
        manifest.status = [DiagnosticStatus(
            level=DiagnosticStatus.OK, name=MANIFEST_STATUS,
            message="stamps (ns) of the sensor samples published in this step",
            hardware_id=f"{self.get_name()}/{v.namespace}",
            values=key_values({"step": v.sim.step_index, **encode_manifest(listed)}),
        )]
        v.step_pub.publish(manifest)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(FleetSimulatorNode, args))


if __name__ == "__main__":
    main()
