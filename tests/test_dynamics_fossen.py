"""Fossen model: equilibria, terminal speeds, calibration, restoring, current and Coriolis physics."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import ellipk

from auv_common.actuators import allocation_matrix, max_pure_wrench
from auv_common.rotations import euler_from_quaternion, quaternion_from_euler, rotation_matrix
from auv_common.vehicle import VehicleParams, load_vehicle
from auv_dynamics.environment import ConstantCurrent, CurrentModel
from auv_dynamics.fossen import NU, POS, QUAT, FossenModel
from auv_dynamics.integrator import step_vehicle

pytestmark = pytest.mark.unit

DT = 0.01


@pytest.fixture(scope="module")
def ibubble() -> VehicleParams:
    return load_vehicle("ibubble")


def neutral(params: VehicleParams, **changes) -> VehicleParams:
    """B = W and CB at CG: no hydrostatic force or moment in any attitude."""
    return dataclasses.replace(params, volume=params.mass / params.rho, r_b=params.r_g, **changes)


def state(nu=(0, 0, 0, 0, 0, 0), q=(1.0, 0.0, 0.0, 0.0), p=(0.0, 0.0, 0.0)) -> np.ndarray:
    return np.concatenate([p, q, nu]).astype(float)


def simulate(model, x, tau, duration, dt=DT, current=None, record=False):
    x = np.array(x, dtype=float)
    tau = np.asarray(tau, dtype=float)
    history = [x]
    for _ in range(round(duration / dt)):
        x = step_vehicle(model, x, tau, dt, current)
        if record:
            history.append(x)
    return np.array(history) if record else x


def terminal_speed(d_lin: float, d_quad: float, force: float) -> float:
    """Positive root of d_quad u² + d_lin u = F."""
    return (-d_lin + math.sqrt(d_lin * d_lin + 4.0 * d_quad * force)) / (2.0 * d_quad)


def test_neutral_vehicle_at_rest_stays_at_rest(ibubble: VehicleParams) -> None:
    model = FossenModel(neutral(ibubble))
    x0 = state(q=quaternion_from_euler(0.1, -0.2, 1.0), p=(3.0, -2.0, 5.0))
    x = simulate(model, x0, np.zeros(6), 60.0)
    assert np.linalg.norm(x[POS] - x0[POS]) < 1e-9
    assert np.max(np.abs(x[NU])) < 1e-12
    np.testing.assert_allclose(x[QUAT], x0[QUAT], atol=1e-12)


@pytest.mark.parametrize(("dof", "force"), [(0, 40.0), (1, 20.0), (2, 25.0), (5, 3.0)],
                         ids=["surge", "sway", "heave", "yaw"])
def test_constant_thrust_converges_to_analytic_terminal_speed(ibubble: VehicleParams, dof: int, force: float) -> None:
    params = neutral(ibubble)
    model = FossenModel(params)
    tau = np.zeros(6)
    tau[dof] = force
    x = simulate(model, state(), tau, 60.0)
    expected = terminal_speed(params.linear_damping[dof], params.quadratic_damping[dof], force)
    assert x[NU][dof] == pytest.approx(expected, rel=1e-4)
    others = np.delete(x[NU], dof)
    assert np.max(np.abs(others)) < 1e-9  # a pure force gives a pure motion (diagonal, symmetric vehicle)


def _full_thrust(params: VehicleParams, dof: int) -> tuple[float, np.ndarray]:
    """Largest pure delivered wrench in `dof` from the file's thrusters, limits and motor DC gains."""
    gains = np.array([t.dc_gain for t in params.thrusters])
    B_delivered = allocation_matrix(params.thrusters) * gains
    direction = np.eye(6)[dof]
    s, command = max_pure_wrench(
        B_delivered, [t.min_thrust for t in params.thrusters], [t.max_thrust for t in params.thrusters], direction
    )
    tau = B_delivered @ command
    np.testing.assert_allclose(tau, s * direction, atol=1e-9)
    return s, tau


@pytest.mark.parametrize(("dof", "speed", "buoyant"), [(0, 0.823, True), (1, 0.298, True), (2, 0.605, False)],
                         ids=["surge_table_2_1", "sway_table_2_1", "heave_table_2_2"])
