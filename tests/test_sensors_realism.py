"""Sensor realism: IMU bias walk, DVL bottom lock, delayed and lost acoustic fixes, and stream independence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.config import ConfigError
from auv_common.nav_types import NavState
from auv_common.samples import DvlSample, ImuSample, UsblSample
from auv_dynamics.sensors import SensorSuite, specific_force

pytestmark = pytest.mark.unit

RHO, G, DT = 1025.0, 9.81, 0.01
IMU = {"rate": 10.0, "orientation_noise": 0.0, "gyro_noise": 0.0, "accel_noise": 0.0}
AT_REST = NavState(position_ned=np.array([0.0, 0.0, 5.0]))


def run(config: dict, n: int, seed: int = 1, state: NavState = AT_REST, seabed: float | None = None,
        states=None, step_dt: float = DT) -> list:
    suite = SensorSuite(config, seed, RHO, G, seabed_depth=seabed)
    out = []
    for k in range(n):
        s = states(k) if states is not None else state
        out.extend(suite.sample(k, step_dt, s, np.zeros(3)))
    return out


def imu_biases(config: dict, seed: int, n: int) -> np.ndarray:
    """(n, 6) measured gyro and accel bias of an IMU firing every step (step = 1/rate): noise-free, at
    rest and level, so reading - truth = bias."""
    f0 = specific_force(AT_REST, np.zeros(3), G)
    samples = run({"imu": config}, n, seed, step_dt=1.0 / config["rate"])
    assert len(samples) == n
    return np.array([np.concatenate([s.angular_velocity, s.linear_acceleration - f0]) for s in samples])


def test_bias_random_walk_grows_as_sigma_root_t() -> None:
    """Pure random walk from 0: std over 300 seeds x 3 axes at t = 5, 10, 20 s is σ_w √t (within 10 %)."""
    cfg = {**IMU, "gyro_bias_walk": 0.002, "accel_bias_walk": 0.01}
    runs = np.array([imu_biases(cfg, seed, 201) for seed in range(300)])  # (seed, sample at 10 Hz, 6)
    for t in (5.0, 10.0, 20.0):
        k = round(t * 10.0)
        gyro = runs[:, k, :3].ravel()
        accel = runs[:, k, 3:].ravel()
        assert gyro.std() == pytest.approx(0.002 * math.sqrt(t), rel=0.10)
        assert accel.std() == pytest.approx(0.01 * math.sqrt(t), rel=0.10)
    assert np.all(runs[:, 0, :] == 0.0)  # no turn-on bias configured: the walk starts at 0


def test_walk_does_not_depend_on_the_imu_rate() -> None:
    """Increments use the true time between samples: 50 Hz and 5 Hz give the same σ_w √t spread."""
    for rate in (50.0, 5.0):
        cfg = {**IMU, "rate": rate, "gyro_bias_walk": 0.004}
        final = np.array([imu_biases(cfg, seed, round(10.0 * rate) + 1)[-1, :3] for seed in range(150)])  # t = 10 s
        assert final.std() == pytest.approx(0.004 * math.sqrt(10.0), rel=0.12), rate


def test_gauss_markov_bias_settles_at_sigma_root_half_tau() -> None:
    cfg = {**IMU, "gyro_bias_walk": 0.01, "gyro_bias_time_constant": 2.0}
    b = imu_biases(cfg, 3, 30_000)[:, :3]  # 3000 s at 10 Hz, 1500 time constants
    assert b[100:].std() == pytest.approx(0.01 * math.sqrt(1.0), rel=0.05)
    assert abs(b[100:].mean()) < 4.0 * 0.01 / math.sqrt(1500 / 2 * 3)


def test_turn_on_bias_is_a_constant_drawn_once() -> None:
    cfg = {**IMU, "gyro_turn_on_bias": 0.01, "accel_turn_on_bias": 0.2}
    first = np.array([imu_biases(cfg, seed, 3) for seed in range(400)])  # (seed, 3 samples, 6)
    np.testing.assert_array_equal(first[:, 0, :], first[:, -1, :])  # no walk: the bias never moves
    assert first[:, 0, :3].std() == pytest.approx(0.01, rel=0.1)
    assert first[:, 0, 3:].std() == pytest.approx(0.2, rel=0.1)


def test_bias_has_its_own_stream() -> None:
    """The white noise and the attitude of a biased IMU are the unbiased IMU's, to rounding; imu_bias() is the truth."""
    base = {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02}
    biased = {**base, "gyro_bias_walk": 0.001, "accel_bias_walk": 0.01, "gyro_turn_on_bias": 0.003}
    plain = [s for s in run({"imu": base}, 500) if isinstance(s, ImuSample)]
    suite = SensorSuite({"imu": biased}, 1, RHO, G)
    for k, reference in zip(range(0, 500, 2), plain, strict=False):
        (sample,) = suite.sample(k, DT, AT_REST, np.zeros(3))
        gyro_bias, accel_bias = suite.imu_bias()
        np.testing.assert_array_equal(sample.quaternion, reference.quaternion)
        np.testing.assert_allclose(sample.angular_velocity - gyro_bias, reference.angular_velocity, atol=1e-15)
        np.testing.assert_allclose(sample.linear_acceleration - accel_bias, reference.linear_acceleration,
                                   atol=1e-14)
    assert np.linalg.norm(suite.imu_bias()[0]) > 0.0


