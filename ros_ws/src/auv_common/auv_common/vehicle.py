"""Vehicle description: physical parameters of a Fossen-model AUV and its strict YAML loader.

Everything the dynamics needs lives in one YAML file per vehicle (config/vehicles/<name>.yaml).
The loader refuses anything physically impossible at start-up, naming the file and the dotted
field, because a wrong sign in a damping or added-mass entry does not crash a simulator: it
makes it quietly wrong, or unstable minutes later.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from auv_common.config import (
    ConfigError,
    Fields,
    check_vector,
    load_yaml,
    named_file,
    packaged_config_dir,
    reject_unknown,
)
from auv_common.nps_auv2_params import NpsAuv2Params, load_nps_auv2
from auv_common.rigid_body import is_positive_definite, rigid_body_mass_matrix

VEHICLE_DIR = packaged_config_dir(__file__, "auv_common", "vehicles")
MODELS = ("fossen", "nps_auv2")  # nps_auv2: fin-and-propeller SDV, loaded by nps_auv2.py
DEFAULT_GEODETIC_ORIGIN = (48.3904, -4.4861)  # Brest harbour; only used to print lat/lon

# Unknown keys are rejected: a typo ("quadratic_dampng") must not silently fall back to nothing.
_TOP_KEYS = {
    "name", "model", "geometry", "rigid_body", "hydrostatics", "hydrodynamics",
    "thruster_defaults", "thrusters", "sensors", "geodetic_origin", "locked_dofs",
}
DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")  # index = position in ν
_THRUSTER_KEYS = {"name", "position", "direction", "max_thrust", "min_thrust", "motor"}
_THRUSTER_DEFAULT_KEYS = {"max_thrust", "min_thrust", "motor"}
_SYM_TOL = 1e-9

# Physical ranges, wide enough for any real AUV or ROV (a 24 kg iBubble to a 1000 t submersible);
# a value outside is a typo or a unit error and would make every state NaN from t = 0.
MAX_MASS = 1e6  # kg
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


def load_vehicle(path: str | Path) -> VehicleParams | NpsAuv2Params:
    """Read and validate a vehicle file (path or packaged name); any defect raises ConfigError.

    Besides structure, types and finiteness, every number must lie in a physical range (module
    constants): mass 0 < m <= 1e6 kg; inertia entries <= 1e9 kg m^2; geometry, r_g, r_b and thruster
    positions <= 1e3 m; volume <= 1e4 m^3; rho <= 1e4 kg/m^3; gravity <= 100 m/s^2; added-mass and
    damping entries <= 1e9; thrust limits <= 1e6 N; motor TF coefficients <= 1e9; <= 64 thrusters.
    """
    top, source = load_yaml(vehicle_file(path))
    if top.text("model", choices=MODELS) == "nps_auv2":
        return load_nps_auv2(top, source)
    reject_unknown(top, _TOP_KEYS)
    name = top.text("name")
    model = top.text("model", choices=MODELS)

    geometry = top.section("geometry")
    reject_unknown(geometry, {"length", "width", "height"})
    length, width, height = (
        geometry.number(k, positive=True, maximum=MAX_LENGTH) for k in ("length", "width", "height")
    )

    body = top.section("rigid_body")
    reject_unknown(body, {"mass", "inertia", "r_g"})
    mass = body.number("mass", positive=True, maximum=MAX_MASS)
    inertia = _bounded(body, "inertia", _square_matrix(body, "inertia", 3), MAX_INERTIA)
    _check_inertia(body, inertia)
    r_g = _bounded(body, "r_g", body.vector("r_g", 3), MAX_LENGTH)

    statics = top.section("hydrostatics")
    reject_unknown(statics, {"rho", "gravity", "volume", "r_b"})
    rho = statics.number("rho", positive=True, maximum=MAX_DENSITY)
    gravity = statics.number("gravity", positive=True, maximum=MAX_GRAVITY)
    volume = statics.number("volume", positive=True, maximum=MAX_VOLUME)
    r_b = _bounded(statics, "r_b", statics.vector("r_b", 3), MAX_LENGTH)

    hydro = top.section("hydrodynamics")
    reject_unknown(hydro, {"added_mass", "linear_damping", "quadratic_damping"})
    added_mass = _bounded(hydro, "added_mass", _square_matrix(hydro, "added_mass", 6), MAX_COEFFICIENT)
    linear = _non_negative(hydro, "linear_damping")
    quadratic = _non_negative(hydro, "quadratic_damping")

    thrusters = _thrusters(top)
    sensors = top.raw("sensors", {})
    if not isinstance(sensors, Mapping):
        raise top.error("sensors", f"must be a mapping, got {type(sensors).__name__}")
    origin = DEFAULT_GEODETIC_ORIGIN
    if top.has("geodetic_origin"):
        geo = top.section("geodetic_origin")
        reject_unknown(geo, {"latitude", "longitude"})
        origin = (
            geo.number("latitude", minimum=-90.0, maximum=90.0),
            geo.number("longitude", minimum=-180.0, maximum=180.0),
        )

    params = VehicleParams(
        name=name, mass=mass, inertia=inertia, r_g=r_g, r_b=r_b, volume=volume, rho=rho,
        gravity=gravity, added_mass=added_mass, linear_damping=linear, quadratic_damping=quadratic,
        thrusters=thrusters, length=length, width=width, height=height, sensors=dict(sensors),
        geodetic_origin=origin, model=model, locked_dofs=_locked_dofs(top),
    )
    _check_added_mass(hydro, params)
    return params


def _locked_dofs(top: Fields) -> tuple[int, ...]:
    """Optional `locked_dofs: [roll, pitch]`: names from DOF_NAMES, no repeats, at least one DOF left free."""
    names = top.items("locked_dofs", [])
    indices: list[int] = []
    for i, name in enumerate(names):
        if name not in DOF_NAMES:
            raise ConfigError(top.source, f"locked_dofs[{i}]", f"must be one of {list(DOF_NAMES)}, got {name!r}")
        if DOF_NAMES.index(name) in indices:
            raise ConfigError(top.source, f"locked_dofs[{i}]", f"{name!r} is listed twice")
        indices.append(DOF_NAMES.index(name))
    if len(indices) == len(DOF_NAMES):
        raise top.error("locked_dofs", "cannot lock all six DOFs")
    return tuple(sorted(indices))


def _square_matrix(fields: Fields, key: str, n: int) -> np.ndarray:
    """n diagonal values or an n x n list of lists; symmetric to rounding, returned symmetrised."""
    value = fields.raw(key)
    if isinstance(value, list) and value and all(isinstance(row, list) for row in value):
        if len(value) != n:
            raise fields.error(key, f"must be {n} numbers (diagonal) or {n} rows of {n}, got {len(value)} rows")
        matrix = np.array([check_vector(row, fields.source, f"{fields.name(key)}[{i}]", n) for i, row in
                           enumerate(value)])
    else:
        matrix = np.diag(fields.vector(key, n))
    scale = max(1.0, float(np.max(np.abs(matrix))))
    if np.max(np.abs(matrix - matrix.T)) > _SYM_TOL * scale:
        raise fields.error(key, "must be symmetric")
    return 0.5 * (matrix + matrix.T)


def _check_inertia(fields: Fields, inertia: np.ndarray) -> None:
    if not is_positive_definite(inertia):
        raise fields.error("inertia", f"must be positive definite, eigenvalues {np.linalg.eigvalsh(inertia)}")
    a, b, c = np.linalg.eigvalsh(inertia)
    if c > a + b + 1e-9 * c:  # principal moments of any real body obey the triangle inequality
        raise fields.error("inertia", f"principal moments {a:g}, {b:g}, {c:g} violate I3 <= I1 + I2 (no real body)")


def _check_added_mass(fields: Fields, params: VehicleParams) -> None:
    M_A = params.added_mass
    if np.min(np.linalg.eigvalsh(M_A)) < -_SYM_TOL * max(1.0, float(np.max(np.abs(M_A)))):
        raise fields.error(
            "added_mass", "must be positive semi-definite (M_A = -[X_udot ...]: give -X_udot > 0, not X_udot)"
        )
    if not is_positive_definite(params.mass_matrix):
        raise fields.error("added_mass", "M_RB + M_A is not positive definite")


def _non_negative(fields: Fields, key: str) -> np.ndarray:
    values = fields.vector(key, 6)
    for i, value in enumerate(values):
        if value < 0.0:
            raise ConfigError(fields.source, f"{fields.name(key)}[{i}]",
                              f"must be >= 0 (damping dissipates energy), got {value:g}")
    return _bounded(fields, key, values, MAX_COEFFICIENT)


def _bounded(fields: Fields, key: str, values: np.ndarray, limit: float) -> np.ndarray:
    """values (vector or matrix) with every |entry| <= limit, or ConfigError naming the first one outside."""
    outside = np.argwhere(np.abs(np.atleast_1d(values)) > limit)
    if outside.size:
        index = tuple(int(i) for i in outside[0])
        where = "".join(f"[{i}]" for i in index)
        raise ConfigError(fields.source, f"{fields.name(key)}{where}",
                          f"magnitude must be <= {limit:g}, got {float(np.atleast_1d(values)[index]):g}")
    return values


def _thrusters(top: Fields) -> tuple[Thruster, ...]:
    defaults = top.section("thruster_defaults", {})
    reject_unknown(defaults, _THRUSTER_DEFAULT_KEYS)
    entries = top.items("thrusters")
    if len(entries) > MAX_THRUSTERS:
        raise top.error("thrusters", f"at most {MAX_THRUSTERS} thrusters, got {len(entries)}")
    thrusters: list[Thruster] = []
    seen: dict[str, str] = {}
    for i, entry in enumerate(entries):
        item = Fields(entry, top.source, f"{top.name('thrusters')}[{i}]")
        reject_unknown(item, _THRUSTER_KEYS)
        name = item.text("name")
        if name in seen:
            raise item.error("name", f"duplicate thruster name {name!r} (also {seen[name]})")
        seen[name] = item.name("name")
        position = _bounded(item, "position", item.vector("position", 3), MAX_LENGTH)
        direction = item.vector("direction", 3)
        if not np.linalg.norm(direction) > 1e-9:
            raise item.error("direction", f"must be a non-zero vector, got {direction.tolist()}")
        max_thrust = _pick(item, defaults, "max_thrust").number("max_thrust", positive=True, maximum=MAX_THRUST)
        min_src = _pick(item, defaults, "min_thrust")
        min_thrust = min_src.number("min_thrust", minimum=-MAX_THRUST)
        if not min_thrust < 0.0:
            raise min_src.error("min_thrust", f"must be < 0 (reverse thrust, N), got {min_thrust:g}")
        num, den = _motor(_pick(item, defaults, "motor").section("motor"))
        thrusters.append(Thruster(name, position, direction, max_thrust, min_thrust, num, den))
    return tuple(thrusters)


def _pick(item: Fields, defaults: Fields, key: str) -> Fields:
    if item.has(key):
        return item
    if defaults.has(key):
        return defaults
    raise item.error(key, "is missing (give it here or in thruster_defaults)")


def _motor(motor: Fields) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """A proper, stable transfer function with positive DC gain, or ConfigError naming num/den."""
    reject_unknown(motor, {"num", "den"})
    num = _bounded(motor, "num", motor.vector("num"), MAX_MOTOR_COEFFICIENT)
    den = _bounded(motor, "den", motor.vector("den"), MAX_MOTOR_COEFFICIENT)
    if num.size > 8 or den.size > 8:
        raise motor.error("den" if den.size > 8 else "num", "at most 8 coefficients (a motor is a low-order TF)")
    if den.size == 0 or den[0] == 0.0:
        raise motor.error("den", f"leading coefficient must be non-zero, got {den.tolist()}")
    nonzero = np.flatnonzero(num)
    if nonzero.size == 0:
        raise motor.error("num", "must not be all zeros (the thruster would never deliver thrust)")
    num = num[nonzero[0]:]
    if num.size > den.size:
        raise motor.error("num", f"degree {num.size - 1} exceeds den degree {den.size - 1} (improper TF)")
    poles = np.roots(den)
    if poles.size and np.max(poles.real) >= 0.0:
        raise motor.error("den", f"poles {poles.tolist()} must lie in the open left half-plane (stable)")
    gain = num[-1] / den[-1]
    if not (math.isfinite(gain) and gain > 0.0):
        raise motor.error("num", f"DC gain num(0)/den(0) must be > 0, got {gain:g}")
    return tuple(float(v) for v in num), tuple(float(v) for v in den)