def test_calibrated_ibubble_reaches_thesis_speeds_at_full_thrust(
    ibubble: VehicleParams, dof: int, speed: float, buoyant: bool
) -> None:
    params = ibubble if buoyant else neutral(ibubble)  # heave was calibrated at neutral buoyancy
    _, tau = _full_thrust(params, dof)
    x = simulate(FossenModel(params), state(), tau, 60.0)
    assert x[NU][dof] == pytest.approx(speed, rel=5e-3)


def test_full_thrust_values_follow_from_the_thruster_limits(ibubble: VehicleParams) -> None:
    gain = 75.55 / 77.34
    a = math.radians(30.0)
    assert _full_thrust(ibubble, 0)[0] == pytest.approx(4 * math.cos(a) * 36.3 * gain, rel=1e-9)
    assert _full_thrust(ibubble, 1)[0] == pytest.approx(4 * math.sin(a) * 28.4 * gain, rel=1e-9)
    assert _full_thrust(ibubble, 2)[0] == pytest.approx(3 * 36.3 * gain, rel=1e-9)


def test_rolled_vehicle_rights_itself(ibubble: VehicleParams) -> None:
    model = FossenModel(ibubble)
    x0 = state(q=quaternion_from_euler(math.radians(20.0), 0.0, 0.0))
    assert model.acceleration(x0, np.zeros(6))[3] < 0.0  # restoring moment opposes the roll
    x = simulate(model, x0, np.zeros(6), 30.0)
    roll, pitch, _ = euler_from_quaternion(x[QUAT])
    assert abs(roll) < math.radians(0.2)
    assert abs(pitch) < math.radians(0.2)


def test_undamped_roll_period_matches_pendulum(ibubble: VehicleParams) -> None:
    """(Ixx + Kpdot) φ̈ = -B·BG sin φ: small-angle period within 15 %, exact elliptic period within 0.2 %."""
    zero = np.zeros(6)
    params = neutral(ibubble, linear_damping=zero, quadratic_damping=zero)
    params = dataclasses.replace(params, r_b=np.array([0.0, 0.0, -0.02]))
    phi0 = math.radians(20.0)
    history = simulate(FossenModel(params), state(q=quaternion_from_euler(phi0, 0, 0)), zero, 20.0, 0.005,
                       record=True)
    roll = np.array([euler_from_quaternion(q)[0] for q in history[:, QUAT]])
    t = np.arange(len(roll)) * 0.005
    up = np.flatnonzero((roll[:-1] < 0.0) & (roll[1:] >= 0.0))  # upward zero crossings
    crossings = t[up] - roll[up] * 0.005 / (roll[up + 1] - roll[up])
    period = float(np.mean(np.diff(crossings)))
    inertia = params.inertia[0, 0] + params.added_mass[3, 3]
    small = 2.0 * math.pi * math.sqrt(inertia / (params.buoyancy * 0.02))
    exact = small * 2.0 / math.pi * ellipk(math.sin(phi0 / 2.0) ** 2)
    assert len(crossings) >= 4
    assert period == pytest.approx(small, rel=0.15)
    assert period == pytest.approx(exact, rel=2e-3)
    assert np.max(np.abs(roll)) == pytest.approx(phi0, rel=1e-3)  # no damping: no decay


def test_positive_net_buoyancy_makes_the_vehicle_rise_at_terminal_speed(ibubble: VehicleParams) -> None:
    model = FossenModel(ibubble)
    x0 = state(p=(0.0, 0.0, 10.0))
    x = simulate(model, x0, np.zeros(6), 60.0)
    assert x[POS][2] < x0[POS][2] - 1.0  # D decreases
    lift = ibubble.buoyancy - ibubble.weight
    expected = terminal_speed(ibubble.linear_damping[2], ibubble.quadratic_damping[2], lift)
    climb = -(rotation_matrix(x[QUAT]) @ x[NU][:3])[2]
    assert climb == pytest.approx(expected, rel=1e-4)


