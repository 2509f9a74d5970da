"""The seeds' ROV laws (tdc, roc, robust_filter, nn_backstepping) flown on the project's simulator core.

Each F-case is the issue's, with the reference numbers of the notes (shared/reference/notes):
F8 ROC's nominal error dynamics (Roy et al. 2013 §6.2), F9 ROC vs TDC on Roy's lawn-mower path under
|sin| payload variation (Roy et al. 2013 §5.2), F11/F12 Song's station keeping and helix (Song & Arshad 2016 §5),
F13 Xu's NN backstepping (Xu et al. 2020 §5-6). The plant is auv_dynamics' Fossen model through
tests/law_flight.py (allocation to the thrusters, held wrench, physics substeps), never a copy.
Figures are printed (pytest -s) for the report.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from law_flight import fly, settling_time

from auv_common.nav_types import NavState, Reference
from auv_common.rotations import quaternion_from_euler, rotation_matrix_from_euler
from auv_common.vehicle import load_vehicle
from auv_control.laws import CONTROL_LAWS, InvalidControlParamsError, initialize_law, make_control_law, parameter_specs
from auv_control.laws.model import euler_rate_matrix
from auv_dynamics.environment import DisturbanceWrench, Signal, Sinusoid
from auv_dynamics.plant_variation import ParameterVariation
from auv_dynamics.simulator import Disturbances

pytestmark = pytest.mark.validation

ROV_LAWS = ("tdc", "roc", "robust_filter", "nn_backstepping")
# Song & Arshad eq. (39): 10 N current + 5 N wave at 0.1 Hz, north, earth frame.
SONG_DISTURBANCE = Disturbances(wrench=DisturbanceWrench("ned", force=(Signal(10.0, (Sinusoid(5.0, 0.1),)),
                                                                      Signal(), Signal())))


@pytest.fixture(scope="module")
def ibubble():
    return load_vehicle("ibubble")


@pytest.fixture(scope="module")
def jhurov():
    return load_vehicle("jhurov")


def wrapped(a: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * a))


def body_reference(position: np.ndarray, velocity_ned: np.ndarray, yaw: float, yaw_rate: float) -> Reference:
    """A Reference whose body feed-forward is the NED rate seen in the reference heading."""
    c, s = math.cos(yaw), math.sin(yaw)
    ff = np.array([c * velocity_ned[0] + s * velocity_ned[1], -s * velocity_ned[0] + c * velocity_ned[1],
                   velocity_ned[2]])
    return Reference(position_ned=np.asarray(position, dtype=float), yaw=yaw, velocity_body=ff, yaw_rate=yaw_rate)


# ---------------------------------------------------------------------------- F8: ROC nominal dynamics


@pytest.mark.parametrize(("vehicle", "rate", "e0"), [
    ("ibubble", 100.0, (0.2, -0.1, 0.2, 0.0, 0.1, 0.2)),
    ("jhurov", 50.0, (0.05, 0.05, 0.02, 0.0, 0.0, 0.3)),  # roll/pitch locked; heave inertia 1603 kg
])
def test_f8_roc_with_exact_model_follows_the_critically_damped_error(vehicle: str, rate: float, e0) -> None:
    """Exact model: Γ = 0 and ΔH = 0, so β = 0 and γ = 0 (A2, A3) and δ = 0: ë + 4ė + 4e = 0 per DOF,
    e(t) = e0 (1 + 2t) e^(−2t), within 2 % of e0 over 10 s (start small enough not to saturate)."""
    params = load_vehicle(vehicle)
    law = make_control_law("roc", {"beta": 0.0, "disturbance_bound": 0.0}, params)
    e0 = np.array(e0)
    start = NavState(position_ned=e0[:3].copy(), quaternion=quaternion_from_euler(*e0[3:]))
    f = fly(law, params, lambda _t: Reference(position_ned=np.zeros(3), yaw=0.0), 10.0, rate, round(100 / rate), start)
    ideal = (1.0 + 2.0 * f.t) * np.exp(-2.0 * f.t)
    checked = [i for i in (0, 1, 2, 4, 5) if e0[i] != 0.0 and i not in params.locked_dofs]
    for i in checked:
        deviation = np.max(np.abs(f.eta[:, i] - e0[i] * ideal)) / abs(e0[i])
        print(f"F8 {vehicle} DOF {i}: max |e − e_ideal| = {100 * deviation:.2f} % of e0 (limit 2 %)")
        assert deviation < 0.02
    assert np.all(np.abs(f.tau - f.applied) < 1e-6)  # never saturated: the test is of the law, not the limits


def test_roc_robust_term_is_the_boundary_layer_unit_vector(ibubble) -> None:
    """Δu has norm δ outside the layer and δ‖s‖/μ inside it (eq. 33), along −BᵀPe."""
    law = make_control_law("roc", {}, ibubble)
    e1 = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    du = law.robust_term(e1, np.zeros(6))
    beta = 0.425
    delta = (beta * 0.15 + beta * law.k_norm * 1.0 + 0.05) / (1.0 - beta)
    assert np.linalg.norm(du) == pytest.approx(delta)
    assert du[0] < 0.0 and np.allclose(du[1:], 0.0)
    small = law.robust_term(e1 * 1e-3, np.zeros(6))
    s = law.p21[0] * 1e-3  # Q = I, Ā = [[0, 1], [−4, −4]]: P21 = 0.125 (notes §2.5)
    assert law.p21[0] == pytest.approx(0.125) and law.p22[0] == pytest.approx(0.15625)
    assert np.linalg.norm(small) == pytest.approx((beta * 0.15 + beta * law.k_norm * 1e-3 + 0.05) / (1 - beta)
                                                  / 0.1 * s)
    assert law.p21[3] == 0.0  # roll (gains 0) is outside the Lyapunov design


# ---------------------------------------------------------------------------- F9: lawn mower


def lawn_mower(t: float, size: float = 0.5) -> Reference:
    """Roy et al. 2013 §5.1 with a = 2, b = 15, scaled by `size` in space (iBubble: 0.4-0.75 m/s instead of
    0.8-1.5 m/s; its top surge speed is 0.82 m/s), at 2 m depth; heading along the path tangent
    atan2(ẏ_d, ẋ_d), the notes' recommendation (the printed 8/π series points the vehicle backwards)."""
    x, y = size * (0.4 * t + 2.0 * math.sin(0.2 * t)), size * 15.0 * math.cos(0.1 * t)
    xd, yd = size * (0.4 + 0.4 * math.cos(0.2 * t)), -size * 1.5 * math.sin(0.1 * t)
    xdd, ydd = -size * 0.08 * math.sin(0.2 * t), -size * 0.15 * math.cos(0.1 * t)
    return body_reference(np.array([x, y, 2.0]), np.array([xd, yd, 0.0]), math.atan2(yd, xd),
                          (xd * ydd - yd * xdd) / (xd * xd + yd * yd))


