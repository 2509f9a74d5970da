"""NPS AUV II / SDV Mk 9 vehicle description (Chism 1990): the parameters and their strict loader, in SI.

The description the autopilot needs (fins, propeller, mass, geometry); the Gertler-Hagen equations
of motion that use it are the simulator's (`auv_dynamics.nps_auv2.NpsAuv2Model`), where the model
and its departures from the thesis's FORTRAN listing are documented.

Units: the loader converts the thesis's ft-slug-lbf file to SI; the prime coefficients stay
nondimensional and scale with (rho/2) L^k.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import Field, create_model, model_validator

from auv_common.actuation import FIN, PROPELLER, Actuator
from auv_common.rigid_body import is_positive_definite, rigid_body_mass_matrix
from auv_common.schema import (
    SENSORS_DESCRIPTION,
    FieldError,
    GeodeticOriginModel,
    Number,
    Section,
    Text,
    number,
    validate,
    vector,
)

MODEL = "nps_auv2"

# Exact unit factors (NIST): 1 ft = 0.3048 m, 1 lbf = 4.4482216152605 N, 1 slug = 1 lbf·s²/ft.
FT = 0.3048
LBF = 4.4482216152605
SLUG = LBF / FT


@dataclass(frozen=True)
class Units:
    """SI value of one file unit of length, mass and force; every other unit derives from these."""

    length: float
    mass: float
    force: float


UNITS = {"si": Units(1.0, 1.0, 1.0), "imperial": Units(FT, SLUG, LBF)}

# Prime coefficient -> power k of its (ρ/2)L^k scale, per equation (listing FP(1)-FP(6), mass matrix
# MM). Names follow the listing: "ds" = δs, "db" = δb, "dr" = δr, trailing "n" = propeller-wash (ε) term.
COEFFICIENTS: dict[str, dict[str, int]] = {
    "X": {
        "Xudot": 3, "Xpp": 4, "Xqq": 4, "Xrr": 4, "Xpr": 4, "Xwq": 3, "Xvp": 3, "Xvr": 3, "Xqds": 3,
        "Xqdb": 3, "Xrdr": 3, "Xvv": 2, "Xww": 2, "Xvdr": 2, "Xwds": 2, "Xwdb": 2, "Xdsds": 2, "Xdbdb": 2,
        "Xdrdr": 2, "Xqdsn": 3, "Xwdsn": 2, "Xdsdsn": 2,
    },
    "Y": {
        "Yvdot": 3, "Ypdot": 4, "Yrdot": 4, "Ypq": 4, "Yqr": 4, "Yp": 3, "Yr": 3, "Yvq": 3, "Ywp": 3,
        "Ywr": 3, "Yv": 2, "Yvw": 2, "Ydr": 2,
    },
    "Z": {
        "Zwdot": 3, "Zqdot": 4, "Zpp": 4, "Zpr": 4, "Zrr": 4, "Zq": 3, "Zvp": 3, "Zvr": 3, "Zw": 2,
        "Zvv": 2, "Zds": 2, "Zdb": 2, "Zqn": 3, "Zwn": 2, "Zdsn": 2,
    },
    "K": {
        "Kvdot": 4, "Kpdot": 5, "Krdot": 5, "Kpq": 5, "Kqr": 5, "Kp": 4, "Kr": 4, "Kvq": 4, "Kwp": 4,
        "Kwr": 4, "Kv": 3, "Kvw": 3, "Kpn": 4, "Kdb": 3, "Kprop": 3,
    },
    "M": {
        "Mwdot": 4, "Mqdot": 5, "Mpp": 5, "Mpr": 5, "Mrr": 5, "Mq": 4, "Mvp": 4, "Mvr": 4, "Mw": 3,
        "Mvv": 3, "Mds": 3, "Mdb": 3, "Mqn": 4, "Mwn": 3, "Mdsn": 3,
    },
    "N": {
        "Nvdot": 4, "Npdot": 5, "Nrdot": 5, "Npq": 5, "Nqr": 5, "Np": 4, "Nr": 4, "Nvq": 4, "Nwp": 4,
        "Nwr": 4, "Nv": 3, "Nvw": 3, "Ndr": 3, "Nprop": 3,
    },
}
POWER = {name: k for group in COEFFICIENTS.values() for name, k in group.items()}
# Added-mass entries of M (listing MM): (row, column, coefficient). M = M_RB - (ρ/2)L^k · coefficient.
ADDED_MASS = (
    (0, 0, "Xudot"), (1, 1, "Yvdot"), (1, 3, "Ypdot"), (1, 5, "Yrdot"), (2, 2, "Zwdot"), (2, 4, "Zqdot"),
    (3, 1, "Kvdot"), (3, 3, "Kpdot"), (3, 5, "Krdot"), (4, 2, "Mwdot"), (4, 4, "Mqdot"), (5, 1, "Nvdot"),
    (5, 3, "Npdot"), (5, 5, "Nrdot"),
)
ACTUATOR_NAMES = ("rudder", "stern_planes", "bow_planes", "propeller")
ACTUATOR_KINDS = (FIN, FIN, FIN, PROPELLER)


def _frozen(value: Any, shape: tuple[int, ...] | None = None) -> np.ndarray:
    array = np.array(value, dtype=float)
    if shape is not None and array.shape != shape:
        raise ValueError(f"expected shape {shape}, got {array.shape}")
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class NpsAuv2Params:
    """Everything the NPS AUV II model needs, in SI (m, kg, N, s, rad; n in rpm), FRD body axes.

    inertia is the tensor about the body origin in the Gertler–Hagen sign convention,
    [[Ix, -Ixy, -Ixz], [-Ixy, Iy, -Iyz], [-Ixz, -Iyz, Iz]]; coefficients are the thesis's prime
    (nondimensional) values, keyed as in COEFFICIENTS. Cross-flow stations x (increasing, from the
    body origin, + forward) carry section heights and breadths for the strip integral.
    """

    name: str
    length: float                 # L, m: the scale of every prime coefficient
    rho: float                    # kg/m³
    gravity: float                # m/s²
    weight: float                 # W, N
    buoyancy: float               # B, N
    r_g: np.ndarray               # CG from the body origin, m
    r_b: np.ndarray               # CB from the body origin, m
    inertia: np.ndarray           # 3x3, kg·m², about the body origin
    coefficients: Mapping[str, float]
    cdy: float                    # cross-flow drag coefficients (sway, heave)
    cdz: float
    stations: np.ndarray          # m
    heights: np.ndarray           # m, multiply C_Dy (lateral flow)
    breadths: np.ndarray          # m, multiply C_Dz (vertical flow)
    speed_per_rpm: float          # m/s per rpm: η = speed_per_rpm·n/u (η = 1 is the self-propulsion point)
    thrust_coefficient: float     # C_T = |thrust_coefficient · L² η|η| / A0|
    disc_area: float              # A0, m²
    cd0: float                    # C_D0(Re) = cd0 + cd2 (Re - reynolds0)²
    cd2: float
    reynolds0: float
    viscosity: float              # kinematic, m²/s (only in Re)
    min_speed: float              # m/s, the listing's X1TEST guard of the propeller law
    fin_limits: tuple[float, float, float]  # |δr|, |δs|, |δb| max, rad
    max_rpm: float
    sensors: dict[str, Any] = field(default_factory=dict)
    geodetic_origin: tuple[float, float] = (36.6, -121.9)  # Monterey Bay (NPS); only for lat/lon outputs
    model: str = MODEL
    # Capabilities (see VehicleParams): fins and a propeller, and no turning in place.
    actuation: ClassVar[str] = "fins_propeller"
    turns_in_place: ClassVar[bool] = False

    def __post_init__(self) -> None:
        for key, shape in (("r_g", (3,)), ("r_b", (3,)), ("inertia", (3, 3))):
            object.__setattr__(self, key, _frozen(getattr(self, key), shape))
        for key in ("stations", "heights", "breadths"):
            object.__setattr__(self, key, _frozen(getattr(self, key)))
        if not self.stations.ndim == 1 or self.stations.size < 2 or np.any(np.diff(self.stations) <= 0.0):
            raise ValueError("stations must be at least two strictly increasing positions")
        if self.heights.shape != self.stations.shape or self.breadths.shape != self.stations.shape:
            raise ValueError("heights and breadths need one value per station")
        missing = sorted(set(POWER) - set(self.coefficients))
        if missing:
            raise ValueError(f"missing coefficients {missing}")
        object.__setattr__(self, "coefficients", MappingProxyType({k: float(self.coefficients[k]) for k in POWER}))
        object.__setattr__(self, "fin_limits", tuple(float(v) for v in self.fin_limits))

    @property
    def actuators(self) -> tuple[Actuator, ...]:
        """What moves the vehicle: rudder, stern and bow planes (±limit rad) and the propeller (±max_rpm)."""
        limits = (*self.fin_limits, self.max_rpm)
        return tuple(Actuator(name, kind, -limit, limit)
                     for name, kind, limit in zip(ACTUATOR_NAMES, ACTUATOR_KINDS, limits, strict=True))

    @property
    def mass(self) -> float:
        """m = W/g (kg), as the listing's MASS = WEIGHT/G."""
        return self.weight / self.gravity

    def scale(self, k: int) -> float:
        """(ρ/2)L^k: the factor that turns a prime coefficient of power k into SI."""
        return 0.5 * self.rho * self.length**k

    def dimensional(self, name: str) -> float:
        """One coefficient in SI: (ρ/2)L^k times its prime value."""
        return self.scale(POWER[name]) * self.coefficients[name]

    @property
    def rigid_body_mass_matrix(self) -> np.ndarray:
        """M_RB about the body origin: [[m I, -m S(r_g)], [m S(r_g), I_o]] (the listing's MM without added mass)."""
        return rigid_body_mass_matrix(self.mass, self.inertia, self.r_g, inertia_about_origin=True)

    @property
    def added_mass(self) -> np.ndarray:
        """M_A = -(ρ/2)L^k·[Xudot ...] at the listing's positions; not symmetric (Kvdot ≠ Ypdot)."""
        M = np.zeros((6, 6))
        for row, col, name in ADDED_MASS:
            M[row, col] = -self.dimensional(name)
        return M

    @property
    def mass_matrix(self) -> np.ndarray:
        """M = M_RB + M_A (the listing inverts it once, at start-up)."""
        return self.rigid_body_mass_matrix + self.added_mass