DVL = {"rate": 5.0, "noise": 0.003, "min_altitude": 0.5, "max_altitude": 20.0}


@pytest.mark.parametrize(("depth", "lock"), [(5.0, False), (9.9, False), (10.1, True), (29.4, True), (29.6, False)])
def test_dvl_bottom_lock_follows_the_altitude(depth: float, lock: bool) -> None:
    """Seabed at 30 m, lock for altitudes 0.5-20 m: depths 10-29.5 m."""
    state = NavState(position_ned=np.array([0.0, 0.0, depth]), velocity_body=np.array([0.3, 0, 0, 0, 0, 0]))
    samples = run({"dvl": DVL}, 500, state=state, seabed=30.0)
    assert len(samples) == 25 and all(isinstance(s, DvlSample) for s in samples)  # the schedule never changes
    assert all(s.bottom_lock is lock for s in samples)
    velocities = np.array([s.velocity for s in samples])
    if lock:
        assert np.all(np.isfinite(velocities)) and np.all(np.abs(velocities[:, 0] - 0.3) < 5 * 0.003)
    else:
        assert np.all(np.isnan(velocities))  # no usable number can leak out of a lost ping


def test_dvl_without_seabed_always_locks_and_noise_ignores_lock_history() -> None:
    assert all(s.bottom_lock for s in run({"dvl": DVL}, 500, state=NavState(position_ned=np.array([0, 0, 500.0]))))
    deep = NavState(position_ned=np.array([0.0, 0.0, 20.0]))
    shallow = NavState(position_ned=np.array([0.0, 0.0, 1.0]))  # altitude 29 m: lost
    always = run({"dvl": DVL}, 1000, state=deep, seabed=30.0)
    regained = run({"dvl": DVL}, 1000, seabed=30.0, states=lambda k: shallow if k < 500 else deep)
    assert [s.bottom_lock for s in regained] == [False] * 25 + [True] * 25
    np.testing.assert_array_equal([s.velocity for s in regained[25:]], [s.velocity for s in always[25:]])


USBL = {"rate": 1.0, "noise": 0.15}


