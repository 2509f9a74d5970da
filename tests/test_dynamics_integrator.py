"""RK4: fourth-order convergence and quaternion norm, on a known ODE and on the vehicle."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_common.rotations import quaternion_from_euler
from auv_common.vehicle import load_vehicle
from auv_dynamics.fossen import QUAT, FossenModel
from auv_dynamics.integrator import rk4_step, step_vehicle

pytestmark = pytest.mark.unit


@pytest.fixture(scope="module")
def model() -> FossenModel:
    return FossenModel(load_vehicle("ibubble"))


def _orders(errors: list[float]) -> list[float]:
    return [math.log2(a / b) for a, b in zip(errors, errors[1:], strict=False)]


def test_rk4_is_fourth_order_on_an_exact_solution() -> None:
    """ẏ = y cos t, y(0) = 1 has y = exp(sin t); time is carried as a second state, z = [y, t]."""

    def f(z: np.ndarray, gain: float) -> np.ndarray:
        return np.array([gain * z[0] * math.cos(z[1]), 1.0])

    def solve(dt: float) -> float:
        z = np.array([1.0, 0.0])
        for _ in range(round(2.0 / dt)):
            z = rk4_step(f, z, dt, 1.0)  # extra args are passed through to f
        return float(z[0])

    errors = [abs(solve(dt) - math.exp(math.sin(2.0))) for dt in (0.1, 0.05, 0.025)]
    for order in _orders(errors):
        assert 3.7 < order < 4.3


def _run(model: FossenModel, x0: np.ndarray, tau: np.ndarray, duration: float, dt: float) -> np.ndarray:
    x = x0.copy()
    for _ in range(round(duration / dt)):
        x = step_vehicle(model, x, tau, dt)
    return x


def test_rk4_is_fourth_order_on_tumbling_surging_vehicle(model: FossenModel) -> None:
    """Full nonlinear model (Coriolis, quadratic drag, restoring, quaternion kinematics).

    |ν|ν is only C¹ at ν = 0, which would cost an order on the step where a velocity crosses
    zero: the manoeuvre keeps every component of ν above ~0.1 for its 2 s.
    """
    x0 = np.zeros(13)
    x0[QUAT] = quaternion_from_euler(0.3, -0.2, 0.5)
    x0[7:] = [0.4, 0.2, 0.1, 0.8, 0.5, 0.6]
    tau = np.array([60.0, 20.0, 20.0, 8.0, 3.0, 6.0])
    steps = (0.04, 0.02, 0.01)
    reference = _run(model, x0, tau, 2.0, steps[-1] / 64)
    assert np.min(reference[7:]) > 0.05  # still no sign change at the end
    errors = [float(np.linalg.norm(_run(model, x0, tau, 2.0, dt) - reference)) for dt in steps]
    assert errors[-1] < 1e-8
    for order in _orders(errors):
        assert 3.7 < order < 4.3


def test_quaternion_stays_unit_over_a_long_tumble(model: FossenModel) -> None:
    params = dataclasses.replace(model.params, volume=model.params.mass / model.params.rho, r_b=model.params.r_g)
    tumbling = FossenModel(dataclasses.replace(params, linear_damping=np.zeros(6), quadratic_damping=np.zeros(6)))
    x0 = np.zeros(13)
    x0[QUAT] = quaternion_from_euler(0.5, 0.4, -1.0)
    x0[7:] = [0.2, -0.1, 0.1, 1.5, -1.0, 2.0]
    tau = np.array([0.0, 0.0, 0.0, 0.3, -0.2, 0.1])

    x = x0.copy()
    worst = 0.0
    for _ in range(30000):  # 300 s at 100 Hz
        x = step_vehicle(tumbling, x, tau, 0.01)
        worst = max(worst, abs(np.linalg.norm(x[QUAT]) - 1.0))
    assert worst < 1e-12

    raw = x0.copy()
    for _ in range(1000):  # 10 s without renormalisation
        raw = rk4_step(tumbling.derivative, raw, 0.01, tau)
    drift = abs(np.linalg.norm(raw[QUAT]) - 1.0)
    assert drift < 1e-6