# --------------------------------------------------------------------------- schema

_DIAGONAL_ADDED_MASS = ("Xudot", "Yvdot", "Zwdot", "Kpdot", "Mqdot", "Nrdot")
Positive = number(gt=0.0)
NonNegative = number(ge=0.0)


class InertiaModel(Section):
    """Moments and products of inertia about the body origin (file units), Gertler-Hagen signs."""

    Ix: Number
    Iy: Number
    Iz: Number
    Ixy: Number
    Ixz: Number
    Iyz: Number

    def tensor(self) -> np.ndarray:
        return np.array([[self.Ix, -self.Ixy, -self.Ixz], [-self.Ixy, self.Iy, -self.Iyz],
                         [-self.Ixz, -self.Iyz, self.Iz]])


class BodyModel(Section):
    length: Positive
    weight: Positive
    buoyancy: Positive
    gravity: Positive
    rho: Positive
    viscosity: Positive
    r_g: vector(Number, 3)
    r_b: vector(Number, 3)
    inertia: InertiaModel

    @model_validator(mode="after")
    def _positive_definite(self) -> BodyModel:
        inertia = self.inertia.tensor()
        if not is_positive_definite(inertia):
            eigenvalues = np.linalg.eigvalsh(inertia)
            raise FieldError(("inertia",), f"tensor is not positive definite, eigenvalues {eigenvalues}")
        return self