def test_f9_roc_tracks_the_lawn_mower_better_than_tdc_under_payload_variation(ibubble) -> None:
    """Two periods (126 s) at 20 Hz; the PLANT's m, I and M_A vary as 1 + 0.5|sin 0.2t| (Roy et al. 2013 §4,
    ParameterVariation), the laws know only the file. TDC: t_d = 50 ms = one period at 20 Hz."""
    variation = Disturbances(parameter_variation=ParameterVariation(0.5, 0.5, 0.5, omega=0.2))
    r0 = lawn_mower(0.0)
    start = NavState(position_ned=r0.position_ned.copy(), quaternion=quaternion_from_euler(0.0, 0.0, r0.yaw))
    rms, peak = {}, {}
    for name in ("roc", "tdc"):
        f = fly(make_control_law(name, {}, ibubble), ibubble, lawn_mower, 126.0, 20.0, 5, start, variation)
        e = np.linalg.norm(f.eta[:, :3] - f.eta_d[:, :3], axis=1)
        e_yaw = wrapped(f.eta[:, 5] - f.eta_d[:, 3])
        rms[name], peak[name] = float(np.sqrt(np.mean(e**2))), float(e.max())
        print(f"F9 {name}: RMS position error {rms[name]:.4f} m, peak {peak[name]:.4f} m, "
              f"RMS heading error {np.sqrt(np.mean(e_yaw**2)):.4f} rad, |roll| max {np.abs(f.eta[:, 3]).max():.2e}")
        assert peak[name] < 0.2 and np.abs(e_yaw).max() < 0.05  # bounded
        assert e[f.t > 60.0].max() < 0.1  # and stays bounded in the second period
    assert rms["roc"] < rms["tdc"]