def test_vehicle_at_rest_drifts_with_the_current(ibubble: VehicleParams) -> None:
    current = ConstantCurrent([0.3, -0.2, 0.0])
    assert isinstance(current, CurrentModel)
    model = FossenModel(neutral(ibubble))
    x = simulate(model, state(), np.zeros(6), 200.0, current=current.velocity(0.0))
    ground = rotation_matrix(x[QUAT]) @ x[NU][:3]
    np.testing.assert_allclose(ground, current.velocity(200.0), atol=1e-5)
    np.testing.assert_allclose(model.relative_velocity(x, current.velocity(200.0)), 0.0, atol=1e-5)


def test_motion_through_the_water_does_not_depend_on_the_current(ibubble: VehicleParams) -> None:
    """Galilean invariance: same ν_r(t) with and without a constant current, and p shifted by v_c t."""
    model = FossenModel(ibubble)
    v_c = np.array([0.4, -0.3, 0.1])
    q0 = quaternion_from_euler(0.3, -0.2, 0.5)
    nu0 = np.array([0.4, 0.2, 0.1, 0.8, 0.5, 0.6])
    tau = np.array([60.0, 20.0, 20.0, 8.0, 3.0, 6.0])
    still = simulate(model, state(nu0, q0), tau, 5.0, 0.005, record=True)
    nu0_c = nu0 + np.concatenate([rotation_matrix(q0).T @ v_c, np.zeros(3)])
    drift = simulate(model, state(nu0_c, q0), tau, 5.0, 0.005, current=v_c, record=True)
    t = np.arange(len(still)) * 0.005
    np.testing.assert_allclose(drift[:, POS] - still[:, POS], t[:, None] * v_c, atol=1e-7)
    np.testing.assert_allclose(drift[:, QUAT], still[:, QUAT], atol=1e-8)
    nu_r = np.array([model.relative_velocity(x, v_c) for x in drift])
    np.testing.assert_allclose(nu_r, still[:, NU], atol=1e-7)


def _random_spd(seed: int, n: int, scale: float) -> np.ndarray:
    A = np.random.default_rng(seed).normal(size=(n, n))
    return scale * (A @ A.T / n + 0.1 * np.eye(n))


def _general_vehicle(ibubble: VehicleParams, seed: int, r_g) -> FossenModel:
    """Off-CG origin and a full (coupled) added-mass matrix: every block of C_RB and C_A is non-zero."""
    return FossenModel(dataclasses.replace(ibubble, r_g=np.asarray(r_g, float), added_mass=_random_spd(seed, 6, 5.0)))


vectors6 = st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6).map(np.array)
vectors3 = st.lists(st.floats(-0.1, 0.1), min_size=3, max_size=3)


@settings(max_examples=100, deadline=None)
@given(nu=vectors6, r_g=vectors3, seed=st.integers(0, 1000))
def test_coriolis_forces_do_no_work(ibubble: VehicleParams, nu: np.ndarray, r_g, seed: int) -> None:
    model = _general_vehicle(ibubble, seed, r_g)
    for C in (model.coriolis_rigid_body(nu), model.coriolis_added_mass(nu)):
        np.testing.assert_allclose(C, -C.T, atol=0.0)
        scale = np.abs(C).max() * (nu @ nu) + 1e-12
        assert abs(nu @ C @ nu) <= 1e-12 * scale


@settings(max_examples=100, deadline=None)
@given(nu=vectors6, r_g=vectors3, seed=st.integers(0, 1000), tau=vectors6,
       current=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array),
       angles=st.tuples(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1)))
