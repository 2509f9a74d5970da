"""SDV / NPS AUV II model: the file is the thesis's listing, units convert, bad files fail loudly.

Numbers marked "notes" are from shared/reference/notes/seed_000_notes.md (Chism 1990, §1.2-§1.4),
computed there in the thesis's ft-slug-lbf units, independently of this code.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from auv_common.config import ConfigError
from auv_common.nav_types import NavState
from auv_common.nps_auv2_params import FT, LBF, POWER, SLUG, NpsAuv2Params
from auv_common.rotations import quaternion_from_euler, rotation_matrix
from auv_common.vehicle import VEHICLE_DIR, VehicleParams, load_vehicle
from auv_dynamics.fossen import FossenModel, coriolis_from_mass
from auv_dynamics.integrator import step_vehicle
from auv_dynamics.models import ThrusterVehicleModel, VehicleModel, make_vehicle_model
from auv_dynamics.nps_auv2 import NpsAuv2Model, trapezoid_weights
from auv_dynamics.simulator import SimClock, Simulator
from auv_dynamics.simulator_node import actuators_from_joint_state

pytestmark = pytest.mark.unit

SDV = VEHICLE_DIR / "sdv.yaml"
# The listing's station table, inches (notes §1.6)
STATIONS_IN = [-105.9, -99.3, -87.3, -66.3, 72.7, 83.2, 91.2, 99.2, 103.2]
HEIGHTS_IN = [0.0, 8.24, 19.76, 29.36, 31.85, 27.84, 21.44, 12.00, 0.0]


@pytest.fixture(scope="module")
def sdv() -> NpsAuv2Params:
    return load_vehicle("sdv")


@pytest.fixture(scope="module")
def sdv_feet(tmp_path_factory) -> NpsAuv2Params:
    """The same file read with `units: si`: every number stays in ft, slug, lbf (a consistent system)."""
    path = tmp_path_factory.mktemp("sdv") / "sdv_feet.yaml"
    path.write_text(_sub(SDV.read_text(), r"(?m)^units: imperial", "units: si"))
    return load_vehicle(path)


def _sub(text: str, pattern: str, replacement: str) -> str:
    new, count = re.subn(pattern, replacement, text, count=1)
    assert count == 1, f"pattern {pattern!r} not found"
    return new


def _state(u=1.5, v=0.2, w=-0.1, p=0.05, q=-0.03, r=0.08, euler=(0.1, -0.05, 0.7)) -> np.ndarray:
    return np.concatenate([[1.0, -2.0, 3.0], quaternion_from_euler(*euler), [u, v, w, p, q, r]])


# --------------------------------------------------------------------------- the file


def test_sdv_file_loads_with_the_listing_values_in_si(sdv: NpsAuv2Params) -> None:
    assert sdv.name == "sdv" and sdv.model == "nps_auv2"
    assert sdv.length == pytest.approx(17.4 * 0.3048, rel=1e-12)  # 5.30352 m
    assert sdv.weight == pytest.approx(12000.0 * LBF, rel=1e-12) == sdv.buoyancy  # W = B = 53,378.7 N
    assert sdv.rho == pytest.approx(1.94 * SLUG / FT**3, rel=1e-12)  # 999.8 kg/m³
    assert sdv.gravity == pytest.approx(32.2 * FT, rel=1e-12)
    np.testing.assert_allclose(sdv.r_g, [0.0, 0.0, 0.2 * FT], atol=1e-15)  # bottom-heavy: CG below CB
    np.testing.assert_allclose(sdv.r_b, np.zeros(3), atol=0.0)
    inertia_si = SLUG * FT**2
    np.testing.assert_allclose(np.diag(sdv.inertia), np.array([1500.0, 10000.0, 10000.0]) * inertia_si, rtol=1e-12)
    # Gertler–Hagen products Ixy = Ixz = Iyz = -10 slug·ft² enter the tensor as -I_ij
    off = sdv.inertia[~np.eye(3, dtype=bool)]
    np.testing.assert_allclose(off, 10.0 * inertia_si, rtol=1e-12)
    assert len(sdv.coefficients) == len(POWER) == 94
    assert sdv.coefficients["Ydr"] == 2.7e-2 and sdv.coefficients["Ndr"] == -1.3e-2
    np.testing.assert_allclose(sdv.stations, np.array(STATIONS_IN) / 12.0 * FT, rtol=1e-9)
    np.testing.assert_allclose(sdv.heights, np.array(HEIGHTS_IN) / 12.0 * FT, rtol=1e-9, atol=0.0)
    np.testing.assert_array_equal(sdv.heights, sdv.breadths)
    # span 209.1 in = 17.43 ft ≈ L, the notes' reason for reading -105.9, not "-165.9" (§1.6)
    assert sdv.stations[-1] - sdv.stations[0] == pytest.approx(sdv.length, rel=2e-3)
    assert sdv.speed_per_rpm == pytest.approx(0.012 * FT, rel=1e-12)
    assert sdv.disc_area == pytest.approx(2.0 * FT**2, rel=1e-12)
    assert sdv.fin_limits == (0.4, 0.4, 0.4) and sdv.max_rpm == 500.0
    assert set(sdv.sensors) == {"imu", "dvl", "dvl_water", "pressure", "usbl", "gps"}
    assert sdv.sensors == load_vehicle("ibubble").sensors


def test_mass_from_weight_agrees_in_both_unit_systems(sdv: NpsAuv2Params, sdv_feet: NpsAuv2Params) -> None:
    assert sdv_feet.mass == pytest.approx(12000.0 / 32.2, rel=1e-12)  # 372.67 slug (notes §1.2)
    assert sdv.mass == pytest.approx(sdv_feet.mass * SLUG, rel=1e-12)  # 5,438.7 kg
    assert sdv.mass == pytest.approx(5438.7, abs=0.05)


def test_every_dimensional_coefficient_converts_with_its_power_of_length(
    sdv: NpsAuv2Params, sdv_feet: NpsAuv2Params
) -> None:
    """(ρ/2)L^k has units mass·length^(k-3): slug·ft^(k-3) -> kg·m^(k-3)."""
    for name, k in POWER.items():
        assert sdv.dimensional(name) == pytest.approx(sdv_feet.dimensional(name) * SLUG * FT ** (k - 3), rel=1e-12)
    # notes §1.3 [D] table, slug–ft–s
    for name, value in (("Yv", -29.368), ("Yr", 153.30), ("Ydr", 7.9293), ("Nv", -37.814), ("Nr", -1422.62),
                        ("Ndr", -66.430), ("Yvdot", -281.05), ("Yrdot", 106.70), ("Nrdot", -5260.1),
                        ("Xudot", -38.84)):
        assert sdv_feet.dimensional(name) == pytest.approx(value, rel=2e-4), name


def test_mass_matrix_is_the_listings(sdv: NpsAuv2Params, sdv_feet: NpsAuv2Params) -> None:
    M = sdv_feet.mass_matrix
    # notes §1.4 planar numbers, slug and ft
    assert M[1, 1] == pytest.approx(653.72, abs=0.01)
    assert M[1, 5] == pytest.approx(-106.70, abs=0.01) and M[5, 1] == pytest.approx(-106.70, abs=0.01)
    assert M[5, 5] == pytest.approx(15260.1, abs=0.1)
    assert M[0, 0] == pytest.approx(411.51, abs=0.01)
    m, zg = sdv_feet.mass, 0.2
    assert M[0, 4] == pytest.approx(m * zg) and M[4, 0] == pytest.approx(m * zg)  # M15 = M51 = m zG
    r4 = 0.5 * 1.94 * 17.4**4
    assert M[1, 3] == pytest.approx(-m * zg - r4 * 1.2e-4)  # M24 = -m zG - (ρ/2)L⁴ Ypdot
    assert M[3, 1] == pytest.approx(-m * zg - r4 * 1.3e-4)  # M42 = -m zG - (ρ/2)L⁴ Kvdot
    asym = M - M.T
    asym[1, 3] = asym[3, 1] = 0.0
    np.testing.assert_allclose(asym, 0.0, atol=1e-9)  # Kvdot ≠ Ypdot is the only asymmetry
    assert np.min(np.linalg.eigvalsh(0.5 * (M + M.T))) > 0.0
    # SI matrix = slug·ft^(a+b) scaling of the feet one, a, b = 0 (translation) or 1 (rotation)
    power = np.add.outer([0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1])
    np.testing.assert_allclose(sdv.mass_matrix, M * SLUG * FT**power, rtol=1e-12, atol=1e-9)


def test_a_force_computed_in_feet_and_in_si_agrees_after_conversion(
    sdv: NpsAuv2Params, sdv_feet: NpsAuv2Params
) -> None:
    """The whole right-hand side, every term at once: the equations are unit-consistent."""
    feet, si = NpsAuv2Model(sdv_feet), NpsAuv2Model(sdv)
    x_ft = _state(u=5.0, v=0.6, w=-0.4)
    x_si = x_ft.copy()
    x_si[0:3] *= FT
    x_si[7:10] *= FT
    act = np.array([0.12, -0.08, 0.05, 430.0])
    current_ft = np.array([0.8, -1.1, 0.2])
    F_ft = feet.generalized_force(x_ft, act, current_ft)
    F_si = si.generalized_force(x_si, act, current_ft * FT)
    np.testing.assert_allclose(F_si, F_ft * np.array([LBF] * 3 + [LBF * FT] * 3), rtol=1e-10)
    a_ft = feet.acceleration(x_ft, act, current_ft)
    a_si = si.acceleration(x_si, act, current_ft * FT)
    np.testing.assert_allclose(a_si, a_ft * np.array([FT] * 3 + [1.0] * 3), rtol=1e-10)
    assert np.all(np.abs(F_si) > 1.0)  # every DOF actually loaded, so the check means something


# --------------------------------------------------------------------------- the equations


def _bare(params: NpsAuv2Params, **changes) -> NpsAuv2Model:
    """The model with every hydrodynamic term switched off: rigid body + restoring only."""
    zero = dict.fromkeys(params.coefficients, 0.0)
    return NpsAuv2Model(dataclasses.replace(params, coefficients=zero, cdy=0.0, cdz=0.0, cd0=0.0, cd2=0.0, **changes))


def test_listing_rigid_body_terms_equal_fossen_coriolis_and_restoring(sdv: NpsAuv2Params) -> None:
    """FP(1)-FP(6) without hydrodynamics = -C_RB(ν)ν + [(W-B)k; (W r_g - B r_b) × k] (Fossen Thm 3.2)."""
    r_g, r_b = np.array([0.05, -0.03, 0.2]), np.array([-0.02, 0.01, 0.0])
    model = _bare(sdv, r_g=r_g, r_b=r_b, buoyancy=sdv.weight * 1.01)
    x = _state()
    nu = x[7:13]
    M_rb = model.params.rigid_body_mass_matrix
    k = rotation_matrix(x[3:7]).T @ np.array([0.0, 0.0, 1.0])
    W, B = model.params.weight, model.params.buoyancy
    expected = -coriolis_from_mass(M_rb, nu) @ nu + np.concatenate([(W - B) * k, np.cross(W * r_g - B * r_b, k)])
    np.testing.assert_allclose(model.generalized_force(x, [0.0, 0.0, 0.0, 0.0]), expected, rtol=1e-12, atol=1e-9)


def test_cross_flow_drag_is_the_trapezoid_strip_integral(sdv: NpsAuv2Params) -> None:
    model = NpsAuv2Model(sdv)
    x, h = np.asarray(sdv.stations), np.asarray(sdv.heights)
    half_rho = 0.5 * sdv.rho
    v, r = 0.3, 0.05
    Y, Z, M, N = model.cross_flow(v, 0.0, 0.0, r)
    lateral = v + x * r
    np.testing.assert_allclose(
        [Y, N], [-half_rho * sdv.cdy * np.trapezoid(h * lateral * np.abs(lateral), x),
                 -half_rho * sdv.cdy * np.trapezoid(h * lateral * np.abs(lateral) * x, x)], rtol=1e-12)
    assert Z == 0.0 and M == 0.0
    assert Y * v < 0.0  # drag opposes the motion
    w, q = 0.2, -0.04
    Y, Z, M, N = model.cross_flow(0.0, w, q, 0.0)
    vertical = w - x * q
    np.testing.assert_allclose(
        [Z, M], [-half_rho * sdv.cdz * np.trapezoid(h * vertical * np.abs(vertical), x),
                 half_rho * sdv.cdz * np.trapezoid(h * vertical * np.abs(vertical) * x, x)], rtol=1e-12)
    assert Y == 0.0 and N == 0.0 and Z * w < 0.0
    np.testing.assert_allclose(trapezoid_weights(x) @ h, np.trapezoid(h, x), rtol=1e-14)


def test_propeller_law_zero_at_design_point_and_limits(sdv: NpsAuv2Params) -> None:
    model = NpsAuv2Model(sdv)
    x_prop, eps = model.propulsion(6.0 * FT, 500.0)  # η = 0.012·500/6 = 1
    assert x_prop == pytest.approx(0.0, abs=1e-15) and eps == pytest.approx(0.0, abs=1e-12)
    x_prop, eps = model.propulsion(6.0 * FT, 0.0)  # no thrust: pure drag, ε = -1
    assert x_prop < 0.0 and eps == pytest.approx(-1.0)
    reynolds = 6.0 * FT * sdv.length / sdv.viscosity
    assert reynolds == pytest.approx(6.0 * 17.4 / 8.47e-4, rel=1e-12)  # Re is unit-free
    assert x_prop == pytest.approx(-(0.00385 + 1.296e-17 * (reynolds - 1.2e7) ** 2))
    # the X1TEST guard: below 0.1 ft/s the law is evaluated at 0.1 ft/s, so η stays finite
    assert model.propulsion(0.0, 500.0) == model.propulsion(0.05 * FT, 500.0) == model.propulsion(0.1 * FT, 500.0)


def test_actuators_beyond_the_limits_are_clipped(sdv: NpsAuv2Params) -> None:
    model = NpsAuv2Model(sdv)
    x = _state()
    np.testing.assert_array_equal(model.generalized_force(x, [1.0, -0.9, 2.0, 900.0]),
                                  model.generalized_force(x, [0.4, -0.4, 0.4, 500.0]))
    np.testing.assert_array_equal(model.clamp([1.0, -0.9, 0.1, -900.0]), [0.4, -0.4, 0.1, -500.0])
    assert not np.array_equal(model.generalized_force(x, [0.3, 0.0, 0.0, 500.0]),
                              model.generalized_force(x, [0.4, 0.0, 0.0, 500.0]))


def test_motion_relative_to_the_water_does_not_depend_on_the_current(sdv: NpsAuv2Params) -> None:
    """Galilean invariance: in a uniform current c, p(t) - c t and ν - R^T c evolve as in still water."""
    model = NpsAuv2Model(sdv)
    current = np.array([0.4, -0.3, 0.05])
    act = np.array([0.1, 0.05, -0.05, 400.0])
    still = _state(euler=(0.05, 0.02, 0.3))
    moving = still.copy()
    moving[7:10] += rotation_matrix(still[3:7]).T @ current
    dt = 0.05
    for _ in range(400):
        still = step_vehicle(model, still, act, dt)
        moving = step_vehicle(model, moving, act, dt, current)
    t = 400 * dt
    np.testing.assert_allclose(moving[0:3] - current * t, still[0:3], atol=1e-8)
    np.testing.assert_allclose(moving[3:7], still[3:7], atol=1e-10)
    relative = moving[7:13].copy()
    relative[0:3] -= rotation_matrix(moving[3:7]).T @ current
    np.testing.assert_allclose(relative, still[7:13], atol=1e-10)


# --------------------------------------------------------------------------- the model interface


def test_models_satisfy_the_protocol_and_dispatch_on_the_params(sdv: NpsAuv2Params) -> None:
    ibubble = load_vehicle("ibubble")
    assert isinstance(ibubble, VehicleParams)
    thruster = make_vehicle_model(ibubble)
    finned = make_vehicle_model(sdv)
    assert isinstance(thruster, ThrusterVehicleModel) and isinstance(finned, NpsAuv2Model)
    assert isinstance(thruster, VehicleModel) and isinstance(finned, VehicleModel)
    assert thruster.actuator_names == tuple(f"T{i}" for i in range(1, 8))
    assert thruster.actuator_kinds == ("thruster",) * 7
    assert finned.actuator_names == ("rudder", "stern_planes", "bow_planes", "propeller")
    assert finned.actuator_kinds == ("fin", "fin", "fin", "propeller")
    with pytest.raises(TypeError):
        make_vehicle_model(object())  # type: ignore[arg-type]


def test_thruster_model_is_fossen_under_allocated_thrust() -> None:
    ibubble = load_vehicle("ibubble")
    model, fossen = ThrusterVehicleModel(ibubble), FossenModel(ibubble)
    thrust = np.array([10.0, -5.0, 3.0, 7.0, -2.0, 4.0, 1.0])
    x = _state(u=0.3, v=0.05, w=0.02)
    current = np.array([0.1, 0.2, 0.0])
    tau = model.B @ thrust
    np.testing.assert_array_equal(model.derivative(x, thrust, current), fossen.derivative(x, tau, current))
    np.testing.assert_array_equal(model.acceleration(x, thrust, current), fossen.acceleration(x, tau, current))
    np.testing.assert_array_equal(model.wrench(thrust), tau)


def test_simulator_flies_the_sdv_on_its_actuator_vector(sdv: NpsAuv2Params) -> None:
    sim = Simulator(sdv, SimClock.from_rates(10.0, 100.0), 1, NavState(position_ned=np.array([0.0, 0.0, 5.0])))
    assert sim.actuators.shape == (4,)
    sim.initial_samples()
    sim.set_actuators(np.array([0.0, 0.0, 0.0, 500.0]))
    for _ in range(50):
        sim.advance()
    assert sim.state().velocity_body[0] > 0.2  # 5 s of full rpm from rest
    with pytest.raises(ValueError):
        sim.set_actuators(np.zeros(7))
    with pytest.raises(ValueError):
        sim.set_actuators(np.array([0.0, math.nan, 0.0, 0.0]))
    thruster_sim = Simulator(load_vehicle("ibubble"), SimClock.from_rates(10.0, 100.0), 1, NavState())
    assert thruster_sim.model.actuator_names == tuple(f"T{i}" for i in range(1, 8))


def _joint_state(names, position=(), velocity=(), effort=()) -> JointState:
    msg = JointState()
    msg.name = list(names)
    msg.position = [float(v) for v in position]
    msg.velocity = [float(v) for v in velocity]
    msg.effort = [float(v) for v in effort]
    return msg


def test_joint_state_maps_fins_to_position_and_propeller_rpm_to_velocity(sdv: NpsAuv2Params) -> None:
    model = NpsAuv2Model(sdv)
    names = ["propeller", "rudder", "stern_planes", "bow_planes"]  # any order: looked up by name
    rad_s = 500.0 * 2.0 * math.pi / 60.0
    values, problem = actuators_from_joint_state(
        model, _joint_state(names, position=[0.0, 0.1, -0.05, 0.05], velocity=[rad_s, 0.0, 0.0, 0.0]))
    assert problem == ""
    np.testing.assert_allclose(values, [0.1, -0.05, 0.05, 500.0], rtol=1e-12)
    values, problem = actuators_from_joint_state(model, _joint_state(names, position=[0.0, 0.1, -0.05, 0.05]))
    assert values is None and "propeller.velocity" in problem
    values, problem = actuators_from_joint_state(
        model, _joint_state(names[:3], position=[0.0, 0.1, -0.05], velocity=[rad_s, 0.0, 0.0]))
    assert values is None and "bow_planes.position" in problem
    values, problem = actuators_from_joint_state(
        model, _joint_state(names, position=[0.0, math.nan, 0.0, 0.0], velocity=[rad_s, 0.0, 0.0, 0.0]))
    assert values is None and "non-finite" in problem


def test_joint_state_maps_thrusters_to_effort() -> None:
    model = ThrusterVehicleModel(load_vehicle("ibubble"))
    names = [f"T{i}" for i in range(7, 0, -1)]
    values, _ = actuators_from_joint_state(model, _joint_state(names, effort=range(7, 0, -1)))
    np.testing.assert_array_equal(values, np.arange(1.0, 8.0))
    values, problem = actuators_from_joint_state(model, _joint_state(names, position=range(7)))
    assert values is None and "T1.effort" in problem


# --------------------------------------------------------------------------- bad files

# (name, regex on sdv.yaml, replacement, dotted field the error must name)
BAD_FILES = [
    ("missing_coefficient", r"    Yr: 3.0e-2 .*\n", "", "hydrodynamics.Y.Yr"),
    ("missing_table", r"  K:\n(    .*\n)+", "", "hydrodynamics.K"),
    ("typo_coefficient", r"    Xvv:", "    Xvvv:", "hydrodynamics.X.Xvvv"),
    ("text_coefficient", r"Nr: -1.6e-2", "Nr: strong", "hydrodynamics.N.Nr"),
    ("negative_added_mass", r"Yvdot: -5.5e-2", "Yvdot: 5.5e-2", "hydrodynamics.Y.Yvdot"),
    ("indefinite_mass_matrix", r"Yrdot: 1.2e-3", "Yrdot: 5.0e-1", "hydrodynamics"),
    ("indefinite_inertia", r"Ix: 1500.0", "Ix: -1500.0", "body.inertia"),
    ("unknown_model", r"(?m)^model: nps_auv2", "model: nps_auv3", "model"),
    ("unknown_units", r"(?m)^units: imperial", "units: cubits", "units"),
    ("missing_units", r"(?m)^units: imperial\n", "", "units"),
    ("zero_length", r"length: 17.4", "length: 0", "body.length"),
    ("unsorted_stations", r"stations: \[-8.825, -8.275", "stations: [-8.275, -8.825", "cross_flow.stations"),
    ("short_heights", r"heights: \[0.0, ", "heights: [", "cross_flow.heights"),
    ("negative_breadth", r"breadths: \[0.0, 0.68", "breadths: [0.0, -0.68", "cross_flow.breadths[1]"),
    ("negative_fin_limit", r"rudder: \{limit: 0.4\}", "rudder: {limit: -0.4}", "actuators.rudder.limit"),
    ("missing_propeller", r"  propeller: \{limit: 500.0\} .*\n", "", "actuators.propeller"),
    ("unknown_top_key", r"(?m)^name: sdv", "name: sdv\nthrusters: []", "thrusters"),
    ("missing_sensors", r"\nsensors:\n(  .*\n)+", "\n", "sensors"),
]


@pytest.mark.parametrize(("label", "pattern", "replacement", "field"), BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_sdv_file_raises_config_error_naming_file_and_field(
    tmp_path: Path, label: str, pattern: str, replacement: str, field: str
) -> None:
    path = tmp_path / f"bad_{label}.yaml"
    path.write_text(_sub(SDV.read_text(), pattern, replacement))
    with pytest.raises(ConfigError) as info:
        load_vehicle(path)
    assert info.value.field == field
    assert path.name in str(info.value)
    assert f"'{field}'" in str(info.value)