def test_tdc_acceleration_is_the_velocity_change_over_the_delay_and_its_error_shrinks_with_it(ibubble) -> None:
    """How TDC gets η̈: η̈(t − L) = (η̇(t) − η̇(t − L))/L from the estimated velocity (L = one period
    here), the mean acceleration the held wrench produced. Checked against the flown states, and by
    its consequence (Roy et al. 2013 §6.3): the lawn-mower RMS error falls as L shrinks."""
    r0 = lawn_mower(0.0)
    start = NavState(position_ned=r0.position_ned.copy(), quaternion=quaternion_from_euler(0.0, 0.0, r0.yaw))
    rms = {}
    for rate in (5.0, 10.0, 20.0, 50.0):
        law = make_control_law("tdc", {"time_delay": 0.0}, ibubble)
        estimates = []
        f = fly(law, ibubble, lawn_mower, 40.0, rate, round(100 / rate), start,
                on_step=lambda k, t, s, tau, law=law, out=estimates: out.append(law.last_acceleration.copy()))
        assert law._delay_steps(1.0 / rate) == 1
        # η̇ from the recorded states: [R v; T ω]; its backward difference is what the law used
        eta_dot = np.array([np.concatenate([rotation_matrix_from_euler(*eta[3:]) @ nu[:3],
                                            euler_rate_matrix(eta[3], eta[4]) @ nu[3:]])
                            for eta, nu in zip(f.eta, f.nu, strict=True)])
        np.testing.assert_allclose(np.array(estimates)[1:], np.diff(eta_dot, axis=0) * rate, atol=1e-9)
        e = np.linalg.norm(f.eta[:, :3] - f.eta_d[:, :3], axis=1)
        rms[rate] = float(np.sqrt(np.mean(e[f.t > 10.0] ** 2)))
    print("TDC RMS position error at L = 200, 100, 50, 20 ms:", {1000 / r: round(v, 5) for r, v in rms.items()})
    values = [rms[r] for r in (5.0, 10.0, 20.0, 50.0)]
    assert values == sorted(values, reverse=True)


# ---------------------------------------------------------------------------- F11 / F12: robust filter


def test_f11_robust_filter_station_keeping_settles_as_song(jhurov) -> None:
    """η(0) = 0 -> η_d = [10, 10, 10 m, 1 rad] under eq. (39), 100 Hz (the paper's 0.01 s): no overshoot,
    1 % settling ≈ 251 s (x, y, z) and ≈ 23.5 s (yaw) within ±5 %, peak force < 200 N (notes §5)."""
    law = make_control_law("robust_filter", {}, jhurov)
    target = np.array([10.0, 10.0, 10.0, 1.0])
    ref = Reference(position_ned=target[:3].copy(), yaw=1.0)
    f = fly(law, jhurov, lambda _t: ref, 300.0, 100.0, 1, NavState(), SONG_DISTURBANCE)
    for col, i, expected in ((0, 0, 251.0), (1, 1, 251.4), (2, 2, 251.5), (3, 5, 23.5)):
        y = f.eta[:, i]
        settle = settling_time(f.t, y, target[col], 0.01 * target[col])
        print(f"F11 DOF {i}: 1 % settling {settle:.2f} s (notes {expected} s), overshoot "
              f"{y.max() - target[col]:+.2e}, peak |τ| {np.abs(f.tau[:, i]).max():.1f}")
        assert settle == pytest.approx(expected, rel=0.05)
        assert y.max() - target[col] < 1e-3 * target[col]  # no overshoot
    e100 = target[:3] - f.eta[np.searchsorted(f.t, 100.0), :3]
    assert np.allclose(e100, 1.6121, atol=0.01)  # the ideal (24): e(100 s) = 1.6121 m
    assert np.abs(f.tau[:, :3]).max() < 200.0


def helix(t: float) -> Reference:
    """Song & Arshad 2016 §3.2: radius 5 m, z_d = 2.5 ψ_d / π, ψ_d = 0.004 t² (t < 5 s), 0.04 t − 0.1 after."""
    psi, rate = (0.004 * t * t, 0.008 * t) if t < 5.0 else (0.04 * t - 0.1, 0.04)
    c, s = math.cos(psi), math.sin(psi)
    return body_reference(np.array([5.0 * c, 5.0 * s, 2.5 * psi / math.pi]),
                          np.array([-5.0 * s * rate, 5.0 * c * rate, 2.5 * rate / math.pi]), psi, rate)


