"""Vehicle description: physical parameters of a Fossen-model AUV and its strict YAML loader.

Everything the dynamics needs lives in one YAML file per vehicle (config/vehicles/<name>.yaml).
The loader refuses anything physically impossible at start-up, naming the file and the dotted
field, because a wrong sign in a damping or added-mass entry does not crash a simulator: it
makes it quietly wrong, or unstable minutes later.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag, field_validator, model_validator

from auv_common.actuation import THRUSTER, Actuator
from auv_common.config import named_file, packaged_config_dir, read_mapping
from auv_common.nps_auv2_params import NpsAuv2Params, load_nps_auv2
from auv_common.rigid_body import is_positive_definite, rigid_body_mass_matrix
from auv_common.schema import (
    SENSORS_DESCRIPTION,
    FieldError,
    GeodeticOriginModel,
    Number,
    Section,
    Text,
    magnitude,
    number,
    validate,
    vector,
)

VEHICLE_DIR = packaged_config_dir(__file__, "auv_common", "vehicles")
MODELS = ("fossen", "nps_auv2")  # nps_auv2: fin-and-propeller SDV, loaded by nps_auv2.py
DEFAULT_GEODETIC_ORIGIN = (48.3904, -4.4861)  # Brest harbour; only used to print lat/lon

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")  # index = position in ν
_SYM_TOL = 1e-9

# Physical ranges, wide enough for any real AUV or ROV (a 24 kg iBubble to a 1000 t submersible);
# a value outside is a typo or a unit error and would make every state NaN from t = 0.
MAX_MASS = 1e6  # kg
# Physical minima: a 1 g body is far below any vehicle; 1e-300 kg would make M^-1 overflow at once.
MIN_MASS = 1e-3  # kg
# Smallest principal moment of inertia: a 1 g body a millimetre across (m r^2 = 1e-9 kg m^2)...
MIN_INERTIA = 1e-9  # kg m^2
# ...and the smallest / largest principal moment: a rod 1000 times longer than it is thick
# (~1e-6); thinner, and the rotational dynamics are too stiff to integrate (condition number).
MIN_INERTIA_RATIO = 1e-6
MAX_INERTIA = 1e9  # kg m^2, any entry of the inertia tensor
MAX_LENGTH = 1e3  # m: hull dimensions, CG/CB offsets, thruster positions
MAX_VOLUME = 1e4  # m^3
MAX_DENSITY = 1e4  # kg/m^3 (sea water 1025)
MAX_GRAVITY = 100.0  # m/s^2
MAX_COEFFICIENT = 1e9  # added-mass entries (kg, kg m, kg m^2) and damping coefficients (SI)
MAX_THRUST = 1e6  # N, forward and reverse limits
MAX_MOTOR_COEFFICIENT = 1e9  # motor transfer-function polynomial coefficients
MAX_THRUSTERS = 64


@dataclass(frozen=True, eq=False)
class Thruster:
    """One fixed thruster. position/direction in FRD about the body origin; thrust in N.

    The motor transfer function maps commanded to delivered thrust (s-domain polynomial
    coefficients, highest power first), e.g. the thesis's T200+ESC (0.618 s + 75.55)/(s + 77.34).
    """

    name: str
    position: np.ndarray
    direction: np.ndarray
    max_thrust: float
    min_thrust: float
    motor_num: tuple[float, ...] = (1.0,)
    motor_den: tuple[float, ...] = (1.0,)

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _frozen(self.position, (3,)))
        direction = np.asarray(self.direction, dtype=float)
        norm = float(np.linalg.norm(direction))
        if direction.shape != (3,) or not norm > 1e-9:
            raise ValueError(f"thruster {self.name!r}: direction must be a non-zero 3-vector")
        object.__setattr__(self, "direction", _frozen(direction / norm, (3,)))

    @property
    def dc_gain(self) -> float:
        """Steady-state delivered/commanded thrust of the motor TF (num(0)/den(0))."""
        return self.motor_num[-1] / self.motor_den[-1]


@dataclass(frozen=True, eq=False)
class VehicleParams:
    """Rigid body + hydrostatics + hydrodynamics + thrusters of one vehicle (SI, FRD body axes).

    inertia is about the centre of gravity; r_g, r_b are measured from the body origin.
    added_mass is M_A = -[X_udot ...] (positive definite), damping entries are >= 0 and
    enter as D(ν) = diag(linear) + diag(quadratic)·|ν|.
    """

    name: str
    mass: float
    inertia: np.ndarray
    r_g: np.ndarray
    r_b: np.ndarray
    volume: float
    rho: float
    gravity: float
    added_mass: np.ndarray
    linear_damping: np.ndarray
    quadratic_damping: np.ndarray
    thrusters: tuple[Thruster, ...] = ()
    length: float = 0.0
    width: float = 0.0
    height: float = 0.0
    sensors: dict[str, Any] = field(default_factory=dict)
    geodetic_origin: tuple[float, float] = DEFAULT_GEODETIC_ORIGIN
    model: str = "fossen"
    # Capabilities the nodes read instead of testing the description's type: the actuation back-end
    # that drives it (auv_control.actuation_backends) and whether it can turn in place (guidance).
    actuation: ClassVar[str] = "thrusters"
    turns_in_place: ClassVar[bool] = True
    # Indices into ν held at zero by the model (e.g. a 4-DOF ROV: (3, 4) = roll, pitch).
    locked_dofs: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        locked = tuple(sorted({int(i) for i in self.locked_dofs}))
        if any(i < 0 or i > 5 for i in locked) or len(locked) == 6:
            raise ValueError(f"locked_dofs must be distinct indices 0..5 leaving a free DOF, got {self.locked_dofs}")
        object.__setattr__(self, "locked_dofs", locked)
        for key, shape in (
            ("inertia", (3, 3)), ("r_g", (3,)), ("r_b", (3,)), ("added_mass", (6, 6)),
            ("linear_damping", (6,)), ("quadratic_damping", (6,)),
        ):
            object.__setattr__(self, key, _frozen(getattr(self, key), shape))
        object.__setattr__(self, "thrusters", tuple(self.thrusters))

    @property
    def actuators(self) -> tuple[Actuator, ...]:
        """What moves the vehicle: every thruster, travel [min_thrust, max_thrust] N (auv_common.actuation)."""
        return tuple(Actuator(t.name, THRUSTER, t.min_thrust, t.max_thrust) for t in self.thrusters)

    @property
    def weight(self) -> float:
        """W = m g (N)."""
        return self.mass * self.gravity

    @property
    def buoyancy(self) -> float:
        """B = ρ g ∇ (N)."""
        return self.rho * self.gravity * self.volume

    @property
    def rigid_body_mass_matrix(self) -> np.ndarray:
        """M_RB about the body origin (Fossen eq. 3.44): inertia moved from CG by the parallel-axis rule."""
        return rigid_body_mass_matrix(self.mass, self.inertia, self.r_g)

    @property
    def mass_matrix(self) -> np.ndarray:
        """M = M_RB + M_A: constant, symmetric positive definite."""
        return self.rigid_body_mass_matrix + self.added_mass


def _frozen(value: Any, shape: tuple[int, ...]) -> np.ndarray:
    array = np.array(value, dtype=float)
    if array.shape != shape:
        raise ValueError(f"expected shape {shape}, got {array.shape}")
    array.flags.writeable = False
    return array


def vehicle_file(name_or_path: str | Path) -> Path:
    """A path as given, or the packaged description of a bare vehicle name ("ibubble"); see config.named_file."""
    return named_file(name_or_path, VEHICLE_DIR, "vehicle")


# ------------------------------------------------------------------------------ schema


def _matrix_kind(value: Any) -> str:
    return "rows" if isinstance(value, list) and value and all(isinstance(r, list) for r in value) else "diagonal"


def _symmetric(value: list) -> list:
    """n diagonal values or n rows of n; must be symmetric to rounding."""
    matrix = np.array(value, dtype=float) if _matrix_kind(value) == "rows" else np.diag(value)
    scale = max(1.0, float(np.max(np.abs(matrix))))
    if np.max(np.abs(matrix - matrix.T)) > _SYM_TOL * scale:
        raise ValueError("must be symmetric")
    return value


def _as_matrix(value: list) -> np.ndarray:
    """The symmetrised matrix of a diagonal list or a list of rows."""
    matrix = np.array(value, dtype=float) if _matrix_kind(value) == "rows" else np.diag(np.array(value, dtype=float))
    return 0.5 * (matrix + matrix.T)


def square_matrix(n: int, limit: float) -> Any:
    """n diagonal entries or n rows of n, every |entry| <= limit, symmetric."""
    entry = magnitude(limit)
    return Annotated[
        Annotated[vector(entry, n), Tag("diagonal")] | Annotated[vector(vector(entry, n), n), Tag("rows")],
        Discriminator(_matrix_kind),
        AfterValidator(_symmetric),
    ]


Position = vector(magnitude(MAX_LENGTH), 3)


class GeometryModel(Section):
    """Outer envelope (m)."""

    length: number(gt=0.0, le=MAX_LENGTH)
    width: number(gt=0.0, le=MAX_LENGTH)
    height: number(gt=0.0, le=MAX_LENGTH)


class RigidBodyModel(Section):
    """Mass (kg), inertia about the CG (kg m^2: 3 principal values or a 3x3 matrix), CG r_g (m).

    Physical minima (why: below them the model is no body and M^-1 overflows or is ill-conditioned):
    mass >= 1e-3 kg (1 g); principal moments >= 1e-9 kg m^2 (1 g, 1 mm across) and >= 1e-6 of the
    largest (a rod 1000 times longer than thick); the rigid-body mass matrix M_RB is positive definite.
    """

    mass: number(ge=MIN_MASS, le=MAX_MASS)
    inertia: square_matrix(3, MAX_INERTIA)
    r_g: Position

    @field_validator("inertia")
    @classmethod
    def _real_body(cls, value: list) -> list:
        inertia = _as_matrix(value)
        if not is_positive_definite(inertia):
            raise ValueError(f"must be positive definite, eigenvalues {np.linalg.eigvalsh(inertia)}")
        a, b, c = np.linalg.eigvalsh(inertia)
        if a < MIN_INERTIA:
            raise ValueError(f"smallest principal moment {a:g} kg m^2 must be >= {MIN_INERTIA:g} kg m^2 "
                             "(a 1 g body 1 mm across)")
        if a < MIN_INERTIA_RATIO * c:
            raise ValueError(f"principal moments {a:g}, {c:g}: the smallest must be >= {MIN_INERTIA_RATIO:g} of the "
                             "largest (a rod 1000 times longer than thick; thinner is too stiff to integrate)")
        if c > a + b + 1e-9 * c:  # principal moments of any real body obey the triangle inequality
            raise ValueError(f"principal moments {a:g}, {b:g}, {c:g} violate I3 <= I1 + I2 (no real body)")
        return value


class HydrostaticsModel(Section):
    rho: number(gt=0.0, le=MAX_DENSITY)
    gravity: number(gt=0.0, le=MAX_GRAVITY)
    volume: number(gt=0.0, le=MAX_VOLUME)
    r_b: Position


Damping = vector(number(ge=0.0, le=MAX_COEFFICIENT), 6)  # >= 0: damping dissipates energy


class HydrodynamicsModel(Section):
    """M_A = -[X_udot ...] (6 values or 6x6, positive semi-definite); D = diag(linear) + diag(quadratic)|ν|."""

    added_mass: square_matrix(6, MAX_COEFFICIENT)
    linear_damping: Damping
    quadratic_damping: Damping

    @field_validator("added_mass")
    @classmethod
    def _positive_semi_definite(cls, value: list) -> list:
        M_A = _as_matrix(value)
        if np.min(np.linalg.eigvalsh(M_A)) < -_SYM_TOL * max(1.0, float(np.max(np.abs(M_A)))):
            raise ValueError("must be positive semi-definite (M_A = -[X_udot ...]: give -X_udot > 0, not X_udot)")
        return value


Coefficients = vector(magnitude(MAX_MOTOR_COEFFICIENT), max_length=8)  # a motor is a low-order TF


class MotorModel(Section):
    """Transfer function num(s)/den(s), coefficients highest power first: proper, stable, DC gain > 0."""

    num: Coefficients
    den: Coefficients

    @model_validator(mode="after")
    def _proper_stable(self) -> MotorModel:
        self.transfer_function()
        return self

    def transfer_function(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        num, den = np.array(self.num, dtype=float), np.array(self.den, dtype=float)
        if den.size == 0 or den[0] == 0.0:
            raise FieldError(("den",), f"leading coefficient must be non-zero, got {den.tolist()}")
        nonzero = np.flatnonzero(num)
        if nonzero.size == 0:
            raise FieldError(("num",), "must not be all zeros (the thruster would never deliver thrust)")
        num = num[nonzero[0]:]
        if num.size > den.size:
            raise FieldError(("num",), f"degree {num.size - 1} exceeds den degree {den.size - 1} (improper TF)")
        poles = np.roots(den)
        if poles.size and np.max(poles.real) >= 0.0:
            raise FieldError(("den",), f"poles {poles.tolist()} must lie in the open left half-plane (stable)")
        gain = num[-1] / den[-1]
        if not (math.isfinite(gain) and gain > 0.0):
            raise FieldError(("num",), f"DC gain num(0)/den(0) must be > 0, got {gain:g}")
        return tuple(float(v) for v in num), tuple(float(v) for v in den)


MaxThrust = number(gt=0.0, le=MAX_THRUST)
MinThrust = number(ge=-MAX_THRUST, lt=0.0)  # reverse thrust, N


class ThrusterDefaultsModel(Section):
    """Limits (N) and motor shared by every thruster that does not give its own."""

    max_thrust: MaxThrust | None = None
    min_thrust: MinThrust | None = None
    motor: MotorModel | None = None


class ThrusterModel(ThrusterDefaultsModel):
    """One fixed thruster: position (m) and direction in FRD about the body origin."""

    name: Text
    position: Position
    direction: vector(Number, 3)

    @field_validator("direction")
    @classmethod
    def _non_zero(cls, value: list) -> list:
        if not np.linalg.norm(value) > 1e-9:
            raise ValueError(f"must be a non-zero vector, got {value}")
        return value


class VehicleKind(BaseModel):
    """The `model:` key alone, read first: it picks the schema of the rest of the file."""

    model_config = ConfigDict(extra="ignore", strict=True)
    model: Literal[MODELS]


class VehicleModel(Section):
    """A Fossen-model vehicle file (config/vehicles/<name>.yaml, model: fossen); see VehicleParams."""

    model: Literal["fossen"]
    name: Text
    description: str | None = None  # one line for `auv list vehicles`
    geometry: GeometryModel
    rigid_body: RigidBodyModel
    hydrostatics: HydrostaticsModel
    hydrodynamics: HydrodynamicsModel
    thruster_defaults: ThrusterDefaultsModel = ThrusterDefaultsModel()
    # at least one: a thruster vehicle without thrusters has no actuator (nothing could steer it)
    thrusters: Annotated[list[ThrusterModel], Field(min_length=1, max_length=MAX_THRUSTERS,
                                                    description="1 to 64 thrusters: a thruster vehicle needs one")]
    sensors: Annotated[dict[str, Any], Field(description=SENSORS_DESCRIPTION)] = {}
    geodetic_origin: GeodeticOriginModel | None = None
    locked_dofs: list[Literal[DOF_NAMES]] = []

    @field_validator("locked_dofs")
    @classmethod
    def _distinct_and_one_free(cls, names: list[str]) -> list[str]:
        for i, name in enumerate(names):
            if name in names[:i]:
                raise FieldError((i,), f"{name!r} is listed twice")
        if len(names) == len(DOF_NAMES):
            raise ValueError("cannot lock all six DOFs")
        return names

    @field_validator("thrusters", mode="before")
    @classmethod
    def _actuated(cls, value: Any) -> Any:
        if isinstance(value, list) and not value:
            raise ValueError("must list at least one thruster: a thruster vehicle without one has no actuator")
        return value

    @model_validator(mode="after")
    def _consistent(self) -> VehicleModel:
        seen: dict[str, int] = {}
        for i, thruster in enumerate(self.thrusters):
            if thruster.name in seen:
                raise FieldError(("thrusters", i, "name"), f"duplicate thruster name {thruster.name!r} "
                                 f"(also thrusters[{seen[thruster.name]}].name)")
            seen[thruster.name] = i
            for key in ("max_thrust", "min_thrust", "motor"):
                if getattr(thruster, key) is None and getattr(self.thruster_defaults, key) is None:
                    raise FieldError(("thrusters", i, key), "is missing (give it here or in thruster_defaults)")
        params = self.build()
        if not is_positive_definite(params.rigid_body_mass_matrix):
            raise FieldError(("rigid_body",), "the rigid-body mass matrix M_RB (mass, inertia, r_g) is not "
                             "positive definite")
        if not is_positive_definite(params.mass_matrix):
            raise FieldError(("hydrodynamics", "added_mass"), "M_RB + M_A is not positive definite")
        return self

    def build(self) -> VehicleParams:
        defaults = self.thruster_defaults

        def pick(thruster: ThrusterModel, key: str) -> Any:
            value = getattr(thruster, key)
            return getattr(defaults, key) if value is None else value

        thrusters = tuple(
            Thruster(t.name, np.array(t.position), np.array(t.direction, dtype=float), pick(t, "max_thrust"),
                     pick(t, "min_thrust"), *pick(t, "motor").transfer_function())
            for t in self.thrusters
        )
        body, statics, hydro, geo = self.rigid_body, self.hydrostatics, self.hydrodynamics, self.geodetic_origin
        return VehicleParams(
            name=self.name, mass=body.mass, inertia=_as_matrix(body.inertia), r_g=np.array(body.r_g),
            r_b=np.array(statics.r_b), volume=statics.volume, rho=statics.rho, gravity=statics.gravity,
            added_mass=_as_matrix(hydro.added_mass), linear_damping=np.array(hydro.linear_damping),
            quadratic_damping=np.array(hydro.quadratic_damping), thrusters=thrusters,
            length=self.geometry.length, width=self.geometry.width, height=self.geometry.height,
            sensors=dict(self.sensors),
            geodetic_origin=DEFAULT_GEODETIC_ORIGIN if geo is None else (geo.latitude, geo.longitude),
            model=self.model, locked_dofs=tuple(DOF_NAMES.index(n) for n in self.locked_dofs),
        )


def load_vehicle(path: str | Path) -> VehicleParams | NpsAuv2Params:
    """Read and validate a vehicle file (path or packaged name); any defect raises ConfigError.

    Besides structure, types and finiteness, every number must lie in a physical range (module
    constants): mass 1e-3 <= m <= 1e6 kg; principal moments >= 1e-9 kg m^2 and >= 1e-6 of the
    largest; inertia entries <= 1e9 kg m^2; geometry, r_g, r_b and thruster
    positions <= 1e3 m; volume <= 1e4 m^3; rho <= 1e4 kg/m^3; gravity <= 100 m/s^2; added-mass and
    damping entries <= 1e9; thrust limits <= 1e6 N; motor TF coefficients <= 1e9; 1 to 64 thrusters.
    """
    data, source = read_mapping(vehicle_file(path))
    if validate(VehicleKind, data, source).model == "nps_auv2":
        return load_nps_auv2(data, source)
    return validate(VehicleModel, data, source).build()
