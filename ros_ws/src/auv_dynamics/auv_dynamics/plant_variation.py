"""The plant is not the model: time-varying payload (Roy et al. 2013) and fixed coefficient mismatch (Xu et al. 2020).

Controllers and estimators read the vehicle file; the simulator may integrate a different plant.
Both effects here act on the mass matrix and the hydrodynamic coefficients only. A mass change is
a NEUTRAL payload at the CG (its weight balanced by its own buoyancy): it changes what the
thrusters must accelerate, not the trim. An unballasted payload would be a buoyancy change, a
different experiment (and for the 140 kg JHUROV +20 % of weight would exceed its thrusters).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, TypeVar

import numpy as np

from auv_common.vehicle import VehicleParams

MISMATCH_FIELDS = ("mass", "inertia", "added_mass", "linear_damping", "quadratic_damping")
DEFAULT_MISMATCH_FIELDS = ("added_mass", "linear_damping", "quadratic_damping")

_M = TypeVar("_M", bound="_MassScalable")


class _MassScalable(Protocol):
    def with_mass_scale(self: _M, mass: float = 1.0, inertia: float = 1.0, added_mass: float = 1.0) -> _M: ...


@dataclass(frozen=True)
class ParameterVariation:
    """Payload / inertia varying as 1 + k·|sin(ω t + φ)| (Roy et al. 2013 §4: m(t) = m̂ + Δm_max |sin ω t|).

    mass_gain, inertia_gain, added_mass_gain are the k of m, I_G and M_A (0 = constant); omega in
    rad/s (Roy et al. 2013 uses 0.2: a 15.7 s period of |sin|); phase in rad. The factors visit every
    value between 1 and 1 + k, the nominal at t = 0 when phase = 0.
    """

    mass_gain: float = 0.0
    inertia_gain: float = 0.0
    added_mass_gain: float = 0.0
    omega: float = 0.2
    phase: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mass_gain", "inertia_gain", "added_mass_gain"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > -1.0):
                raise ValueError(f"{name} must be finite and > -1 (the factor 1 + k must stay > 0), got {value!r}")
        if not (math.isfinite(self.omega) and self.omega > 0.0 and math.isfinite(self.phase)):
            raise ValueError(f"omega must be finite and > 0, phase finite, got {self.omega!r}, {self.phase!r}")

    def shape(self, t: float) -> float:
        """|sin(ω t + φ)| in [0, 1]."""
        return abs(math.sin(self.omega * t + self.phase))

    def scales(self, t: float) -> tuple[float, float, float]:
        """(mass, inertia, added_mass) factors at time t."""
        s = self.shape(t)
        return 1.0 + self.mass_gain * s, 1.0 + self.inertia_gain * s, 1.0 + self.added_mass_gain * s

    def apply(self, model: _M, t: float) -> _M:
        """The model of the plant at time t: model.with_mass_scale(*scales(t)) (FossenModel); call per physics step."""
        return model.with_mass_scale(*self.scales(t))

    def params_at(self, params: VehicleParams, t: float) -> VehicleParams:
        """The same plant as a VehicleParams (for tools and controllers that take params)."""
        return scale_mass(params, *self.scales(t))


def scale_mass(
    params: VehicleParams, mass: float = 1.0, inertia: float = 1.0, added_mass: float = 1.0
) -> VehicleParams:
    """params with m·mass, I_G·inertia, M_A·added_mass, trimmed as a neutral payload at the CG.

    The extra weight ΔW = (mass − 1) m g comes with equal buoyancy acting at the CG, so W − B and the
    restoring moment W r_g − B r_b are unchanged: volume grows by Δm/ρ and r_b moves towards r_g.
    """
    for name, value in (("mass", mass), ("inertia", inertia), ("added_mass", added_mass)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} scale must be finite and > 0, got {value!r}")
    volume, r_b = params.volume, params.r_b
    if mass != 1.0:
        delta_m = (mass - 1.0) * params.mass
        volume = params.volume + delta_m / params.rho
        if not volume > 0.0:
            raise ValueError(f"mass scale {mass} removes more volume than the vehicle has")
        buoyancy = params.rho * params.gravity * volume
        r_b = (params.buoyancy * params.r_b + delta_m * params.gravity * params.r_g) / buoyancy
    return dataclasses.replace(
        params,
        mass=params.mass * mass,
        inertia=params.inertia * inertia,
        added_mass=params.added_mass * added_mass,
        volume=volume,
        r_b=r_b,
    )


def apply_mismatch(
    params: VehicleParams, factor: float = 1.2, fields: Sequence[str] = DEFAULT_MISMATCH_FIELDS
) -> VehicleParams:
    """A new VehicleParams with every coefficient of `fields` multiplied by factor.

    Use it to build the PLANT from the file the controllers read: Xu et al.'s (2020) nominal model is 20 %
    below the real one (m̂ = 0.8 m, d̂ = 0.8 d), so plant = apply_mismatch(file, 1 / 0.8, ...).
    "mass" scales m as a neutral payload (scale_mass), so the trim stays that of the file.
    """
    if not (math.isfinite(factor) and factor > 0.0):
        raise ValueError(f"mismatch factor must be finite and > 0, got {factor!r}")
    unknown = [f for f in fields if f not in MISMATCH_FIELDS]
    if unknown or len(set(fields)) != len(fields):
        raise ValueError(f"mismatch fields must be distinct names from {MISMATCH_FIELDS}, got {list(fields)}")
    result = scale_mass(
        params,
        mass=factor if "mass" in fields else 1.0,
        inertia=factor if "inertia" in fields else 1.0,
        added_mass=factor if "added_mass" in fields else 1.0,
    )
    damping = {
        name: np.asarray(getattr(params, name)) * factor
        for name in ("linear_damping", "quadratic_damping")
        if name in fields
    }
    return dataclasses.replace(result, **damping) if damping else result


@dataclass(frozen=True)
class ModelMismatch:
    """plant = apply_mismatch(file, factor, fields): the simulator integrates a plant the controllers do not know."""

    factor: float = 1.2
    fields: tuple[str, ...] = DEFAULT_MISMATCH_FIELDS

    def __post_init__(self) -> None:
        object.__setattr__(self, "fields", tuple(self.fields))
        if not (math.isfinite(self.factor) and self.factor > 0.0):
            raise ValueError(f"mismatch factor must be finite and > 0, got {self.factor!r}")
        unknown = [f for f in self.fields if f not in MISMATCH_FIELDS]
        if unknown or len(set(self.fields)) != len(self.fields) or not self.fields:
            raise ValueError(f"mismatch fields must be distinct names from {MISMATCH_FIELDS}, got {list(self.fields)}")

    def apply(self, params: VehicleParams) -> VehicleParams:
        return apply_mismatch(params, self.factor, self.fields)