def test_fast_derivative_equals_the_textbook_matrix_form(
    ibubble: VehicleParams, nu, r_g, seed, tau, current, angles
) -> None:
    """M ν̇ = τ + τ_env - C_RB(ν)ν - C_A(ν_r)ν_r - D(ν_r)ν_r - g(η) + M_A ν̇_c, built from the readable parts."""
    model = _general_vehicle(ibubble, seed, r_g)
    q = quaternion_from_euler(*angles)
    x = state(nu, q, (1.0, 2.0, 3.0))
    tau_env = 0.5 * tau[::-1]
    R = rotation_matrix(q)
    nu_r = model.relative_velocity(x, current)
    nu_c_dot = np.concatenate([-np.cross(nu[3:], R.T @ current), np.zeros(3)])
    rhs = (tau + tau_env - model.coriolis_rigid_body(nu) @ nu - model.coriolis_added_mass(nu_r) @ nu_r
           - model.damping(nu_r) @ nu_r - model.restoring(q) + model.M_a @ nu_c_dot)
    expected_nu_dot = np.linalg.solve(model.M, rhs)
    xdot = model.derivative(x, tau, current, tau_env)
    np.testing.assert_allclose(xdot[NU], expected_nu_dot, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(model.acceleration(x, tau, current, tau_env), expected_nu_dot, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(xdot[POS], R @ nu[:3], atol=1e-12)
    omega = nu[3:]
    w, e = q[0], q[1:]
    np.testing.assert_allclose(xdot[QUAT], 0.5 * np.concatenate([[-e @ omega], w * omega + np.cross(e, omega)]),
                               atol=1e-12)


def test_restoring_matches_fossen_eq_4_6() -> None:
    params = VehicleParams(
        name="test", mass=30.0, inertia=np.eye(3), r_g=np.array([0.01, -0.02, 0.03]),
        r_b=np.array([-0.02, 0.01, -0.05]), volume=0.031, rho=1025.0, gravity=9.81, added_mass=np.zeros((6, 6)),
        linear_damping=np.zeros(6), quadratic_damping=np.zeros(6),
    )
    model = FossenModel(params)
    phi, theta, psi = 0.4, -0.3, 2.0
    W, B = params.weight, params.buoyancy
    (xg, yg, zg), (xb, yb, zb) = params.r_g, params.r_b
    sf, cf, st_, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    expected = [
        (W - B) * st_,
        -(W - B) * ct * sf,
        -(W - B) * ct * cf,
        -(yg * W - yb * B) * ct * cf + (zg * W - zb * B) * ct * sf,
        (zg * W - zb * B) * st_ + (xg * W - xb * B) * ct * cf,
        -(xg * W - xb * B) * ct * sf - (yg * W - yb * B) * st_,
    ]
    q = quaternion_from_euler(phi, theta, psi)
    np.testing.assert_allclose(model.restoring(q), expected, atol=1e-12)
    x = state(q=q)
    np.testing.assert_allclose(model.M @ model.acceleration(x, np.zeros(6)), -np.array(expected), atol=1e-11)


def test_free_body_conserves_momentum_and_energy(ibubble: VehicleParams) -> None:
    """No damping, no hydrostatics, no thrust: Kirchhoff's body in ideal fluid keeps its NED impulse and energy."""
    zero = np.zeros(6)
    params = dataclasses.replace(ibubble, r_g=np.array([0.02, -0.03, 0.05]), added_mass=_random_spd(7, 6, 5.0),
                                 linear_damping=zero, quadratic_damping=zero)
    params = neutral(params)
    model = FossenModel(params)

    def invariants(x):
        R = rotation_matrix(x[QUAT])
        impulse = model.M @ x[NU]
        linear = R @ impulse[:3]
        angular = R @ impulse[3:] + np.cross(x[POS], linear)
        return linear, angular, 0.5 * x[NU] @ impulse

    x0 = state((0.5, -0.3, 0.2, 1.2, -0.8, 1.5), quaternion_from_euler(0.2, 0.3, -0.4), (1.0, -2.0, 3.0))
    x = simulate(model, x0, zero, 20.0, 0.005)
    for before, after in zip(invariants(x0), invariants(x), strict=True):
        np.testing.assert_allclose(after, before, rtol=1e-7, atol=1e-7)


def test_model_rejects_a_non_positive_definite_mass_matrix(ibubble: VehicleParams) -> None:
    with pytest.raises(np.linalg.LinAlgError):
        FossenModel(dataclasses.replace(ibubble, added_mass=-np.diag([100.0] * 6)))


def test_constant_current_interface() -> None:
    current = ConstantCurrent((0.1, 0.2, 0.0))
    v = current.velocity(12.0)
    v[0] = 5.0  # caller's copy: cannot corrupt the model
    np.testing.assert_array_equal(current.velocity(0.0), [0.1, 0.2, 0.0])
    with pytest.raises(ValueError):
        ConstantCurrent([0.1, float("nan"), 0.0])
    with pytest.raises(ValueError):
        ConstantCurrent([0.1, 0.2])
