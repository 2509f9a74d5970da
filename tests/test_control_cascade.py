"""Cascade PID law in closed loop on a simple iBubble plant, plus the law registry.

Plant: six decoupled body axes M v̇ + d_l v + d_q |v| v + g = τ + disturbance (iBubble numbers,
restoring 4.7 N·m/rad in roll and pitch), NED kinematics through the ZYX Euler angles,
integrated by RK4 at 100 Hz with the controller's wrench held between its ticks (10 or 20 Hz).
Targets from the brief: a 0.5 m/s survey leg with cross-track < 0.1 m in steady state, depth
steps of 1-3 m with < 10 % overshoot, 90° turns in < 15 s, no sustained oscillation.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_common.frames import wrap_angle
from auv_common.nav_types import NavState, Reference
from auv_common.rotations import quaternion_from_euler, rotation_matrix_from_euler
from auv_control.laws import (
    CONTROL_LAWS,
    CascadePidLaw,
    ControlLaw,
    InvalidControlParamsError,
    UnknownControlLaw,
    default_params,
    make_control_law,
)

pytestmark = pytest.mark.unit

MASS = np.array([36.0, 44.4, 44.4, 1.64, 2.71, 3.16])
D_LIN = np.array([5.0, 10.0, 10.0, 2.0, 2.0, 2.0])
D_QUAD = np.array([181.0, 606.0, 281.0, 2.0, 4.2, 3.45])
RESTORING = 4.7  # N·m/rad: CB 2 cm above CG
BUOYANCY = np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0])  # net 5 N upward (FRD +z is down)


class Plant:
    """Decoupled 6-DOF body dynamics with full Euler kinematics (see module docstring)."""

    def __init__(self, eta0=None, disturbance=BUOYANCY) -> None:
        self.eta = np.zeros(6) if eta0 is None else np.array(eta0, dtype=float)
        self.nu = np.zeros(6)
        self.disturbance = np.asarray(disturbance, dtype=float)

    def _deriv(self, eta: np.ndarray, nu: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        phi, theta, psi = eta[3:]
        g = np.array([0.0, 0.0, 0.0, RESTORING * math.sin(phi) * math.cos(theta), RESTORING * math.sin(theta), 0.0])
        nu_dot = (tau + self.disturbance - D_LIN * nu - D_QUAD * np.abs(nu) * nu - g) / MASS
        t_theta = np.array(
            [
                [1.0, math.sin(phi) * math.tan(theta), math.cos(phi) * math.tan(theta)],
                [0.0, math.cos(phi), -math.sin(phi)],
                [0.0, math.sin(phi) / math.cos(theta), math.cos(phi) / math.cos(theta)],
            ]
        )
        eta_dot = np.concatenate([rotation_matrix_from_euler(phi, theta, psi) @ nu[:3], t_theta @ nu[3:]])
        return eta_dot, nu_dot

    def step(self, tau: np.ndarray, h: float) -> None:
        e, n = self.eta, self.nu
        k1 = self._deriv(e, n, tau)
        k2 = self._deriv(e + h / 2 * k1[0], n + h / 2 * k1[1], tau)
        k3 = self._deriv(e + h / 2 * k2[0], n + h / 2 * k2[1], tau)
        k4 = self._deriv(e + h * k3[0], n + h * k3[1], tau)
        self.eta = e + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        self.nu = n + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])

    def nav(self) -> NavState:
        return NavState(
            position_ned=self.eta[:3].copy(),
            quaternion=quaternion_from_euler(*self.eta[3:]),
            velocity_body=self.nu.copy(),
        )


def closed_loop(ref_fn, horizon: float, rate: float, plant: Plant | None = None, delay: int = 0, params=None):
    """Run the law against the plant; `delay` holds each wrench back that many control ticks."""
    law = make_control_law("pid", params or {})
    plant = plant or Plant()
    dt = 1.0 / rate
    substeps = int(round(100.0 / rate))
    queue = [np.zeros(6)] * delay
    t_log, eta_log, nu_log, tau_log = [], [], [], []
    for k in range(int(round(horizon * rate))):
        tau = law.compute(plant.nav(), ref_fn(k * dt), dt)
        queue.append(tau)
        applied = queue.pop(0)
        t_log.append(k * dt)
        eta_log.append(plant.eta.copy())
        nu_log.append(plant.nu.copy())
        tau_log.append(tau)
        for _ in range(substeps):
            plant.step(applied, dt / substeps)
    return np.array(t_log), np.array(eta_log), np.array(nu_log), np.array(tau_log)


def settling_time(t: np.ndarray, y: np.ndarray, target: float, band: float) -> float:
    outside = np.flatnonzero(np.abs(y - target) > band)
    if outside.size == 0:
        return 0.0
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < t.size else math.inf


# ---------------------------------------------------------------------------- closed loop


@pytest.mark.parametrize("rate", [10.0, 20.0])
@pytest.mark.parametrize("step", [1.0, 2.0, 3.0])
def test_depth_step_without_overshoot(step: float, rate: float) -> None:
    t, eta, _, tau = closed_loop(lambda _t: Reference(position_ned=np.array([0.0, 0.0, step])), 60.0, rate)
    z = eta[:, 2]
    assert (z.max() - step) / step < 0.10
    assert settling_time(t, z, step, 0.02 * step) < 20.0
    assert abs(z[-1] - step) < 0.01  # the integrator carries the 5 N of buoyancy
    assert tau[-1, 2] == pytest.approx(5.0, abs=0.05)
    assert np.abs(eta[:, 3:5]).max() < 1e-9  # decoupled plant: nothing leaks into roll/pitch


@pytest.mark.parametrize("rate", [10.0, 20.0])
def test_yaw_90_degree_turn_under_15_s(rate: float) -> None:
    target = math.radians(90.0)
    t, eta, _, _ = closed_loop(lambda _t: Reference(yaw=target), 40.0, rate)
    psi = np.degrees(eta[:, 5])
    assert settling_time(t, psi, 90.0, 2.0) < 15.0
    assert psi.max() - 90.0 < 5.0
    assert abs(psi[-1] - 90.0) < 0.05
    assert np.abs(eta[:, :2]).max() < 0.05  # station kept while turning


def test_yaw_turn_takes_the_short_way_across_180() -> None:
    start, target = math.radians(170.0), math.radians(-170.0)
    _, eta, _, _ = closed_loop(lambda _t: Reference(yaw=target), 30.0, 10.0, Plant([0, 0, 0, 0, 0, start]))
    offsets = np.array([wrap_angle(p - start) for p in eta[:, 5]])
    assert offsets.min() > -math.radians(1.0)  # never turned toward 0°
    assert abs(wrap_angle(eta[-1, 5] - target)) < math.radians(0.5)


@pytest.mark.parametrize("rate", [10.0, 20.0])
def test_survey_leg_cross_track_below_10_cm(rate: float) -> None:
    """0.5 m/s along 030°, starting 1 m off the line, against an 8 N sideways current force."""
    course = math.radians(30.0)
    c, s = math.cos(course), math.sin(course)

    def ref(t: float) -> Reference:
        along = 0.5 * t
        return Reference(
            position_ned=np.array([along * c, along * s, 2.0]), yaw=course, velocity_body=np.array([0.5, 0.0, 0.0])
        )

    plant = Plant([-1.0 * s, 1.0 * c, 2.0, 0.0, 0.0, course], disturbance=BUOYANCY + [0.0, 8.0, 0.0, 0, 0, 0])
    t, eta, nu, _ = closed_loop(ref, 90.0, rate, plant)
    cross = -s * eta[:, 0] + c * eta[:, 1]
    along_err = c * eta[:, 0] + s * eta[:, 1] - 0.5 * t
    steady = t > 40.0
    assert np.abs(cross[steady]).max() < 0.1
    assert np.abs(along_err[steady]).max() < 0.1
    assert np.abs(nu[steady, 0] - 0.5).max() < 0.01
    assert settling_time(t, cross, 0.0, 0.1) < 20.0
    assert np.abs(cross).max() <= 1.0 + 1e-9  # converges without swinging past the start offset


def test_roll_and_pitch_are_levelled() -> None:
    plant = Plant([0.0, 0.0, 0.0, math.radians(20.0), math.radians(10.0), 0.0], disturbance=np.zeros(6))
    t, eta, _, _ = closed_loop(lambda _t: Reference(), 10.0, 10.0, plant)
    roll, pitch = np.degrees(eta[:, 3]), np.degrees(eta[:, 4])
    assert np.abs(roll[t >= 3.0]).max() < 1.0
    assert np.abs(pitch[t >= 3.0]).max() < 0.5
    assert roll.min() > -0.2 * 20.0  # undershoot below 20 %
    assert pitch.min() > -0.2 * 10.0


def test_still_damped_with_one_sample_of_delay() -> None:
    target = Reference(position_ned=np.array([2.0, 1.0, 2.0]), yaw=math.radians(90.0))
    t, eta, _, tau = closed_loop(lambda _t: target, 60.0, 10.0, delay=1)
    assert (eta[:, 2].max() - 2.0) / 2.0 < 0.10
    assert np.degrees(eta[:, 5]).max() - 90.0 < 5.0
    final = np.array([2.0, 1.0, 2.0, 0.0, 0.0, math.radians(90.0)])
    assert np.abs(eta[-1] - final).max() < 0.01


def test_no_sustained_oscillation() -> None:
    target = Reference(position_ned=np.array([3.0, -2.0, 2.5]), yaw=math.radians(-120.0))
    t, eta, nu, tau = closed_loop(lambda _t: target, 80.0, 10.0)
    tail = t > 60.0
    assert np.abs(nu[tail]).max() < 1e-3
    assert tau[tail].std(axis=0).max() < 1e-3


# ---------------------------------------------------------------------------- output properties

finite = st.floats(-1e3, 1e3, allow_nan=False)
speeds = st.floats(-5.0, 5.0, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(
    pos=st.lists(finite, min_size=3, max_size=3),
    quat=st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 1e-3),
    vel=st.lists(speeds, min_size=6, max_size=6),
    ref_pos=st.lists(finite, min_size=3, max_size=3),
    ref_yaw=st.floats(-10.0, 10.0),
    ref_vel=st.lists(speeds, min_size=3, max_size=3),
    dt=st.floats(1e-3, 5.0),
)
def test_output_is_finite_and_within_limits(pos, quat, vel, ref_pos, ref_yaw, ref_vel, dt) -> None:
    law = CascadePidLaw()
    state = NavState(np.array(pos), np.array(quat), np.array(vel))
    ref = Reference(np.array(ref_pos), ref_yaw, np.array(ref_vel), 0.0)
    for _ in range(3):
        tau = law.compute(state, ref, dt)
        assert tau.shape == (6,)
        assert np.all(np.isfinite(tau))
        assert np.all(tau >= law.lo) and np.all(tau <= law.hi)
    sp = law.last_setpoint
    assert abs(sp[0]) <= law.max_u + 1e-12 and abs(sp[1]) <= law.max_v + 1e-12
    assert abs(sp[2]) <= law.max_w + 1e-12 and abs(sp[3]) <= law.max_r + 1e-12


def test_non_finite_input_gives_zero_and_leaves_integrators_alone() -> None:
    state = NavState(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0, 0, 0]), np.zeros(6))
    ref = Reference(np.array([1.0, 0.5, 2.0]), 0.3)
    clean, poisoned = CascadePidLaw(), CascadePidLaw()
    for law in (clean, poisoned):
        law.compute(state, ref, 0.1)
    bad = NavState(np.array([np.nan, 0.0, 1.0]), np.array([1.0, 0, 0, 0]), np.zeros(6))
    np.testing.assert_array_equal(poisoned.compute(bad, ref, 0.1), np.zeros(6))
    assert not poisoned.last_input_valid
    np.testing.assert_array_equal(poisoned.compute(state, ref, 0.1), clean.compute(state, ref, 0.1))
    assert poisoned.last_input_valid


def test_horizontal_set_point_keeps_its_direction_when_saturated() -> None:
    law = CascadePidLaw()
    law.compute(NavState(), Reference(position_ned=np.array([30.0, 40.0, 0.0])), 0.1)
    u_sp, v_sp = law.last_setpoint[:2]
    assert abs(v_sp) == pytest.approx(law.max_v)
    assert v_sp / u_sp == pytest.approx(40.0 / 30.0)


def test_reset_forgets_the_integrators() -> None:
    state, ref = NavState(), Reference(position_ned=np.array([1.0, 0.0, 1.0]), yaw=0.5)
    law = CascadePidLaw()
    first = law.compute(state, ref, 0.1)
    for _ in range(20):
        law.compute(state, ref, 0.1)
    law.reset()
    np.testing.assert_array_equal(law.compute(state, ref, 0.1), first)


# ---------------------------------------------------------------------------- registry and params


def test_registry_and_protocol() -> None:
    assert CONTROL_LAWS["pid"] is CascadePidLaw
    assert {"pid", "tdc", "roc", "robust_filter", "nn_backstepping", "sdv_plain", "sdv_integral",
            "sdv_modified_integral", "sdv_compensation", "sdv_dec", "sdv_modified_dec",
            "sdv_heading"} == set(CONTROL_LAWS)
    law = make_control_law("pid", {})
    assert isinstance(law, ControlLaw)
    assert law.name == "pid"


def test_unknown_controller_name_rejected_with_a_reason() -> None:
    with pytest.raises(UnknownControlLaw) as info:
        make_control_law("lqr", {})
    assert isinstance(info.value, ValueError)
    assert "'lqr'" in str(info.value) and "'pid'" in str(info.value) and "'roc'" in str(info.value)
    with pytest.raises(UnknownControlLaw, match="known"):
        default_params("mpc")


def test_parameters_are_checked() -> None:
    with pytest.raises(InvalidControlParamsError, match="surge.kpp"):
        make_control_law("pid", {"surge.kpp": 1.0})
    with pytest.raises(InvalidControlParamsError, match="finite number"):
        make_control_law("pid", {"surge.kp": "fast"})
    with pytest.raises(ValueError, match="yaw.ki"):
        make_control_law("pid", {"yaw.ki": -1.0})
    with pytest.raises(ValueError, match="limits.force_z"):
        make_control_law("pid", {"limits.force_z_min": 10.0})
    nested = make_control_law("pid", {"surge": {"kp": 55.0}, "limits": {"moment_z_max": 30.0}})
    assert nested.params["surge.kp"] == 55.0
    assert nested.hi[5] == 30.0


def test_defaults_are_floats_and_the_only_place_the_gains_are_written() -> None:
    """The law's defaults are the gains (no package params file repeats them): the controller node
    declares exactly these values, and its default law is a registered one."""
    from auv_control.parameters import CONTROLLER_PARAMETERS

    defaults = default_params("pid")
    assert all(type(v) is float for v in defaults.values())  # ROS double parameters
    assert defaults["limits.force_z_max"] == 105.0 and defaults["limits.force_z_min"] == -83.0
    declared = {spec.name: spec.default for spec in CONTROLLER_PARAMETERS}
    assert declared["controller"] in CONTROL_LAWS
    assert {k.removeprefix("pid."): v for k, v in declared.items() if k.startswith("pid.")} == defaults
    assert not (Path(__file__).resolve().parents[1] / "ros_ws/src/auv_control/config/controller.yaml").exists()
