"""One interface for every vehicle model the simulator flies: ẋ = f(x, u), u in actuator units.

The simulator, its node and the integrator see only `VehicleModel`; which equations sit behind it
(a Fossen thruster vehicle, the NPS AUV II fin-and-propeller vehicle) is decided once, from the
type of the loaded parameters. u is the vector of actuator values in `actuator_names` order, each
in the unit its kind fixes: "thruster" = delivered thrust (N), "fin" = deflection (rad),
"propeller" = shaft speed (rpm).

`physics` (physics_backend.py: "python" reference, "compiled" numba kernels, "auto"; None reads
AUV_PHYSICS) is resolved once per model and exposed as model.physics; integrator.step_vehicle
takes a compiled model's whole RK4 step through model.compiled_step.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from auv_common.actuators import allocation_matrix
from auv_common.nps_auv2_params import NpsAuv2Params
from auv_common.registry import Registry
from auv_common.vehicle import VehicleParams
from auv_dynamics.fossen import FossenModel
from auv_dynamics.nps_auv2 import NpsAuv2Model


@runtime_checkable
class VehicleModel(Protocol):
    """Equations of motion on the 13-state x = [p_ned, q body->NED (w, x, y, z), ν FRD]."""

    actuator_names: tuple[str, ...]
    actuator_kinds: tuple[str, ...]

    def derivative(
        self,
        x: np.ndarray,
        u: Sequence[float],
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """ẋ (13,) for actuator vector u, a current constant in NED and an extra FRD wrench."""
        ...

    def acceleration(
        self,
        x: np.ndarray,
        u: Sequence[float],
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """ν̇ (6,) in FRD (what an IMU's specific force is built from)."""
        ...


class ThrusterVehicleModel:
    """A Fossen vehicle driven by fixed thrusters: τ = B u, B from the thruster geometry."""

    def __init__(self, params: VehicleParams, physics: str | None = None) -> None:
        self.params = params
        self.fossen = FossenModel(params, physics)
        self.B = allocation_matrix(params.thrusters)
        self.actuator_names = tuple(t.name for t in params.thrusters)
        self.actuator_kinds = tuple(a.kind for a in params.actuators)

    def wrench(self, u: Sequence[float]) -> np.ndarray:
        """τ = B u (6,), FRD: the generalised force of thrusts u (N)."""
        return self.B @ np.asarray(u, dtype=float)

    def derivative(
        self,
        x: np.ndarray,
        u: Sequence[float],
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """ẋ (13,) of the Fossen model under τ = B u."""
        return self.fossen.derivative(x, self.wrench(u), current_ned, tau_env)

    def acceleration(
        self,
        x: np.ndarray,
        u: Sequence[float],
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """ν̇ (6,) of the Fossen model under τ = B u."""
        return self.fossen.acceleration(x, self.wrench(u), current_ned, tau_env)

    @property
    def physics(self) -> str:
        """The Fossen model's physics ("python" or "compiled")."""
        return self.fossen.physics

    def compiled_step(
        self,
        x: np.ndarray,
        u: Sequence[float],
        dt: float,
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """One compiled RK4 step under τ = B u: the reference takes B u at each of its four stages, the
        same numpy product of the same arrays, so taking it once gives the same τ."""
        return self.fossen.compiled_step(x, self.wrench(u), dt, current_ned, tau_env)

    # FossenModel extras (locked DOFs, payload variation), forwarded so that callers holding a
    # VehicleModel keep them for thruster vehicles.

    def constrain_state(self, x: np.ndarray) -> np.ndarray:
        """FossenModel.constrain_state: x with locked DOFs zeroed/levelled."""
        return self.fossen.constrain_state(x)

    def with_mass_scale(self, mass: float = 1.0, inertia: float = 1.0, added_mass: float = 1.0) -> ThrusterVehicleModel:
        """A copy whose Fossen model has m, I_G and M_A scaled (FossenModel.with_mass_scale)."""
        model = copy.copy(self)
        model.fossen = self.fossen.with_mass_scale(mass, inertia, added_mass)
        return model


# The vehicle file's `model:` -> the model that simulates it, built from (params, physics).
VEHICLE_MODELS: Registry = Registry("vehicle model", {
    "fossen": ThrusterVehicleModel,
    "nps_auv2": NpsAuv2Model,
})


def make_vehicle_model(params: VehicleParams | NpsAuv2Params, physics: str | None = None) -> VehicleModel:
    """The model that simulates these parameters (registered under their `model:`); TypeError for anything else."""
    model = getattr(params, "model", None)  # a vehicle description's schema field, not a capability probe
    if model not in VEHICLE_MODELS:
        raise TypeError(f"no vehicle model for {type(params).__name__}: {VEHICLE_MODELS.unknown(model)}")
    return VEHICLE_MODELS.create(model, params, physics)