def _coefficient_table(group: str, names: dict[str, int]) -> type[Section]:
    """One equation's prime coefficients; a diagonal acceleration derivative must be <= 0 (positive added mass)."""
    fields: dict[str, Any] = {
        key: (number(le=0.0) if key in _DIAGONAL_ADDED_MASS else Number, ...) for key in names
    }
    return create_model(f"{group}Coefficients", __base__=Section, **fields)


HydrodynamicsModel = create_model(
    "HydrodynamicsModel", __base__=Section,
    **{group: (_coefficient_table(group, names), ...) for group, names in COEFFICIENTS.items()},
)


class CrossFlowModel(Section):
    cdy: NonNegative
    cdz: NonNegative
    stations: Annotated[list[Number], Field(min_length=2)]
    heights: list[NonNegative]
    breadths: list[NonNegative]

    @model_validator(mode="after")
    def _strips(self) -> CrossFlowModel:
        if np.any(np.diff(self.stations) <= 0.0):
            raise FieldError(("stations",), f"must be at least two strictly increasing positions, got {self.stations}")
        for key in ("heights", "breadths"):
            if len(getattr(self, key)) != len(self.stations):
                raise FieldError((key,), f"must have {len(self.stations)} entries (one per station), "
                                 f"got {len(getattr(self, key))}")
        return self


