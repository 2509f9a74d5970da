"""What a vehicle's actuators are, as data: one `Actuator` per joint, its kind, its travel and where it
stands on the wire.

A vehicle description says what moves it (`VehicleParams.actuators`: thrusters; `NpsAuv2Params.actuators`:
fins and a propeller), so whatever depends on the kind of actuation (the simulator reading its command,
the run report choosing its figures) asks the description instead of the vehicle's name.

On the wire every actuator is one name of a sensor_msgs/JointState; its kind says which array carries
its value (JOINT_FIELD): a thruster's thrust in `effort` (N), a fin's angle in `position` (rad), a
propeller's shaft speed in `velocity` (rad/s; the description and the models speak rpm).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

THRUSTER, FIN, PROPELLER = "thruster", "fin", "propeller"
ACTUATOR_KINDS = (THRUSTER, FIN, PROPELLER)
JOINT_FIELD = {THRUSTER: "effort", FIN: "position", PROPELLER: "velocity"}
UNIT = {THRUSTER: "N", FIN: "rad", PROPELLER: "rpm"}  # the description's unit of each kind's value and travel
RAD_S_PER_RPM = 2.0 * math.pi / 60.0
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


@dataclass(frozen=True)
class Actuator:
    """One actuator: its joint name, kind and travel [low, high] in UNIT[kind] (N, rad or rpm)."""

    name: str
    kind: str
    low: float
    high: float

    def __post_init__(self) -> None:
        if self.kind not in ACTUATOR_KINDS:
            raise ValueError(f"actuator {self.name!r}: kind {self.kind!r} is not one of {ACTUATOR_KINDS}")
        if not self.low < self.high:
            raise ValueError(f"actuator {self.name!r}: travel [{self.low:g}, {self.high:g}] is empty")


def of_kind(actuators: Iterable[Actuator], kind: str) -> tuple[Actuator, ...]:
    """The actuators of one kind, in the description's order."""
    return tuple(a for a in actuators if a.kind == kind)


def wire_value(kind: str, joint_value: float) -> float:
    """A JointState value (JOINT_FIELD[kind]) in the description's unit: a propeller's rad/s become rpm."""
    return joint_value * RPM_PER_RAD_S if kind == PROPELLER else joint_value
