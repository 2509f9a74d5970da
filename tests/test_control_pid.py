"""Anti-windup PID (Mehdi 2017 Algorithm 1) and the hysteresis deadband (Algorithm 2).

The cascade check reproduces the figures the notes computed for the thesis's depth design
(§2.2): P (A_p = 0.1) over PI (A_v = 10, τ_v = 7, i.e. kp = 70, ki = 10) on the identified
T3D(s) = 0.0546 / (s (18.75 s + 1)): unit-step overshoot 1.38 %, peak at 23.4 s, 2 % settling
46.9 s, initial force 7 N, peak descent rate 0.0765 m/s at 7.7 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from auv_control.pid import AntiWindupPid, HysteresisDeadband

pytestmark = pytest.mark.unit

K3, TAU3 = 0.0546, 18.75


def settling_time(t: np.ndarray, y: np.ndarray, target: float, band: float) -> float:
    outside = np.flatnonzero(np.abs(y - target) > band)
    if outside.size == 0:
        return 0.0
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < t.size else math.inf


def depth_cascade(tau_v: float, dt: float, horizon: float = 150.0) -> dict[str, np.ndarray]:
    """Mehdi 2017 depth cascade on T3D, plant discretised exactly (ZOH) at the controller dt."""
    a = np.array([[0.0, 1.0], [0.0, -1.0 / TAU3]])
    b = np.array([0.0, K3 / TAU3])
    e = np.zeros((3, 3))
    e[:2, :2], e[:2, 2] = a, b
    x_exp = expm(e * dt)
    phi, gamma = x_exp[:2, :2], x_exp[:2, 2]
    a_v, a_p = 10.0, 0.1
    inner = AntiWindupPid(kp=a_v * tau_v, ki=a_v, kd=0.0, dt=dt)
    x = np.zeros(2)
    n = int(round(horizon / dt))
    z, w, force = np.zeros(n + 1), np.zeros(n + 1), np.zeros(n)
    for k in range(n):
        w_sp = a_p * (1.0 - x[0])
        force[k] = inner.update(w_sp, x[1])
        x = phi @ x + gamma * force[k]
        z[k + 1], w[k + 1] = x
    return {"t": np.arange(n + 1) * dt, "z": z, "w": w, "force": force}


# ---------------------------------------------------------------------------- Mehdi 2017 validation


def test_mehdi2017_depth_cascade_reproduces_the_notes() -> None:
    run = depth_cascade(tau_v=7.0, dt=0.005)
    t, z, w = run["t"], run["z"], run["w"]
    assert run["force"][0] == pytest.approx(7.0, abs=1e-9)  # 70 × 0.1 m/s for a 1 m step
    assert (z.max() - 1.0) * 100.0 == pytest.approx(1.38, abs=0.2)
    assert t[np.argmax(z)] == pytest.approx(23.4, abs=0.5)
    assert settling_time(t, z, 1.0, 0.02) == pytest.approx(46.9, abs=1.5)
    assert w.max() == pytest.approx(0.0765, abs=0.001)
    assert t[np.argmax(w)] == pytest.approx(7.7, abs=0.3)
    assert w.min() == pytest.approx(-0.0061, abs=0.0005)  # the small reversal


def test_mehdi2017_cascade_figures_hold_at_the_10hz_node_rate() -> None:
    run = depth_cascade(tau_v=7.0, dt=0.1)
    assert (run["z"].max() - 1.0) * 100.0 == pytest.approx(1.38, abs=0.2)
    assert settling_time(run["t"], run["z"], 1.0, 0.02) == pytest.approx(46.9, abs=1.5)


def test_mehdi2017_pole_zero_cancelling_variant_has_no_overshoot() -> None:
    """τ_v = τ3: z/r = 0.0546 / (s² + 0.546 s + 0.0546), overdamped, t90 = 20.4 s."""
    run = depth_cascade(tau_v=TAU3, dt=0.005)
    assert run["z"].max() <= 1.0 + 1e-6
    t90 = run["t"][np.argmax(run["z"] >= 0.9)]
    assert t90 == pytest.approx(20.4, abs=0.3)


# ---------------------------------------------------------------------------- anti-windup


def saturating_plant_run(tt: float | None) -> tuple[float, float, float]:
    """ẏ = -0.2 y + 0.3 u with |u| <= 1; r = 1.2 needs u = 0.8, so the start saturates for long."""
    dt, r = 0.05, 1.2
    pid = AntiWindupPid(kp=1.0, ki=0.5, kd=0.0, dt=dt, u_min=-1.0, u_max=1.0, tt=tt)
    decay = math.exp(-0.2 * dt)
    y, ys, integral_max = 0.0, [], 0.0
    for _ in range(int(80.0 / dt)):
        u = pid.update(r, y)
        integral_max = max(integral_max, pid.integral)
        y = decay * y + (1.0 - decay) / 0.2 * 0.3 * u
        ys.append(y)
    ys_a = np.array(ys)
    t = np.arange(ys_a.size) * dt
    return (ys_a.max() - r) / r * 100.0, settling_time(t, ys_a, r, 0.02 * r), integral_max


def test_back_calculation_recovers_from_saturation_much_faster() -> None:
    overshoot_aw, settle_aw, i_aw = saturating_plant_run(tt=None)  # default Tt = Ti = 2 s
    overshoot_plain, settle_plain, i_plain = saturating_plant_run(tt=math.inf)
    assert overshoot_plain > 15.0  # the wound-up integrator drives it well past
    assert overshoot_aw < 0.5 * overshoot_plain
    assert settle_aw < settle_plain - 5.0
    assert i_plain > 1.5  # without tracking the integrator stores far more than |u| <= 1 can use
    assert i_aw < 1.0 + 1e-9  # with it, the integrator stays within what the actuator can give


def test_feed_forward_is_inside_the_saturation() -> None:
    pid = AntiWindupPid(kp=1.0, ki=1.0, kd=0.0, dt=0.1, u_min=-5.0, u_max=5.0)
    assert pid.update(0.0, 0.0, ff=8.0) == 5.0
    assert pid.saturated
    for _ in range(200):
        pid.update(1.0, 0.0, ff=8.0)  # error keeps asking for more, the output cannot give it
    assert pid.integral < 0.0  # tracking pulled I down to offset the feed-forward excess
    assert pid.update(0.0, 0.0, ff=0.0) < 5.0


# ---------------------------------------------------------------------------- derivative


def test_derivative_on_measurement_gives_no_kick_on_a_set_point_step() -> None:
    pid = AntiWindupPid(kp=2.0, ki=0.0, kd=5.0, dt=0.1)
    assert pid.update(0.0, 0.0) == 0.0
    assert pid.update(1.0, 0.0) == pytest.approx(2.0, abs=1e-12)  # P only; kd/(Tf+h)·Δr would be 6.7
    assert pid.derivative == 0.0


def test_filtered_derivative_settles_on_the_measurement_slope() -> None:
    kd, dt, slope = 3.0, 0.01, 0.5
    pid = AntiWindupPid(kp=1.0, ki=0.0, kd=kd, dt=dt, tf=0.05)
    for k in range(500):
        pid.update(0.0, slope * k * dt)
    assert pid.derivative == pytest.approx(-kd * slope, rel=1e-6)


def test_reset_seeds_the_derivative() -> None:
    pid = AntiWindupPid(kp=1.0, ki=0.0, kd=1.0, dt=0.1)
    pid.reset(y0=2.0)
    assert pid.update(2.0, 2.0) == 0.0
    pid.reset(y0=0.0)
    assert pid.update(2.0, 2.0) < 2.0 * 1.0 - 1.0  # a jump from y0 is seen by D


# ---------------------------------------------------------------------------- options


def test_angle_mode_takes_the_short_way_round() -> None:
    pid = AntiWindupPid(kp=1.0, ki=0.0, kd=1.0, dt=0.1, angle=True)
    pid.reset(y0=math.radians(-179.0))
    u = pid.update(math.radians(179.0), math.radians(-179.0))
    assert u == pytest.approx(math.radians(-2.0), abs=1e-12)
    # Crossing ±180° is a small step for the derivative, not a 2π jump.
    u2 = pid.update(math.radians(179.0), math.radians(179.5))
    assert abs(pid.derivative) < 1.0
    assert u2 == pytest.approx(math.radians(-0.5) + pid.derivative, abs=1e-12)


def test_default_filter_and_tracking_constants() -> None:
    pid = AntiWindupPid(kp=4.0, ki=1.0, kd=2.0, dt=0.01)
    assert pid.tf == pytest.approx(0.5 / 10.0)  # Td / N
    assert pid.tt == pytest.approx(math.sqrt(4.0 * 0.5))  # √(Ti Td)
    assert AntiWindupPid(kp=4.0, ki=1.0, kd=0.0, dt=0.01).tt == pytest.approx(4.0)  # Ti
    assert AntiWindupPid(kp=0.1, ki=10.0, kd=0.0, dt=0.1).tt == pytest.approx(0.1)  # clamped to dt


def test_dt_override_rescales_the_integrator() -> None:
    pid = AntiWindupPid(kp=0.0, ki=2.0, kd=0.0, dt=0.1)
    pid.update(1.0, 0.0)
    assert pid.integral == pytest.approx(0.2)
    pid.update(1.0, 0.0, dt=0.05)
    assert pid.integral == pytest.approx(0.3)


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="kp"):
        AntiWindupPid(kp=-1.0, ki=0.0, kd=0.0, dt=0.1)
    with pytest.raises(ValueError, match="u_min < u_max"):
        AntiWindupPid(kp=1.0, ki=0.0, kd=0.0, dt=0.1, u_min=1.0, u_max=-1.0)
    with pytest.raises(ValueError, match="sample time"):
        AntiWindupPid(kp=1.0, ki=0.0, kd=0.0, dt=0.0)


# ---------------------------------------------------------------------------- hysteresis


def test_hysteresis_latches_inside_delta1_and_holds_until_delta2() -> None:
    band = HysteresisDeadband(delta1=0.1, delta2=0.5)
    # Converging from far: tracked all the way down to δ1, including through the band.
    assert band(1.0) == 1.0
    assert band(0.3) == 0.3
    assert not band.latched
    assert band(0.05) == 0.0
    assert band.latched
    # Noise inside δ2 is ignored: the latch persists between calls (the thesis bug reset it).
    for e in (0.2, -0.45, 0.5, 0.3, -0.12):
        assert band(e) == 0.0
    # Leaving δ2 unlatches and tracks again, also back inside the band.
    assert band(-0.6) == -0.6
    assert band(0.3) == 0.3
    band(0.0)
    band.reset()
    assert band(0.3) == 0.3


def test_hysteresis_thresholds_checked() -> None:
    with pytest.raises(ValueError, match="delta1 < delta2"):
        HysteresisDeadband(0.5, 0.1)
