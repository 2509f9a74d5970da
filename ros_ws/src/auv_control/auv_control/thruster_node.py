"""Thruster node: body wrench in, per-thruster thrust out, through allocation and motor models.

Publishes what was commanded (`/auv/actuators/command`) and what the motors deliver over the
coming control interval (`/auv/actuators/state`, the exact interval mean of each motor's
transfer function), plus the wrench those thrusts produce (`/auv/control/wrench_achieved`).
JointState carries one name per thruster; `effort` is thrust in newtons.
"""

from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from sensor_msgs.msg import JointState

from auv_control.allocation import ConstrainedAllocator, PseudoInverseAllocator, unactuated_dofs
from auv_control.motor_model import MotorBank
from auv_dynamics.actuators import allocation_matrix
from auv_dynamics.ros_common import (
    LOCKSTEP_QOS,
    Diagnostics,
    non_finite_fields,
    run_node,
    stamp_ns,
    time_msg,
    wrench_from_msg,
    wrench_to_msg,
)
from auv_dynamics.vehicle import load_vehicle, vehicle_file

ALLOCATORS = ("pseudo_inverse", "constrained")
DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")


class ThrusterNode(Node):
    def __init__(self) -> None:
        super().__init__("thrusters")
        self.declare_parameter("vehicle", "ibubble")
        self.declare_parameter("control_rate", 10.0)
        self.declare_parameter("allocator", "constrained")
        self.declare_parameter("dof_weights", [1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
        # Priority groups by DOF index (FRD: 0 X .. 5 N), first group kept first when saturated.
        self.declare_parameter("priority_first", [2, 3, 4, 5])

        self.vehicle = load_vehicle(vehicle_file(self.get_parameter("vehicle").value))
        thrusters = self.vehicle.thrusters
        self.names = [t.name for t in thrusters]
        self.B = allocation_matrix(thrusters)
        self.f_min = np.array([t.min_thrust for t in thrusters])
        self.f_max = np.array([t.max_thrust for t in thrusters])
        allocator = self.get_parameter("allocator").value
        if allocator not in ALLOCATORS:
            raise ValueError(f"parameter 'allocator': unknown allocator '{allocator}', known: {list(ALLOCATORS)}")
        self.allocator = self._make_allocator(allocator)
        dt = 1.0 / float(self.get_parameter("control_rate").value)
        self.motors = MotorBank([t.motor_num for t in thrusters], [t.motor_den for t in thrusters], dt)
        self.add_on_set_parameters_callback(self._validate)

        self.last_wrench = np.zeros(6)
        self.unactuated = unactuated_dofs(self.B)
        self.diagnostics = Diagnostics(self)
        self.diagnostics.set_status(
            DiagnosticStatus.OK,
            "ready",
            allocator=allocator,
            thrusters=len(self.names),
            unactuated=",".join(DOF_NAMES[i] for i in self.unactuated) or "none",
        )
        self.command_pub = self.create_publisher(JointState, "/auv/actuators/command", LOCKSTEP_QOS)
        self.state_pub = self.create_publisher(JointState, "/auv/actuators/state", LOCKSTEP_QOS)
        self.achieved_pub = self.create_publisher(WrenchStamped, "/auv/control/wrench_achieved", LOCKSTEP_QOS)
        self.create_subscription(WrenchStamped, "/auv/control/wrench", self._on_wrench, LOCKSTEP_QOS)

    def _make_allocator(self, kind: str):
        if kind == "pseudo_inverse":
            return PseudoInverseAllocator(self.B, self.f_min, self.f_max)
        weights = np.array(self.get_parameter("dof_weights").value, dtype=float)
        first = [int(i) for i in self.get_parameter("priority_first").value]
        rest = [i for i in range(6) if i not in first]
        return ConstrainedAllocator(self.B, self.f_min, self.f_max, dof_weights=weights, priorities=[first, rest])

    def _validate(self, params) -> SetParametersResult:
        for p in params:
            if p.name == "allocator" and p.value not in ALLOCATORS:
                return SetParametersResult(successful=False, reason=f"unknown allocator, known: {list(ALLOCATORS)}")
        return SetParametersResult(successful=True)

    def _joint_state(self, t_ns: int, effort: np.ndarray) -> JointState:
        msg = JointState()
        msg.header.stamp = time_msg(t_ns)
        msg.header.frame_id = "base_link"
        msg.name = list(self.names)
        msg.effort = [float(v) for v in effort]
        return msg

    def _on_wrench(self, msg: WrenchStamped) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        bad = non_finite_fields(msg)
        if bad:
            self.diagnostics.reject("/auv/control/wrench", f"non-finite {', '.join(bad[:3])}; holding last wrench")
        else:
            self.last_wrench = wrench_from_msg(msg)
        demand = self.last_wrench
        asked = [DOF_NAMES[i] for i in self.unactuated if abs(demand[i]) > 1e-9]
        if asked:
            self.diagnostics.reject("/auv/control/wrench", f"demand on unactuated DOF {asked} cannot be delivered")
        result = self.allocator.allocate(demand)
        command = np.asarray(result.thrust if hasattr(result, "thrust") else result, dtype=float)
        delivered = self.motors.interval_mean_step(command)
        saturated = int(np.count_nonzero((command >= self.f_max - 1e-9) | (command <= self.f_min + 1e-9)))
        self.command_pub.publish(self._joint_state(t_ns, command))
        self.state_pub.publish(self._joint_state(t_ns, delivered))
        self.achieved_pub.publish(wrench_to_msg(self.B @ delivered, t_ns))
        self.diagnostics.update_values(saturated_thrusters=saturated)
        self.diagnostics.tick(t_ns)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(ThrusterNode, args))


if __name__ == "__main__":
    main()