@pytest.mark.parametrize(("vehicle", "notes_x"), [("jhurov", 0.0558), ("jhurov_alt_drag", 0.0099)])
def test_f12_robust_filter_helix(vehicle: str, notes_x: float) -> None:
    """200 s of the helix under eq. (39) from η(0) = η_d(0): heading error ≤ 0.005 rad, a yaw-moment
    step of −I_z·0.008 ≈ −0.30 N·m at t = 5 s, position error near the notes' 0.0558 (Reading A)
    and 0.0099 m (Reading B). The plant here has Coriolis terms the notes' re-simulation lacks."""
    params = load_vehicle(vehicle)
    law = make_control_law("robust_filter", {}, params)
    f = fly(law, params, helix, 200.0, 100.0, 1, NavState(position_ned=np.array([5.0, 0.0, 0.0])), SONG_DISTURBANCE)
    e = np.abs(f.eta[:, :3] - f.eta_d[:, :3]).max(axis=0)
    e_yaw = np.abs(wrapped(f.eta[:, 5] - f.eta_d[:, 3])).max()
    k = int(np.searchsorted(f.t, 5.0))
    jump = f.tau[k + 1, 5] - f.tau[k, 5]
    print(f"F12 {vehicle}: max |e| x {e[0]:.4f} y {e[1]:.4f} z {e[2]:.4f} m (notes x {notes_x}), heading "
          f"{e_yaw:.5f} rad, yaw-moment step at 5 s {jump:+.3f} N·m (−I_z·0.008 = {-0.008 * params.inertia[2, 2]:.3f})")
    assert e_yaw <= 0.005
    assert jump == pytest.approx(-0.008 * params.inertia[2, 2], rel=0.1)
    assert abs(np.diff(f.tau[k + 2:k + 50, 5])).max() < 0.1 * abs(jump)  # a step, not a transient
    if vehicle == "jhurov":
        assert e[0] == pytest.approx(notes_x, rel=0.05)
    else:
        assert e[0] == pytest.approx(notes_x, rel=0.15) and e[1] < 0.0125
    assert e[2] < 0.01


def test_robust_filter_filter_is_exact_and_has_unit_dc_gain(jhurov) -> None:
    """F_LP = 180/((s+6)(s+30)) (notes V3): the discretised G1, G2 match the continuous step responses."""
    from auv_control.laws.robust_filter import discretise

    law = make_control_law("robust_filter", {}, jhurov)
    phi1, gam1, phi2, gam2 = law._coefficients(0.01)
    x, y = np.zeros(2), 0.0
    for _ in range(100):  # 1 s of a unit step into G1 = 180/(s(s+36)) and G2 = 180/(s+36)
        x = phi1 @ x + gam1
        y = phi2 * y + gam2
    t = 1.0
    a, c = 36.0, 180.0
    assert x[0] == pytest.approx(c / a * (t - (1 - math.exp(-a * t)) / a), rel=1e-12)
    assert y == pytest.approx(c / a * (1 - math.exp(-a * t)), rel=1e-12)
    phi, gam = discretise(np.array([[-2.0]]), np.array([[2.0]]), 0.5)
    assert phi[0, 0] == pytest.approx(math.exp(-1.0)) and gam[0, 0] == pytest.approx(1 - math.exp(-1.0))


def test_robust_filter_refuses_an_underdamped_design(jhurov) -> None:
    with pytest.raises(ValueError, match="K_D² > 4 K_P"):
        make_control_law("robust_filter", {"kd.x": 0.3}, jhurov)


# ---------------------------------------------------------------------------- F13: NN backstepping


def spiral(t: float) -> Reference:
    """A descending 3-D spiral (Xu et al.'s (2020) parameterisation is lost): radius 8 m, 0.48 m/s, 0.02 m/s down."""
    p = 0.06 * t
    pos = np.array([8.0 * math.sin(p), 8.0 * (1.0 - math.cos(p)), 3.0 + 0.02 * t])
    vel = np.array([0.48 * math.cos(p), 0.48 * math.sin(p), 0.02])
    return body_reference(pos, vel, math.atan2(vel[1], vel[0]), 0.06)


