"""JHUROV (Song & Arshad 2016, Table 1): first-order + quadratic-drag axes, exactly locked roll/pitch.

Each free DOF of the box ROV is decoupled when it moves alone, so it obeys
    m_i v̇ = F − d_l v − d_q v|v|,
whose solution from rest is known in closed form (a Riccati equation): the simulator must
reproduce it, the terminal velocity d_l V + d_q V² = F and, near rest, the time constant m_i/d_l.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_common.actuators import actuated_dofs, allocation_matrix, max_pure_wrench
from auv_common.config import ConfigError
from auv_common.rotations import euler_from_quaternion, quaternion_from_euler
from auv_common.vehicle import VEHICLE_DIR, VehicleParams, load_vehicle
from auv_dynamics.environment import DisturbanceWrench, Signal, Sinusoid
from auv_dynamics.fossen import NU, QUAT, FossenModel
from auv_dynamics.integrator import step_vehicle

pytestmark = pytest.mark.unit

DT = 0.01
# Table 1 (notes §1.5), independent of the YAML: M_RB + M_A, Reading A and Reading B drag, B - W_a.
TOTAL = {"surge": 266.0, "sway": 425.0, "heave": 1603.0, "yaw": 98.0}
READING_A = {"surge": (0.0, 1173.0), "sway": (0.0, 2121.0), "heave": (0.0, 1767.0), "yaw": (0.0, 187.0)}
READING_B = {"surge": (10.0, 173.0), "sway": (10.0, 121.0), "heave": (10.0, 767.0), "yaw": (20.0, 187.0)}
INDEX = {"surge": 0, "sway": 1, "heave": 2, "yaw": 5}
NET_WEIGHT = 31.0  # W - B (N), sinks: Table 1's B - W_a = -31 N


@pytest.fixture(scope="module")
def jhurov() -> VehicleParams:
    return load_vehicle("jhurov")


@pytest.fixture(scope="module")
def jhurov_b() -> VehicleParams:
    return load_vehicle("jhurov_alt_drag")


def rest(yaw: float = 0.0) -> np.ndarray:
    return np.concatenate([np.zeros(3), quaternion_from_euler(0.0, 0.0, yaw), np.zeros(6)])


def run(model: FossenModel, x: np.ndarray, tau, duration: float, disturbance: DisturbanceWrench | None = None):
    """States at every physics step; τ_env evaluated at the step midpoint (exact to O(dt²))."""
    history = [np.array(x, dtype=float)]
    tau = np.asarray(tau, dtype=float)
    for n in range(round(duration / DT)):
        env = None if disturbance is None else disturbance.wrench((n + 0.5) * DT, history[-1][QUAT])
        history.append(step_vehicle(model, history[-1], tau, DT, None, env))
    return np.array(history)


def riccati(m: float, d_l: float, d_q: float, force: float, t: np.ndarray) -> np.ndarray:
    """v(t) of m v̇ = F − d_l v − d_q v², v(0) = 0, F > 0 (v stays >= 0): roots v1 > 0 > v2 of d_q v² + d_l v = F."""
    disc = math.sqrt(d_l * d_l + 4.0 * d_q * force)
    v1, v2 = (-d_l + disc) / (2.0 * d_q), (-d_l - disc) / (2.0 * d_q)
    c = v1 / v2
    e = np.exp(-d_q * (v1 - v2) * t / m)
    return (v1 - v2 * c * e) / (1.0 - c * e)


def terminal(d_l: float, d_q: float, force: float) -> float:
    return (-d_l + math.sqrt(d_l * d_l + 4.0 * d_q * force)) / (2.0 * d_q)


def test_file_carries_table_1(jhurov: VehicleParams) -> None:
    M = jhurov.mass_matrix
    for dof, i in INDEX.items():
        assert M[i, i] == pytest.approx(TOTAL[dof], rel=1e-12)
        assert (jhurov.linear_damping[i], jhurov.quadratic_damping[i]) == READING_A[dof]
    assert jhurov.mass == 140.0
    assert jhurov.weight - jhurov.buoyancy == pytest.approx(NET_WEIGHT, abs=1e-9)
    assert jhurov.locked_dofs == (3, 4)
    assert (jhurov.length, jhurov.width, jhurov.height) == (1.5, 1.0, 0.6)


def test_alt_drag_file_is_reading_b_and_nothing_else(jhurov: VehicleParams, jhurov_b: VehicleParams) -> None:
    for dof, i in INDEX.items():
        assert (jhurov_b.linear_damping[i], jhurov_b.quadratic_damping[i]) == READING_B[dof]
    differ = {"name", "linear_damping", "quadratic_damping"}
    for f in dataclasses.fields(VehicleParams):
        a, b = getattr(jhurov, f.name), getattr(jhurov_b, f.name)
        if f.name in differ:
            continue
        if f.name == "thrusters":
            assert [(t.name, t.position.tolist(), t.direction.tolist(), t.max_thrust, t.min_thrust, t.motor_num,
                     t.motor_den) for t in a] == [(t.name, t.position.tolist(), t.direction.tolist(), t.max_thrust,
                                                   t.min_thrust, t.motor_num, t.motor_den) for t in b]
        elif isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        else:
            assert a == b, f.name


@pytest.mark.parametrize("reading", ["A", "B"])
@pytest.mark.parametrize("dof", ["surge", "sway", "heave", "yaw"])
def test_step_response_is_the_riccati_solution(dof: str, reading: str, jhurov, jhurov_b) -> None:
    """1 N (N·m) step from rest: closed-form v(t) and terminal velocity; heave also carries the 31 N."""
    params = jhurov if reading == "A" else jhurov_b
    d_l, d_q = (READING_A if reading == "A" else READING_B)[dof]
    i = INDEX[dof]
    tau = np.zeros(6)
    tau[2] = -NET_WEIGHT  # other axes: thrust up holds depth against the 31 N of negative buoyancy
    tau[i] = 1.0
    force = 1.0 + (NET_WEIGHT if dof == "heave" else 0.0)  # heave: the step adds to the net weight
    v_term = terminal(d_l, d_q, force)
    assert d_l * v_term + d_q * v_term**2 == pytest.approx(force)
    t_char = TOTAL[dof] / (d_l + 2.0 * d_q * v_term)  # linearised about V: e^-10 left after 10 t_char
    history = run(FossenModel(params), rest(), tau, 10.0 * t_char)
    t = np.arange(len(history)) * DT
    v = history[:, 7 + i]
    expected = riccati(TOTAL[dof], d_l, d_q, force, t)
    np.testing.assert_allclose(v, expected, rtol=1e-6, atol=1e-9)
    assert v[-1] == pytest.approx(v_term, rel=1e-3)
    others = [j for j in range(6) if j != i]
    assert np.max(np.abs(history[:, 7:][:, others])) < 1e-12  # a lone axis stays alone


@pytest.mark.parametrize("dof", ["surge", "sway", "heave", "yaw"])
def test_time_constant_near_rest_is_m_over_d_linear(dof: str, jhurov_b: VehicleParams) -> None:
    """Reading B: a 1e-4 decay (quadratic term < 1 % of the linear one) falls to 1/e after m/d_l."""
    d_l, d_q = READING_B[dof]
    i = INDEX[dof]
    x0 = rest()
    x0[7 + i] = 1e-4
    tau = np.zeros(6)
    if dof == "heave":
        tau[2] = -NET_WEIGHT  # thrust up cancels the negative buoyancy: a free decay
    tau_expected = TOTAL[dof] / d_l
    history = run(FossenModel(jhurov_b), x0, tau, 2.0 * tau_expected)
    v = history[:, 7 + i]
    k = int(np.argmax(v < 1e-4 / math.e))
    t_e = (k - 1 + (v[k - 1] - 1e-4 / math.e) / (v[k - 1] - v[k])) * DT
    assert t_e == pytest.approx(tau_expected, rel=0.03)
    # and the whole decay is the closed form v = d_l v0 E / (d_l + d_q v0 (1 - E)), E = exp(-t/τ)
    t = np.arange(len(v)) * DT
    E = np.exp(-t / tau_expected)
    np.testing.assert_allclose(v, d_l * 1e-4 * E / (d_l + d_q * 1e-4 * (1.0 - E)), rtol=1e-6)


def test_reading_a_has_no_linear_time_constant(jhurov: VehicleParams) -> None:
    """Pure quadratic drag: from v0 the decay is v0/(1 + d_q v0 t/m), far slower than any exponential."""
    x0 = rest()
    x0[7] = 0.2
    history = run(FossenModel(jhurov), x0, np.zeros(6), 60.0)
    t = np.arange(len(history)) * DT
    np.testing.assert_allclose(history[:, 7], 0.2 / (1.0 + 1173.0 * 0.2 * t / 266.0), rtol=1e-6)


def test_roll_and_pitch_stay_exactly_zero_under_any_load(jhurov: VehicleParams) -> None:
    """Roll/pitch torques, yaw, sway, a current and the eq. (39) force: p = q = 0 and qx = qy = 0 exactly."""
    model = FossenModel(jhurov)
    tau = np.array([20.0, -15.0, 10.0, 80.0, -60.0, 3.0])
    disturbance = DisturbanceWrench("ned", (Signal(10.0, (Sinusoid(5.0, 0.1),)), Signal(3.0), Signal()),
                                    (Signal(5.0), Signal(-5.0), Signal(0.5)))
    history = []
    x = rest(0.3)
    for n in range(3000):
        env = disturbance.wrench(n * DT, x[QUAT])
        x = step_vehicle(model, x, tau, DT, [0.1, -0.2, 0.05], env)
        history.append(x)
    history = np.array(history)
    assert np.all(history[:, 7 + 3] == 0.0) and np.all(history[:, 7 + 4] == 0.0)
    assert np.all(history[:, 4] == 0.0) and np.all(history[:, 5] == 0.0)  # qx, qy
    roll, pitch, yaw = euler_from_quaternion(history[-1, QUAT])
    assert roll == 0.0 and pitch == 0.0 and abs(yaw - 0.3) > 0.1  # it turned, but only in yaw
    # the locked torques do not leak into the free DOFs
    no_tilt = tau.copy()
    no_tilt[3:5] = 0.0
    x = rest(0.3)
    for n in range(3000):
        x = step_vehicle(model, x, no_tilt, DT, [0.1, -0.2, 0.05], disturbance.wrench(n * DT, x[QUAT]))
    np.testing.assert_array_equal(x, history[-1])


def test_unlocked_copy_would_roll(jhurov: VehicleParams) -> None:
    unlocked = dataclasses.replace(jhurov, locked_dofs=(), added_mass=np.diag([126, 285, 1463, 5.0, 5.0, 60.08]))
    x = run(FossenModel(unlocked), rest(), [0, 0, 0, 5.0, 0, 0], 2.0)[-1]
    assert abs(euler_from_quaternion(x[QUAT])[0]) > 0.01


def test_locked_dynamics_solve_the_reduced_system() -> None:
    """With coupled M (r_g ≠ 0), locked ν̇ = 0 and M_ff ν̇_f = rhs_f, rhs from the unlocked model."""
    ibubble = load_vehicle("ibubble")
    coupled = dataclasses.replace(ibubble, r_g=np.array([0.05, -0.02, 0.04]))
    locked = FossenModel(dataclasses.replace(coupled, locked_dofs=(3, 4)))
    free_model = FossenModel(coupled)
    x = np.concatenate([[1, 2, 3], quaternion_from_euler(0, 0, 0.7), [0.4, -0.1, 0.05, 0.0, 0.0, 0.2]])
    tau = np.array([10.0, -4.0, 3.0, 1.0, -2.0, 0.5])
    rhs = free_model.M @ free_model.acceleration(x, tau, [0.1, 0.0, 0.0])
    nu_dot = locked.acceleration(x, tau, [0.1, 0.0, 0.0])
    free = [0, 1, 2, 5]
    assert nu_dot[3] == 0.0 and nu_dot[4] == 0.0
    np.testing.assert_allclose(nu_dot[free], np.linalg.solve(free_model.M[np.ix_(free, free)], rhs[free]),
                               rtol=1e-10, atol=1e-12)


def test_constrain_state_levels_a_tilted_start(jhurov: VehicleParams) -> None:
    model = FossenModel(jhurov)
    x = np.concatenate([[0, 0, 1], quaternion_from_euler(0.2, -0.1, 1.1), [0.1, 0, 0, 0.3, -0.2, 0.05]])
    y = model.constrain_state(x)
    assert y[4] == 0.0 and y[5] == 0.0 and y[7 + 3] == 0.0 and y[7 + 4] == 0.0
    assert euler_from_quaternion(y[QUAT])[2] == pytest.approx(1.1, abs=1e-12)
    np.testing.assert_array_equal(y[[7, 8, 9, 12]], x[[7, 8, 9, 12]])
    # the dynamics read locked velocities as 0 even before constraining
    np.testing.assert_array_equal(model.derivative(x, np.zeros(6))[NU][3:5], [0.0, 0.0])


def test_eq39_disturbance_response_matches_the_one_axis_ode(jhurov: VehicleParams, jhurov_b) -> None:
    """W = 10 + 5 sin(0.2π t) N north: facing north it is pure surge, facing east pure (negative) sway."""
    w39 = DisturbanceWrench("ned", (Signal(10.0, (Sinusoid(5.0, 0.1),)), Signal(), Signal()))
    for params, drag in ((jhurov, READING_A), (jhurov_b, READING_B)):
        model = FossenModel(params)
        for yaw, dof, sign in ((0.0, "surge", 1.0), (math.pi / 2.0, "sway", -1.0)):
            tau = np.array([0.0, 0.0, -NET_WEIGHT, 0.0, 0.0, 0.0])  # hold depth: isolate the horizontal axis
            history = run(model, rest(yaw), tau, 60.0, w39)
            m, (d_l, d_q) = TOTAL[dof], drag[dof]

            def f(t, v, m=m, d_l=d_l, d_q=d_q, sign=sign):
                return [(sign * (10.0 + 5.0 * math.sin(0.2 * math.pi * t)) - d_l * v[0] - d_q * v[0] * abs(v[0])) / m]

            t = np.arange(len(history)) * DT
            ref = solve_ivp(f, (0.0, t[-1]), [0.0], t_eval=t, rtol=1e-10, atol=1e-13).y[0]
            v = history[:, 7 + INDEX[dof]]
            assert np.max(np.abs(v - ref)) < 1e-6 * np.max(np.abs(ref)), (params.name, dof)
            assert np.max(np.abs(history[:, 7 + (1 - INDEX[dof])])) < 1e-12  # the other horizontal axis: 0
            assert np.max(np.abs(history[:, 7 + 5])) < 1e-12  # no yaw moment
            # the mean speed is near the terminal speed of the 10 N mean force (quasi-steady, 12-30 s lags)
            late = t > 30.0
            v_mean = terminal(d_l, d_q, 10.0)
            assert sign * np.mean(v[late]) == pytest.approx(v_mean, rel=0.1)


def test_thrusters_actuate_the_four_dofs_with_margin(jhurov: VehicleParams) -> None:
    B = allocation_matrix(jhurov.thrusters)
    assert [actuated_dofs(B)[i] for i in (0, 1, 2, 5)] == [True] * 4
    assert not actuated_dofs(B)[3]  # roll: no thruster acts on it (the plant holds it)
    lower = [t.min_thrust for t in jhurov.thrusters]
    upper = [t.max_thrust for t in jhurov.thrusters]
    for i in (0, 1, 2, 5):
        s, _ = max_pure_wrench(B, lower, upper, np.eye(6)[i])
        assert s >= 200.0  # the paper's 200 N per DOF
    up, _ = max_pure_wrench(B, lower, upper, [0, 0, -1, 0, 0, 0])
    assert up >= NET_WEIGHT + 15.0 + 100.0  # hold the negative buoyancy with room to climb
    # the worst-case heading against the 15 N peak of eq. (39): a pure force along north in body axes
    for yaw in np.linspace(0.0, math.pi / 2.0, 7):
        s, _ = max_pure_wrench(B, lower, upper, [math.cos(yaw), -math.sin(yaw), 0, 0, 0, 0])
        assert s >= 15.0 * 10.0


def _write_variant(tmp_path, old: str, new: str):
    text = (VEHICLE_DIR / "jhurov.yaml").read_text()
    assert text.count(old) == 1
    path = tmp_path / "variant.yaml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(
    ("value", "field"),
    [
        ("[roll, tilt]", "locked_dofs[1]"),
        ("[roll, roll]", "locked_dofs[1]"),
        ("[surge, sway, heave, roll, pitch, yaw]", "locked_dofs"),
        ("roll", "locked_dofs"),
    ],
)
def test_bad_locked_dofs_name_the_field(tmp_path, value: str, field: str) -> None:
    path = _write_variant(tmp_path, "locked_dofs: [roll, pitch]", f"locked_dofs: {value}")
    with pytest.raises(ConfigError) as err:
        load_vehicle(path)
    assert err.value.field == field


def test_locked_dofs_are_optional() -> None:
    assert load_vehicle("ibubble").locked_dofs == ()