class PropulsionModel(Section):
    speed_per_rpm: Positive
    thrust_coefficient: Positive
    disc_area: Positive
    cd0: NonNegative
    cd2: NonNegative
    reynolds0: NonNegative
    min_speed: Positive


class LimitModel(Section):
    limit: Positive  # rad for a fin, rpm for the propeller


ActuatorsModel = create_model(
    "ActuatorsModel", __base__=Section, **{key: (LimitModel, ...) for key in ACTUATOR_NAMES},
)


class NpsAuv2Model(Section):
    """An NPS AUV II vehicle file (model: nps_auv2), in SI or in the thesis's ft-slug-lbf (units: imperial)."""

    model: Literal["nps_auv2"]
    name: Text
    description: str | None = None  # one line for `auv list vehicles`
    units: Literal[tuple(UNITS)]
    body: BodyModel
    hydrodynamics: HydrodynamicsModel
    cross_flow: CrossFlowModel
    propulsion: PropulsionModel
    actuators: ActuatorsModel
    sensors: Annotated[dict[str, Any], Field(description=SENSORS_DESCRIPTION)]
    geodetic_origin: GeodeticOriginModel

    @model_validator(mode="after")
    def _positive_kinetic_energy(self) -> NpsAuv2Model:
        M = self.build().mass_matrix
        symmetric = 0.5 * (M + M.T)  # ν^T M ν > 0 for every ν ≠ 0: positive kinetic energy
        if not is_positive_definite(symmetric):
            eigenvalues = np.round(np.linalg.eigvalsh(symmetric), 3).tolist()
            raise FieldError(("hydrodynamics",), f"mass matrix M_RB + M_A is not positive definite (eigenvalues "
                             f"of its symmetric part {eigenvalues}): check the acceleration derivatives")
        return self

    def build(self) -> NpsAuv2Params:
        """The SI parameters (file units converted)."""
        units = UNITS[self.units]
        L_, M_, F_ = units.length, units.mass, units.force
        body, flow, prop = self.body, self.cross_flow, self.propulsion
        coefficients = {key: getattr(getattr(self.hydrodynamics, group), key)
                        for group, names in COEFFICIENTS.items() for key in names}
        limits = [getattr(self.actuators, key).limit for key in ACTUATOR_NAMES]
        return NpsAuv2Params(
            name=self.name, length=body.length * L_, rho=body.rho * M_ / L_**3, gravity=body.gravity * L_,
            weight=body.weight * F_, buoyancy=body.buoyancy * F_, r_g=np.array(body.r_g) * L_,
            r_b=np.array(body.r_b) * L_, inertia=body.inertia.tensor() * M_ * L_**2, coefficients=coefficients,
            cdy=flow.cdy, cdz=flow.cdz, stations=np.array(flow.stations) * L_, heights=np.array(flow.heights) * L_,
            breadths=np.array(flow.breadths) * L_, speed_per_rpm=prop.speed_per_rpm * L_,
            thrust_coefficient=prop.thrust_coefficient, disc_area=prop.disc_area * L_**2, cd0=prop.cd0,
            cd2=prop.cd2, reynolds0=prop.reynolds0, viscosity=body.viscosity * L_**2, min_speed=prop.min_speed * L_,
            fin_limits=tuple(limits[:3]), max_rpm=limits[3], sensors=dict(self.sensors),
            geodetic_origin=(self.geodetic_origin.latitude, self.geodetic_origin.longitude),
        )


def load_nps_auv2(data: Mapping[str, Any], source: str) -> NpsAuv2Params:
    """NpsAuv2Params (SI) from a parsed `model: nps_auv2` file; any defect raises ConfigError naming the field."""
    return validate(NpsAuv2Model, data, source).build()


__all__ = [
    "ACTUATOR_KINDS",
    "ACTUATOR_NAMES",
    "COEFFICIENTS",
    "FT",
    "LBF",
    "SLUG",
    "UNITS",
    "NpsAuv2Model",
    "NpsAuv2Params",
    "load_nps_auv2",
]