@pytest.mark.parametrize("nominal", [1.0, 0.8])
def test_f13_nn_backstepping_settles_near_r1_and_saturates_only_at_first(ibubble, nominal: float) -> None:
    """iBubble from 4.7 m off the spiral, 500 Hz (K2 = 120 needs ≲ 5 ms, notes §3.7): the position error
    converges to ρ∞ = r1 = 0.1 m (the point-ahead offset), the surge force saturates only in the initial
    transient, forward speed; with every nominal coefficient 20 % low (Xu et al. 2020) it still converges."""
    scales = {f"nominal.{k}_scale": nominal for k in ("mass", "damping", "restoring")}
    law = make_control_law("nn_backstepping", scales, ibubble)
    f = fly(law, ibubble, spiral, 25.0, 500.0, 1, NavState(position_ned=np.array([-3.0, 2.0, 1.0])))
    e = np.linalg.norm(f.eta[:, :3] - f.eta_d[:, :3], axis=1)
    saturated = np.flatnonzero(np.any(np.abs(f.tau - f.applied) > 1e-6, axis=1))
    late = f.t > 15.0
    print(f"F13 nominal x{nominal}: |e| at 5/10/20/25 s = "
          f"{[round(float(e[np.searchsorted(f.t, s) - 1]), 4) for s in (5, 10, 20, 25)]} m (r1 = 0.1), last "
          f"saturated step at {f.t[saturated[-1]]:.2f} s, mean surge {f.nu[late, 0].mean():.3f} m/s")
    assert np.all(np.abs(e[late] - 0.1) < 0.01)
    assert saturated.size > 0 and f.t[saturated[-1]] < 10.0
    assert f.nu[late, 0].mean() > 0.4  # forward, not reversing (the point-ahead convention)
    assert np.abs(f.nu[late, 1:3]).max() < 0.1  # unactuated sway and heave stay small


def test_rbf_separable_features_equal_the_naive_network(ibubble) -> None:
    law = make_control_law("nn_backstepping", {}, ibubble)
    assert law.rbf.size == 59049
    for x in ([0.3, -0.1, 0.05, 0.2, -0.4], [6.0, -7.0, 3.3, 0.0, 1.0]):
        np.testing.assert_allclose(law.rbf.features(np.array(x)), law.rbf.features_naive(np.array(x)), rtol=1e-12)
    h = law.rbf.features(np.array([0.3, -0.1, 0.05, 0.2, -0.4]))
    law.rbf.learn(h, np.array([1.0, -2.0, 0.5]), 1.0, 0.5, 0.01, np.array([True, True, False]))
    np.testing.assert_allclose(law.rbf.weights[:, :2], np.outer(h, [0.01, -0.02]), rtol=1e-12)
    assert np.all(law.rbf.weights[:, 2] == 0.0)
    law.rbf.learn(h, np.zeros(3), 1.0, 0.5, 0.01, np.ones(3, dtype=bool))  # σ-modification decay
    np.testing.assert_allclose(law.rbf.weights[:, 0], np.outer(h, [0.01])[:, 0] * (1 - 0.005), rtol=1e-12)


# ---------------------------------------------------------------------------- hysteresis PID (Mehdi 2017)


def test_pid_hysteresis_stops_chasing_a_jittering_set_point(ibubble) -> None:
    """A diver-like set-point jittering ±4 cm at 5 Hz around a fixed point: with Algorithm 2 the settled
    vehicle stops answering it (less thrust activity) and stays within δ2 of the set-point."""
    rng = np.random.default_rng(4)
    jitter = rng.uniform(-0.04, 0.04, size=(400, 3))

    def ref(t: float) -> Reference:
        return Reference(position_ned=np.array([2.0, 1.0, 1.5]) + jitter[int(t * 5.0)], yaw=0.3)

    activity, offsets = {}, {}
    for enabled in (0.0, 1.0):
        law = make_control_law("pid", {"hysteresis.enabled": enabled}, ibubble)
        f = fly(law, ibubble, ref, 70.0, 10.0, 10)
        late = f.t > 40.0
        activity[enabled] = float(np.abs(np.diff(f.tau[late, :3], axis=0)).sum())
        offsets[enabled] = float(np.abs(f.eta[late, :3] - np.array([2.0, 1.0, 1.5])).max())
    print(f"hysteresis: wrench activity {activity[0.0]:.1f} -> {activity[1.0]:.1f} N, worst offset "
          f"{offsets[0.0]:.3f} -> {offsets[1.0]:.3f} m")
    assert activity[1.0] < 0.5 * activity[0.0]
    assert offsets[1.0] < 0.3 + 0.04


# ---------------------------------------------------------------------------- bumpless start