@pytest.mark.parametrize(("delay", "steps"), [(2.5, 250), (0.333, 34), (0.0, 0)])
def test_usbl_fix_is_delivered_late_with_its_ping_stamp(delay: float, steps: int) -> None:
    """Ping at t_k = k s; delivered on step 100 k + ceil(delay / dt), stamped t_k; position of the ping time."""
    suite = SensorSuite({"usbl": {**USBL, "noise": 0.0, "delay": delay}}, 1, RHO, G)
    delivered = []
    for n in range(1001):
        truth = NavState(position_ned=np.array([0.1 * n, 0.0, 2.0]))  # moves 10 m/s so a late fix is visible
        for s in suite.sample(n, DT, truth, np.zeros(3)):
            delivered.append((n, s))
    assert all(isinstance(s, UsblSample) for _, s in delivered)
    pings = [round(s.t / DT) for _, s in delivered]
    assert pings == list(range(0, 1001 - steps, 100))  # one per second, the late ones still in flight
    for n, s in delivered:
        ping = round(s.t / DT)
        assert n == ping + steps
        assert s.t == pytest.approx(ping * DT, abs=1e-12)
        np.testing.assert_allclose(s.position_ned, [0.1 * ping, 0.0, 2.0], atol=1e-12)


def test_usbl_dropout_fraction_is_binomial_and_survivors_keep_their_noise() -> None:
    p, n = 0.3, 5000
    cfg = {"usbl": {**USBL, "rate": 100.0, "dropout": p}}
    suite = SensorSuite(cfg, 4, RHO, G)
    kept = []
    for k in range(n):
        kept.extend(suite.sample(k, DT, AT_REST, np.zeros(3)))
    fraction = 1.0 - len(kept) / n
    assert abs(fraction - p) < 4.0 * math.sqrt(p * (1.0 - p) / n)  # ±0.026
    assert suite.dropouts == {"usbl": n - len(kept)}
    full = {round(s.t / DT): s for s in run({"usbl": {**USBL, "rate": 100.0}}, n, seed=4)}
    for s in kept:  # the noise of ping k is the same with or without dropouts
        np.testing.assert_array_equal(s.position_ned, full[round(s.t / DT)].position_ned)


def test_acoustic_realism_does_not_touch_the_imu_stream() -> None:
    imu = {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02}
    plain = [s for s in run({"imu": imu, "usbl": USBL}, 800, seed=7) if isinstance(s, ImuSample)]
    lossy = [s for s in run({"imu": imu, "usbl": {**USBL, "dropout": 0.5, "delay": 1.7}}, 800, seed=7)
             if isinstance(s, ImuSample)]
    assert len(plain) == len(lossy) == 400
    for a, b in zip(plain, lossy, strict=True):
        for name in ("quaternion", "angular_velocity", "linear_acceleration"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_defaults_change_nothing_and_bad_values_name_the_field() -> None:
    """A file without the new keys gives bit-identical samples to one with their neutral values."""
    plain = {"imu": {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02},
             "dvl": {"rate": 5.0, "noise": 0.003}, "usbl": USBL}
    neutral = {"imu": {**plain["imu"], "gyro_bias_walk": 0.0, "accel_turn_on_bias": 0.0},
               "dvl": {**plain["dvl"], "min_altitude": 0.0}, "usbl": {**USBL, "delay": 0.0, "dropout": 0.0}}
    a, b = run(plain, 300), run(neutral, 300)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        for name in x.__slots__:
            np.testing.assert_array_equal(getattr(x, name), getattr(y, name))
    for config, field in (
        ({"usbl": {**USBL, "dropout": 1.5}}, "sensors.usbl.dropout"),
        ({"usbl": {**USBL, "delay": -0.1}}, "sensors.usbl.delay"),
        ({"imu": {**IMU, "gyro_bias_walk": -1.0}}, "sensors.imu.gyro_bias_walk"),
        ({"imu": {**IMU, "accel_bias_time_constant": 0.0}}, "sensors.imu.accel_bias_time_constant"),
        ({"dvl": {**DVL, "max_altitude": 0.0}}, "sensors.dvl.max_altitude"),
        ({"dvl": {**DVL, "min_altitude": 25.0}}, "sensors.dvl.min_altitude"),
        ({"dvl": {**DVL, "bottom_lock": True}}, "sensors.dvl.bottom_lock"),
    ):
        with pytest.raises(ConfigError) as err:
            SensorSuite(config, 0, RHO, G)
        assert err.value.field == field
    with pytest.raises(ValueError, match="seabed"):
        SensorSuite({"dvl": DVL}, 0, RHO, G, seabed_depth=-3.0)
