"""Motor + ESC model: Mehdi's (2017) T200 transfer function (0.618 s + 75.55)/(s + 77.34), ZOH-exact.

The continuous unit-step response is y(t) = 0.9769 - 0.3589 e^(-77.34 t) (notes §1.5). Sampled
at any node rate the discrete model must land on it exactly, and the interval means must add
up to the exact impulse, because the simulator applies those means as constant forces.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from auv_control.motor_model import T200_DEN, T200_NUM, DiscreteTransferFunction, MotorBank

pytestmark = pytest.mark.unit

POLE = 77.34
DC = 75.55 / 77.34
JUMP = 0.618
RATES = (1000, 200, 100, 50, 10)


def t200_step(t: np.ndarray | float) -> np.ndarray | float:
    return DC - (DC - JUMP) * np.exp(-POLE * np.asarray(t))


def t200_impulse(t: float) -> float:
    """∫₀ᵗ y dt for the unit step."""
    return DC * t - (DC - JUMP) * (1.0 - math.exp(-POLE * t)) / POLE


def test_t200_constants_match_the_notes() -> None:
    assert abs(DC - 0.9769) < 5e-5
    assert abs((DC - JUMP) - 0.3589) < 5e-5
    assert abs(1.0 / POLE - 12.93e-3) < 5e-6
    motor = DiscreteTransferFunction(T200_NUM, T200_DEN, 0.01)
    assert motor.dc_gain == pytest.approx(DC, abs=1e-12)
    # Notes: exact ZOH at dt = 10 ms gives a_d = 0.461441, b_d = 6.9635e-3 (for ẋ = -77.34 x + u).
    assert motor.phi[0, 0] == pytest.approx(0.461441, abs=1e-6)
    assert motor.gamma[0, 0] == pytest.approx(6.9635e-3, abs=1e-7)


@pytest.mark.parametrize("rate", RATES)
def test_step_response_is_the_continuous_one_at_every_rate(rate: int) -> None:
    dt = 1.0 / rate
    motor = DiscreteTransferFunction(T200_NUM, T200_DEN, dt)
    n = max(rate // 2, 5)  # half a second, at least five samples
    samples = np.array([motor.step(1.0) for _ in range(n)])
    assert samples[0] == pytest.approx(JUMP, abs=1e-12)  # y(0⁺): the direct feed-through
    np.testing.assert_allclose(samples, t200_step(np.arange(n) * dt), atol=1e-9, rtol=0)
    assert samples[-1] == pytest.approx(DC, abs=1e-9)
    assert motor.output_now() == samples[-1]


def test_time_constant_is_12_93_ms() -> None:
    """Sampled exactly at t = τ the output is 0.9769 - 0.3589 / e."""
    tau = 1.0 / POLE
    motor = DiscreteTransferFunction(T200_NUM, T200_DEN, tau)
    motor.step(1.0)
    assert motor.step(1.0) == pytest.approx(DC - (DC - JUMP) / math.e, abs=1e-12)


@pytest.mark.parametrize("rate", RATES)
def test_interval_means_deliver_the_exact_impulse(rate: int) -> None:
    dt = 1.0 / rate
    motor = DiscreteTransferFunction(T200_NUM, T200_DEN, dt)
    n = max(rate // 5, 3)
    means = np.array([motor.interval_mean_step(1.0) for _ in range(n)])
    assert float(np.sum(means) * dt) == pytest.approx(t200_impulse(n * dt), abs=1e-12)
    # Each interval on its own, against numerical quadrature of the analytic response.
    for k in (0, n - 1):
        exact = quad(lambda t: float(t200_step(t)), k * dt, (k + 1) * dt, epsabs=1e-14)[0] / dt
        assert means[k] == pytest.approx(exact, abs=1e-10)


def test_rate_does_not_change_the_continuous_behaviour() -> None:
    """A random piecewise-constant command held at 10 Hz, replayed at 1 kHz (each value held
    100 sub-steps): the outputs at the shared instants and the impulses agree."""
    rng = np.random.default_rng(4)
    commands = rng.uniform(-1.0, 1.0, 30)
    slow = DiscreteTransferFunction(T200_NUM, T200_DEN, 0.1)
    fast = DiscreteTransferFunction(T200_NUM, T200_DEN, 0.001)
    for u in commands:
        y_slow = slow.step(u)
        y_fast = fast.step(u)
        assert y_slow == pytest.approx(y_fast, abs=1e-9)
        for _ in range(99):
            fast.step(u)
    slow.reset()
    fast.reset()
    impulse_slow = sum(slow.interval_mean_step(u) * 0.1 for u in commands)
    impulse_fast = sum(fast.interval_mean_step(u) * 0.001 for u in np.repeat(commands, 100))
    assert impulse_slow == pytest.approx(impulse_fast, abs=1e-10)


def test_second_order_tf_matches_its_analytic_step_response() -> None:
    wn, zeta = 20.0, 0.3
    wd = wn * math.sqrt(1.0 - zeta**2)

    def y(t):
        t = np.asarray(t)
        return 1.0 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1.0 - zeta**2) * np.sin(wd * t))

    for rate in (200, 50, 10):
        dt = 1.0 / rate
        tf = DiscreteTransferFunction([wn**2], [1.0, 2 * zeta * wn, wn**2], dt)
        samples = np.array([tf.step(1.0) for _ in range(rate)])
        np.testing.assert_allclose(samples, y(np.arange(rate) * dt), atol=1e-9, rtol=0)
        tf.reset()
        means = [tf.interval_mean_step(1.0) for _ in range(3)]
        for k, mean in enumerate(means):
            exact = quad(lambda t: float(y(t)), k * dt, (k + 1) * dt, epsabs=1e-14)[0] / dt
            assert mean == pytest.approx(exact, abs=1e-10)


def test_singular_a_integrator_mean_is_exact() -> None:
    """1/s (A = 0, no inverse): the mean of the ramp over each interval is (k + ½) dt."""
    integrator = DiscreteTransferFunction([1.0], [1.0, 0.0], 0.1)
    means = [integrator.interval_mean_step(1.0) for _ in range(4)]
    np.testing.assert_allclose(means, [0.05, 0.15, 0.25, 0.35], atol=1e-14)
    assert math.isinf(integrator.dc_gain)
    with pytest.raises(ValueError, match="pole at 0"):
        integrator.reset(1.0)


def test_reset_to_a_trim_thrust_is_steady() -> None:
    motor = DiscreteTransferFunction(T200_NUM, T200_DEN, 0.1)
    motor.reset(20.0)
    assert motor.output_now() == pytest.approx(DC * 20.0, abs=1e-12)
    for _ in range(5):
        assert motor.step(20.0) == pytest.approx(DC * 20.0, abs=1e-12)
    motor.reset()
    assert motor.step(0.0) == 0.0


def test_static_gain_has_no_state() -> None:
    gain = DiscreteTransferFunction([2.5], [1.0], 0.1)
    assert gain.step(3.0) == pytest.approx(7.5)
    assert gain.interval_mean_step(-1.0) == pytest.approx(-2.5)


def test_motor_bank_matches_independent_channels() -> None:
    dt = 0.02
    nums = [T200_NUM, T200_NUM, (1.0,), (400.0,)]
    dens = [T200_DEN, (1.0, 50.0), (0.05, 1.0), (1.0, 28.0, 400.0)]
    bank = MotorBank(nums, dens, dt)
    singles = [DiscreteTransferFunction(n, d, dt) for n, d in zip(nums, dens, strict=True)]
    rng = np.random.default_rng(7)
    for _ in range(20):
        u = rng.uniform(-30.0, 30.0, 4)
        y = bank.interval_mean_step(u)
        expected = [s.interval_mean_step(float(ui)) for s, ui in zip(singles, u, strict=True)]
        np.testing.assert_allclose(y, expected, atol=1e-12)
        np.testing.assert_allclose(bank.output_now(), [s.output_now() for s in singles], atol=1e-12)


def test_identical_motor_bank_for_seven_thrusters() -> None:
    bank = MotorBank(T200_NUM, T200_DEN, 0.1, n=7)
    u = np.linspace(-28.4, 36.3, 7)
    np.testing.assert_allclose(bank.step(u), JUMP * u, atol=1e-12)
    np.testing.assert_allclose(bank.step(u), t200_step(0.1) * u, atol=1e-9)
    np.testing.assert_allclose(bank.dc_gain, DC, atol=1e-12)


def test_bad_models_and_commands_are_refused() -> None:
    with pytest.raises(ValueError, match="proper"):
        DiscreteTransferFunction([1.0, 0.0, 0.0], [1.0, 1.0], 0.1)
    with pytest.raises(ValueError, match="denominator"):
        DiscreteTransferFunction([1.0], [0.0], 0.1)
    with pytest.raises(ValueError, match="sample time"):
        DiscreteTransferFunction(T200_NUM, T200_DEN, 0.0)
    with pytest.raises(ValueError, match="channel count"):
        MotorBank(T200_NUM, T200_DEN, 0.1)
    with pytest.raises(ValueError, match="per-channel"):
        MotorBank([T200_NUM, T200_NUM], [T200_DEN, T200_DEN], 0.1, n=3)
    bank = MotorBank(T200_NUM, T200_DEN, 0.1, n=2)
    with pytest.raises(ValueError, match="finite"):
        bank.step([1.0, math.nan])


def test_canonical_form_is_scipys_to_the_bit():
    """motor_model.tf2ss (written out to keep scipy.signal out of the node's start-up) equals scipy's."""
    from scipy.signal import tf2ss as scipy_tf2ss

    from auv_common.vehicle import load_vehicle, vehicle_file
    from auv_control.motor_model import tf2ss

    cases = [(T200_NUM, T200_DEN), ((1.0,), (1.0, 2.0, 3.0)), ((2.0, 0.5, 1.0), (4.0, 1.0, 2.0, 0.25)),
             ((1e-15, 3.0, 1.0), (2.0, 5.0, 1.0)), ((0.0, 0.0, 7.0), (3.0, 1.0, 1.0))]
    for name in ("ibubble", "jhurov"):
        cases += [(t.motor_num, t.motor_den) for t in load_vehicle(vehicle_file(name)).thrusters]
    rng = np.random.default_rng(7)
    for order in (1, 2, 3, 4):
        for _ in range(25):
            den = rng.uniform(-5.0, 5.0, order + 1)
            den[0] = rng.uniform(0.1, 10.0)
            cases.append((rng.uniform(-5.0, 5.0, rng.integers(1, order + 2)), den))
    for num, den in cases:
        ours, theirs = tf2ss(num, den), scipy_tf2ss(num, den)
        for a, b in zip(ours, theirs, strict=True):
            assert a.shape == b.shape and a.tobytes() == b.tobytes(), (num, den)
