"""SDV model against the thesis's own numbers: open loop, fixed actuators, every figure able to fail.

Reference: Chism (1990), reading notes shared/reference/notes/seed_000_notes.md. The thesis's
figures are plots the OCR lost, so the hard numbers are its linear design model (§1.9, eq. 2.1,
printed in the listing as A11 … B2), its propeller law (§1.7) and its sign convention (§1.3).
All comparisons are made in the thesis's units (ft, s, rad): u = 6 ft/s is the design speed.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest

from auv_common.nps_auv2_params import FT, NpsAuv2Params
from auv_common.rotations import euler_from_quaternion, quaternion_from_euler
from auv_common.vehicle import load_vehicle
from auv_dynamics.integrator import step_vehicle
from auv_dynamics.models import ThrusterVehicleModel
from auv_dynamics.nps_auv2 import NpsAuv2Model

pytestmark = pytest.mark.validation

U_DESIGN = 6.0 * FT  # m/s: the thesis's nominal speed, held by 500 rpm (η = 0.012·500/6 = 1)
DESIGN_RPM = 500.0
# Listing: A11 = -0.04538, A12 = -0.35119, A21 = -0.002795, A22 = -0.09568, B1 = 0.011432,
# B2 = -0.004273 (the body text's "-0.04273" is an OCR slip; the listing and the rebuild agree on
# -0.004273, notes §1.9). Units: a11, b1 1/ft; a21, b2 1/ft²; a22 1/ft; a12 dimensionless.
THESIS = {"a11": -0.04538, "a12": -0.35119, "a21": -0.002795, "a22": -0.09568, "b1": 0.011432, "b2": -0.004273}
# Powers of the length unit in each coefficient: value_ft = value_si · FT^power.
LENGTH_POWER = {"a11": 1, "a12": 0, "a21": 2, "a22": 1, "b1": 1, "b2": 2}
DT = 0.1  # s, the thesis's Ch. VII sample rate; RK4 is far more accurate than its Euler at 0.01 s


@pytest.fixture(scope="module")
def sdv() -> NpsAuv2Params:
    return load_vehicle("sdv")


@pytest.fixture(scope="module")
def model(sdv: NpsAuv2Params) -> NpsAuv2Model:
    return NpsAuv2Model(sdv)


def _straight(u: float = U_DESIGN, roll: float = 0.0, pitch: float = 0.0, v: float = 0.0, w: float = 0.0) -> np.ndarray:
    return np.concatenate([[0.0, 0.0, 10.0], quaternion_from_euler(roll, pitch, 0.0), [u, v, w, 0.0, 0.0, 0.0]])


def _fly(model: NpsAuv2Model, x: np.ndarray, actuators, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """Final state and the (n, 13) history, one row per DT."""
    act = np.asarray(actuators, dtype=float)
    history = np.empty((round(duration / DT), 13))
    for k in range(history.shape[0]):
        x = step_vehicle(model, x, act, DT)
        history[k] = x
    return x, history


def _design_coefficients(model: NpsAuv2Model, planar: bool) -> dict[str, float]:
    """a11 … b2 (ft units) of the model linearised about straight, level flight at 6 ft/s, 500 rpm.

    The thesis's design model (eq. 2.1) is the sway/yaw pair of its horizontal-plane equations
    (notes §1.5: w = p = q = 0, φ = θ = 0): [M22 M26; M62 M66] [v̇; ṙ] = [∂Y; ∂N]·[v, r, δr],
    normalised as v̇ = a11 u v + a12 u r + b1 u² δ and ṙ = a21 u v + a22 u r + b2 u² δ.
    planar=True solves that 2x2 system (the thesis's reading); planar=False takes the v, r rows of
    the full 6-DOF Jacobian, where roll is free and couples in through M (M24, M42, M46, M64).
    """
    x0 = _straight()
    act0 = np.array([0.0, 0.0, 0.0, DESIGN_RPM])
    rows = (1, 5)
    f = model.generalized_force if planar else model.acceleration

    def partial(dx: np.ndarray, du: np.ndarray, h: float) -> np.ndarray:
        return (f(x0 + h * dx, act0 + h * du) - f(x0 - h * dx, act0 - h * du)) / (2.0 * h)

    e = np.eye(13)
    zero_x, zero_u = np.zeros(13), np.zeros(4)
    columns = [partial(e[8], zero_u, 1e-5), partial(e[12], zero_u, 1e-6), partial(zero_x, np.eye(4)[0], 1e-6)]
    J = np.column_stack(columns)[list(rows)]  # (2, 3): rows v, r; columns v, r, δr
    if planar:
        J = np.linalg.solve(model.M[np.ix_(rows, rows)], J)
    u = U_DESIGN
    si = {"a11": J[0, 0] / u, "a12": J[0, 1] / u, "b1": J[0, 2] / u**2,
          "a21": J[1, 0] / u, "a22": J[1, 1] / u, "b2": J[1, 2] / u**2}
    return {k: v * FT ** LENGTH_POWER[k] for k, v in si.items()}


def _turn_rate_gain(c: dict[str, float], u_ft: float) -> float:
    """Steady-state r/δ (1/s) of eq. 2.1: 0 = A [v; r] + b δ."""
    return u_ft * (c["a21"] * c["b1"] - c["a11"] * c["b2"]) / (c["a11"] * c["a22"] - c["a12"] * c["a21"])


# --------------------------------------------------------------------------- linear design model


def test_linearised_sway_yaw_model_reproduces_the_thesis_coefficients(model: NpsAuv2Model) -> None:
    ours = _design_coefficients(model, planar=True)
    print("\nSDV design model at 6 ft/s (planar), ft units:")
    for key, value in THESIS.items():
        print(f"  {key} = {ours[key]:+.6g}   thesis {value:+.6g}   error {100 * (ours[key] / value - 1):+.4f} %")
        assert ours[key] == pytest.approx(value, rel=0.01), key
    # All six are matched to the thesis's last printed digit (the worst, a21, by 0.01 %).
    for key, value in THESIS.items():
        assert ours[key] == pytest.approx(value, rel=1e-3), key


def test_free_roll_changes_the_design_coefficients_by_about_one_percent(model: NpsAuv2Model) -> None:
    """With roll free (full 6-DOF Jacobian) sway/yaw couple to roll via M: a11 moves most (-1.1 %)."""
    full = _design_coefficients(model, planar=False)
    print("\nSDV design model at 6 ft/s (6-DOF, roll free), ft units:")
    for key, value in THESIS.items():
        print(f"  {key} = {full[key]:+.6g}   thesis {value:+.6g}   error {100 * (full[key] / value - 1):+.4f} %")
        assert full[key] == pytest.approx(value, rel=0.02), key
    assert full["a11"] != pytest.approx(THESIS["a11"], rel=5e-3)  # the coupling is real, not rounding


def test_printed_state_matrix_at_six_feet_per_second(model: NpsAuv2Model) -> None:
    """Eq. 2.5 at u = 6: A(2,2) = -0.2723, A(2,3) = -2.1071, A(3,2) = -0.0168, A(3,3) = -0.5741, b = 0.4116, -0.1538."""
    c = _design_coefficients(model, planar=True)
    u = 6.0
    np.testing.assert_allclose(
        [c["a11"] * u, c["a12"] * u, c["a21"] * u, c["a22"] * u, c["b1"] * u**2, c["b2"] * u**2],
        [-0.2723, -2.1071, -0.0168, -0.5741, 0.4116, -0.1538], rtol=3e-3)


# --------------------------------------------------------------------------- propulsion


def test_straight_flight_at_500_rpm_settles_at_six_feet_per_second(model: NpsAuv2Model, sdv: NpsAuv2Params) -> None:
    """From rest, 500 rpm, fins neutral: u → 0.012·500 = 6 ft/s.

    Tolerance ±0.5 %: the propeller law's X = (ρ/2)L²C_D0(0.012²n² − u²) is zero exactly at
    u = 0.012 n, and every other surge term vanishes in straight, level flight, so only the
    transient's remainder, 6(1 − tanh(300 s/τ)) ≈ 1e-5 ft/s, and integration error are left.
    The approach itself is checked against that tanh law (C_D0 at Re(6 ft/s), M⁻¹₁₁): 1 %.
    """
    x, history = _fly(model, _straight(u=0.0), [0.0, 0.0, 0.0, DESIGN_RPM], 300.0)
    speed_ft = x[7] / FT
    print(f"\nSDV settled speed at 500 rpm after 300 s: {speed_ft:.6f} ft/s ({100 * (speed_ft / 6 - 1):+.5f} %)")
    assert speed_ft == pytest.approx(6.0, rel=5e-3)
    reynolds = U_DESIGN * sdv.length / sdv.viscosity
    cd0 = sdv.cd0 + sdv.cd2 * (reynolds - sdv.reynolds0) ** 2
    rate = U_DESIGN * sdv.scale(2) * cd0 * model.M_inv[0, 0]  # 1/s, u = U tanh(rate·t)
    for t in (30.0, 60.0, 120.0):
        assert history[round(t / DT) - 1, 7] == pytest.approx(U_DESIGN * math.tanh(rate * t), rel=0.01), t
    # Nearly level and straight. Accelerating from rest, the bottom-heavy hull swings nose-down like
    # a pendulum in an accelerating frame (M15 = m zG): θ ≈ -u̇/g = -0.26° at the initial u̇ =
    # 0.045 m/s², plus overshoot, since Mq damping ∝ u is weak at low speed. Products of inertia
    # leak a trace into roll and yaw.
    angles = np.degrees([euler_from_quaternion(q) for q in history[:, 3:7]])
    print(f"  max |roll, pitch, yaw| during the run-up: {np.max(np.abs(angles), axis=0).round(5).tolist()}°")
    assert np.max(np.abs(angles[:, 1])) < 0.5 and np.max(np.abs(angles[:, [0, 2]])) < 0.01
    assert np.min(angles[:, 1]) < -0.2  # the pendulum tilt is there, and nose-down
    assert np.max(np.abs(history[-1, 8:13])) < 1e-6


def test_speed_scales_with_rpm(model: NpsAuv2Model) -> None:
    """η = 1 ⇔ u = 0.012 n: 250 rpm holds 3 ft/s (slower approach: the time constant grows as 1/u)."""
    x, _ = _fly(model, _straight(u=3.0 * FT), [0.0, 0.0, 0.0, 250.0], 60.0)
    assert x[7] / FT == pytest.approx(3.0, rel=1e-3)


# --------------------------------------------------------------------------- steering


@pytest.mark.parametrize("rudder", [0.01, 0.02, 0.05])
def test_constant_rudder_gives_a_steady_turn_to_port_at_the_linear_rate(model: NpsAuv2Model, rudder: float) -> None:
    """Sign convention (notes §1.3): δr > 0 gives +Y (Ydr > 0) and −N (Ndr < 0), so r < 0 and ψ decreases.

    The steady rate matches eq. 2.1's gain r/δ = u(a21 b1 − a11 b2)/(a11 a22 − a12 a21) =
    −0.4033 1/s at 6 ft/s within 10 %; the nonlinear model turns a little slower as δ grows
    (cross-flow drag, speed loss: −0.8 % at 0.01 rad, −1.7 % at 0.02, −4.8 % at 0.05).
    """
    x, history = _fly(model, _straight(), [rudder, 0.0, 0.0, DESIGN_RPM], 300.0)
    r = history[-600:, 12]  # the last 60 s
    assert np.ptp(r) < 1e-3 * abs(r.mean())  # steady
    linear = _turn_rate_gain(THESIS, 6.0) * rudder
    print(f"\nSDV steady turn, δr = {rudder:+.3f} rad: r = {r.mean():+.6f} rad/s, linear {linear:+.6f} rad/s "
          f"({100 * (r.mean() / linear - 1):+.2f} %), u = {x[7] / FT:.4f} ft/s")
    assert r.mean() < 0.0  # positive rudder turns to port
    assert r.mean() == pytest.approx(linear, rel=0.10)
    yaw = np.unwrap([euler_from_quaternion(q)[2] for q in history[:, 3:7]])
    assert yaw[-1] < yaw[0] - 0.5  # ψ decreases
    mirror, _ = _fly(model, _straight(), [-rudder, 0.0, 0.0, DESIGN_RPM], 300.0)
    assert mirror[12] == pytest.approx(-x[12], rel=1e-6)  # starboard turn is the mirror image


def test_turn_rate_gain_of_the_thesis_model() -> None:
    assert _turn_rate_gain(THESIS, 6.0) == pytest.approx(-0.4033, abs=1e-4)


# --------------------------------------------------------------------------- hydrostatic stability


def test_stays_upright_over_120_s_of_straight_flight(model: NpsAuv2Model, sdv: NpsAuv2Params) -> None:
    """W = B, zG > 0 (CG below CB): a small roll/pitch/sway/heave upset stays small and dies out."""
    assert sdv.weight == sdv.buoyancy and sdv.r_g[2] > sdv.r_b[2]
    start = _straight(roll=math.radians(2.0), pitch=math.radians(2.0), v=0.1 * FT, w=0.1 * FT)
    _, history = _fly(model, start, [0.0, 0.0, 0.0, DESIGN_RPM], 120.0)
    angles = np.degrees([euler_from_quaternion(q)[:2] for q in history[:, 3:7]])
    print(f"\nSDV 120 s straight: max |roll| {np.max(np.abs(angles[:, 0])):.3f}°, "
          f"max |pitch| {np.max(np.abs(angles[:, 1])):.3f}°, final {angles[-1].round(4).tolist()}°")
    assert np.max(np.abs(angles)) < 3.0
    assert np.max(np.abs(angles[-1])) < 0.1


def test_a_disturbed_roll_decays_and_a_top_heavy_vehicle_capsizes(model: NpsAuv2Model, sdv: NpsAuv2Params) -> None:
    """10° of roll at 6 ft/s is gone within 20 s (restoring zG·W ≈ 3.3 kN·m/rad, Kp damping).

    With zG < 0 (CG above CB) the same upset capsizes the vehicle: the test can tell the two apart.
    """
    _, history = _fly(model, _straight(roll=math.radians(10.0)), [0.0, 0.0, 0.0, DESIGN_RPM], 30.0)
    roll = np.degrees([euler_from_quaternion(q)[0] for q in history[:, 3:7]])
    assert abs(roll[round(10.0 / DT) - 1]) < 1.0
    assert np.max(np.abs(roll[round(20.0 / DT):])) < 0.05
    top_heavy = NpsAuv2Model(dataclasses.replace(sdv, r_g=-sdv.r_g))
    _, history = _fly(top_heavy, _straight(roll=math.radians(10.0)), [0.0, 0.0, 0.0, DESIGN_RPM], 30.0)
    roll = np.degrees([euler_from_quaternion(q)[0] for q in history[:, 3:7]])
    assert np.max(np.abs(roll)) > 90.0


# --------------------------------------------------------------------------- cost


def _us_per_step(model, x: np.ndarray, actuators: np.ndarray, steps: int = 5000, dt: float = 0.01) -> float:
    current = np.array([0.1, -0.05, 0.0])
    t0 = time.perf_counter()
    for _ in range(steps):
        x = step_vehicle(model, x, actuators, dt, current, np.zeros(6))
    return (time.perf_counter() - t0) / steps * 1e6


def test_report_rk4_step_cost(model: NpsAuv2Model, capsys) -> None:
    """µs per RK4 step (4 derivative calls), measured, never asserted (machine dependent)."""
    sdv_us = _us_per_step(model, _straight(v=0.05, w=0.02), np.array([0.05, -0.02, 0.02, DESIGN_RPM]))
    ibubble = ThrusterVehicleModel(load_vehicle("ibubble"))
    x = np.concatenate([[0, 0, 2.0], [1, 0, 0, 0], [0.5, 0.05, 0.02, 0.01, 0.02, 0.1]])
    ibubble_us = _us_per_step(ibubble, x, np.array([20.0, 20.0, 18.0, 18.0, 5.0, 5.0, 3.0]))
    with capsys.disabled():
        print(f"\nRK4 step (5000 steps): SDV {sdv_us:.1f} µs, iBubble (ThrusterVehicleModel) {ibubble_us:.1f} µs")
    assert sdv_us > 0.0 and ibubble_us > 0.0