@pytest.mark.parametrize("name", ["pid", *ROV_LAWS])
def test_initialize_makes_the_first_wrench_the_last_one(ibubble, name: str) -> None:
    """After 20 s under pid on a moving reference, `initialize` seeds the new law: its first wrench
    equals the last one within 5 % of the wrench limits (nn_backstepping: its own surge/pitch/yaw
    channels; it commands no sway, heave or roll), and the run goes on bounded."""
    limits = np.maximum(np.abs(make_control_law("roc", {}, ibubble).lo), make_control_law("roc", {}, ibubble).hi)
    r0 = lawn_mower(0.0)
    start = NavState(position_ned=r0.position_ned.copy(), quaternion=quaternion_from_euler(0.0, 0.0, r0.yaw))
    jumps = {}

    class Switching:
        """pid, then `name` from t = 20 s, seeded with the last wrench sent (the node's swap)."""

        def __init__(self) -> None:
            self.law, self.t, self.last = make_control_law("pid", {}, ibubble), 0.0, np.zeros(6)

        def compute(self, state, ref, dt):
            if abs(self.t - 20.0) < 1e-9:
                self.law = make_control_law(name, {}, ibubble)
                assert initialize_law(self.law, state, ref, self.last)
                tau = self.law.compute(state, ref, dt)
                jumps["first"] = tau - self.last
            else:
                tau = self.law.compute(state, ref, dt)
            self.t += dt
            self.last = np.asarray(tau, dtype=float)
            return tau

    switching = Switching()
    rate = 500.0 if name == "nn_backstepping" else 20.0
    f = fly(switching, ibubble, lawn_mower, 30.0, rate, 1 if rate > 100 else 5, start)
    channels = [0, 4, 5] if name == "nn_backstepping" else list(range(6))
    relative = np.abs(jumps["first"][channels]) / limits[channels]
    print(f"bumpless pid -> {name}: first-wrench jump {np.round(jumps['first'], 3)} ({100 * relative.max():.2f} % "
          "of the limits)")
    assert relative.max() <= 0.05
    assert np.linalg.norm(f.eta[:, :3] - f.eta_d[:, :3], axis=1).max() < 1.0


# ---------------------------------------------------------------------------- interface


@pytest.mark.parametrize("name", ROV_LAWS)
def test_parameters_have_ranges_and_are_checked(ibubble, name: str) -> None:
    specs = parameter_specs(name)
    assert all(s.name.startswith(f"{name}.") and s.minimum is not None and s.maximum is not None for s in specs)
    assert {f"{name}.nominal.mass_scale", f"{name}.limits.force_x_max"} <= {s.name for s in specs}
    with pytest.raises(InvalidControlParamsError, match="unknown parameter"):
        make_control_law(name, {"no_such_gain": 1.0}, ibubble)
    with pytest.raises(InvalidControlParamsError, match="nominal.mass_scale"):
        make_control_law(name, {"nominal.mass_scale": -1.0}, ibubble)
    with pytest.raises(ValueError, match="vehicle description"):
        make_control_law(name, {}, None)
    with pytest.raises(ValueError, match="Fossen"):
        make_control_law(name, {}, load_vehicle("sdv"))
    assert name in CONTROL_LAWS


@pytest.mark.parametrize("name", ROV_LAWS)
def test_non_finite_input_gives_zero_and_keeps_the_state(ibubble, name: str) -> None:
    law = make_control_law(name, {}, ibubble)
    state = NavState(position_ned=np.array([0.1, 0.0, 0.2]), velocity_body=np.array([0.1, 0, 0, 0, 0, 0.01]))
    ref = Reference(position_ned=np.array([1.0, 0.0, 1.0]), yaw=0.2)
    law.compute(state, ref, 0.1)
    twin = make_control_law(name, {}, ibubble)
    twin.compute(state, ref, 0.1)
    bad = NavState(position_ned=np.array([math.nan, 0.0, 0.0]))
    assert np.all(law.compute(bad, ref, 0.1) == 0.0) and not law.last_input_valid
    np.testing.assert_array_equal(law.compute(state, ref, 0.1), twin.compute(state, ref, 0.1))


def test_a_wrong_nominal_model_changes_what_the_law_believes(ibubble) -> None:
    """nominal.mass_scale is the law-side mismatch: ROC's inertia term scales with it exactly."""
    state = NavState(position_ned=np.array([0.1, 0.0, 0.0]))
    ref = Reference(position_ned=np.zeros(3))
    exact = make_control_law("roc", {"beta": 0.0, "disturbance_bound": 0.0}, ibubble).compute(state, ref, 0.1)
    heavy = make_control_law("roc", {"beta": 0.0, "disturbance_bound": 0.0, "nominal.mass_scale": 1.5},
                             ibubble).compute(state, ref, 0.1)
    assert heavy[0] == pytest.approx(1.5 * exact[0])
