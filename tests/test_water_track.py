"""The DVL water-track sensor model, the EKF's current states and the current feed-forward of ILOS/ALOS.

Expectations from kinematics: the water track measures the head's velocity through the water,
Cᵀ (ν₁ − Rᵀ v_c + ω × r); bottom track minus water track is the current; a beam current c⊥ at water
speed U needs a crab angle asin(c⊥/U), which plain LOS leaves as a cross-track offset Δ·tan(asin(c⊥/U)).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from auv_common.config import ConfigError
from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler, rotation_matrix
from auv_common.samples import DvlSample, ImuSample, UsblSample, WaterTrackSample
from auv_dynamics.sensors import SensorSuite
from auv_estimation.ekf_config import EkfConfig, ekf_config_from_params
from auv_estimation.ins_ekf import InsEkf
from auv_guidance.heading_laws import GuidanceConfig, HeadingLaw, crab_angle, steady_los_offset

pytestmark = pytest.mark.unit

RHO, G = 1025.0, 9.81
DT = 0.01
BASE = {"imu": {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02},
        "dvl": {"rate": 5.0, "noise": 0.003, "lever_arm": [0.2, 0.05, 0.1], "mounting_rpy": [0.0, 0.0, 45.0]}}
WATER = {"rate": 5.0, "noise": 0.01, "min_altitude": 2.0, "dropout": 0.0}


def _state(yaw: float = 0.3, depth: float = 5.0) -> NavState:
    return NavState(np.array([1.0, 2.0, depth]), quaternion_from_euler(0.05, -0.02, yaw),
                    np.array([0.6, 0.1, 0.02, 0.01, -0.02, 0.05]))


def _samples(sensors: dict, seed: int = 3, steps: int = 300, current=(0.2, -0.1, 0.0), seabed=None,
             state: NavState | None = None) -> list:
    suite = SensorSuite(sensors, seed, RHO, G, seabed_depth=seabed)
    out = []
    for n in range(steps):
        out += suite.sample(n, DT, state or _state(), np.zeros(3), np.array(current))
    return out


def test_noise_free_water_track_is_the_velocity_through_the_water_in_the_dvl_axes():
    sensors = {**BASE, "dvl_water": {**WATER, "noise": 0.0}}
    state, c = _state(), np.array([0.2, -0.1, 0.0])
    got = [s for s in _samples(sensors, state=state, current=c) if isinstance(s, WaterTrackSample)]
    R = rotation_matrix(state.quaternion)
    nu = state.velocity_body
    r = np.array(BASE["dvl"]["lever_arm"])
    a = math.radians(45.0)
    C = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])
    expected = C.T @ (nu[:3] - R.T @ c + np.cross(nu[3:], r))
    assert len(got) == 15  # 3 s at 5 Hz from t = 0
    assert np.allclose(got[0].velocity, expected, atol=1e-12)
    bottom = next(s for s in _samples(sensors, state=state, current=c) if isinstance(s, DvlSample))
    # bottom track minus water track, rotated back to NED, is the current
    assert np.allclose(R @ C @ (bottom.velocity - got[0].velocity), c, atol=3 * 0.003 * math.sqrt(3))


def test_enabling_the_water_track_leaves_every_other_sample_bit_identical():
    with_water = _samples({**BASE, "dvl_water": WATER})
    without = _samples(BASE)
    others = [s for s in with_water if not isinstance(s, WaterTrackSample)]
    assert len(others) == len(without) and len(with_water) > len(without)
    for a, b in zip(others, without, strict=True):
        assert type(a) is type(b) and a.t == b.t
        for name in ("velocity", "quaternion", "angular_velocity", "linear_acceleration"):
            if hasattr(a, name):
                assert np.array_equal(getattr(a, name), getattr(b, name))


def test_water_track_noise_has_its_configured_spread():
    sensors = {**BASE, "dvl_water": {**WATER, "rate": 100.0}}
    state = _state()
    clean = [s.velocity for s in _samples({**BASE, "dvl_water": {**WATER, "rate": 100.0, "noise": 0.0}},
                                          state=state, steps=2000) if isinstance(s, WaterTrackSample)]
    noisy = [s.velocity for s in _samples(sensors, state=state, steps=2000) if isinstance(s, WaterTrackSample)]
    std = float(np.std(np.array(noisy) - np.array(clean)))
    # 6000 draws: the sample std of N(0, 0.01²) lies within ±3 % of 0.01 with > 99.9 % probability
    assert abs(std - 0.01) <= 0.0003
    assert all(np.allclose(s.var, 1e-4) for s in _samples(sensors, steps=10) if isinstance(s, WaterTrackSample))


def test_water_track_needs_water_under_the_head_and_loses_its_dropout_share():
    near_bottom = [s for s in _samples({**BASE, "dvl_water": WATER}, seabed=6.0) if isinstance(s, WaterTrackSample)]
    assert near_bottom and all(not s.valid and np.all(np.isnan(s.velocity)) for s in near_bottom)  # 1 m altitude
    clear = [s for s in _samples({**BASE, "dvl_water": WATER}, seabed=20.0) if isinstance(s, WaterTrackSample)]
    assert clear and all(s.valid for s in clear)
    suite = SensorSuite({**BASE, "dvl_water": {**WATER, "rate": 100.0, "dropout": 0.2}}, 5, RHO, G)
    kept = sum(isinstance(s, WaterTrackSample) for n in range(5000)
               for s in suite.sample(n, DT, _state(), np.zeros(3)))
    # binomial(5000, 0.8): mean 4000, std 28.3; ±5 std
    assert abs(kept - 4000) <= 142 and suite.dropouts["dvl_water"] == 5000 - kept


def test_water_track_section_is_checked_field_by_field():
    with pytest.raises(ConfigError, match="dvl_water.*lever_arm"):
        SensorSuite({**BASE, "dvl_water": {**WATER, "lever_arm": [0.0, 0.0, 0.0]}}, 1, RHO, G)
    with pytest.raises(ConfigError, match="min_altitude"):
        SensorSuite({**BASE, "dvl_water": {**WATER, "min_altitude": 5.0, "max_altitude": 4.0}}, 1, RHO, G)


# ----------------------------------------------------------------- EKF


def _filter(current_states: bool = True, **ins) -> InsEkf:
    config = ekf_config_from_params(ins)
    return InsEkf(EkfConfig(ins=config.ins, current_states=current_states))


def _static_run(ekf: InsEkf, c: np.ndarray, seconds: float = 10.0, yaw: float = 0.4, seed: int = 0) -> None:
    """A level vehicle drifting with the current at 0.5 m/s through the water; exact IMU, noisy DVL."""
    rng = np.random.default_rng(seed)
    q = quaternion_from_euler(0.0, 0.0, yaw)
    R = rotation_matrix(q)
    through_water = np.array([0.5, 0.0, 0.0])
    over_ground = through_water + R.T @ c
    for k in range(int(seconds * 10) + 1):
        t = 0.1 * k
        samples = [ImuSample(t, q, np.zeros(3), np.array([0.0, 0.0, -G]), 1e-6, 1e-8, 1e-6)]
        if k % 2 == 0:
            samples.append(DvlSample(t, over_ground + 0.003 * rng.standard_normal(3), 0.003**2))
            samples.append(WaterTrackSample(t, through_water + 0.01 * rng.standard_normal(3), 0.01**2))
        if k % 10 == 0:
            samples.append(UsblSample(t, R @ over_ground * t + 0.1 * rng.standard_normal(3), np.full(3, 0.01)))
        ekf.process(samples)


def test_the_current_states_learn_a_constant_current_from_the_two_tracks():
    ekf = _filter()
    c = np.array([0.3, -0.2, 0.0])
    _static_run(ekf, c)
    est, P = ekf.current_ned(), ekf.current_covariance_ned()
    sigma = np.sqrt(np.diag(P))
    print(f"\ncurrent {est[:2]} (true {c[:2]}), sigma {sigma}")
    # 51 ping pairs of σ ≈ 0.0104 m/s each: about 0.0015 m/s, plus 10 s of a 0.005 m/s/√s walk
    assert np.all(sigma <= 0.01)
    assert np.all(np.abs(est[:2] - c[:2]) <= 4.0 * sigma)
    assert ekf.counters["water_track"].accepted == 51 and ekf.counters["water_track"].rejected == 0
    assert ekf.nav_state().current_ned is not None and ekf.covariance().shape == (17, 17)


def test_water_track_jacobian_matches_finite_differences():
    ekf = _filter()
    _static_run(ekf, np.array([0.3, -0.2, 0.0]), seconds=2.0)

    def predicted(filter_: InsEkf) -> np.ndarray:
        x = filter_._x
        R = rotation_matrix(np.array(x[6:10]))
        rel = R.T @ np.array([x[3] - x[16], x[4] - x[17], x[5]])
        return filter_._dvl_ct @ (rel + np.cross(filter_._omega(), filter_._dvl_r))

    base = predicted(ekf)
    H = np.zeros((3, ekf.n_err))
    for i in range(ekf.n_err):
        f = copy.deepcopy(ekf)
        dx = [0.0] * ekf.n_err
        dx[i] = 1e-6
        f._inject(dx)
        H[:, i] = (predicted(f) - base) / 1e-6
    # the filter's own H, recovered from the P Hᵀ its water-track update hands the correction
    seen = {}
    original = ekf._correct

    def spy(name, PHt, *args, **kwargs):  # noqa: ANN001, ANN202 - the filter's own arguments
        seen.setdefault(name, (ekf._P.copy(), PHt.copy()))
        return original(name, PHt, *args, **kwargs)

    ekf._correct = spy
    t = ekf.time
    ekf.fuse(WaterTrackSample(t, base, 1e-4))
    P, PHt = seen["water_track"]
    H_filter = np.linalg.solve(P, PHt).T
    assert np.allclose(H, H_filter, atol=1e-5)


def test_without_current_states_the_water_track_changes_nothing():
    plain, fed = _filter(current_states=False), _filter(current_states=False)
    _static_run(plain, np.array([0.3, -0.2, 0.0]))
    rng = np.random.default_rng(0)
    q = quaternion_from_euler(0.0, 0.0, 0.4)
    R = rotation_matrix(q)
    over_ground = np.array([0.5, 0.0, 0.0]) + R.T @ np.array([0.3, -0.2, 0.0])
    for k in range(101):  # the same samples as _static_run, plus water track ones
        t = 0.1 * k
        samples = [ImuSample(t, q, np.zeros(3), np.array([0.0, 0.0, -G]), 1e-6, 1e-8, 1e-6)]
        if k % 2 == 0:
            samples.append(DvlSample(t, over_ground + 0.003 * rng.standard_normal(3), 0.003**2))
            samples.append(WaterTrackSample(t, np.array([0.5, 0.0, 0.0]) + 0.01 * rng.standard_normal(3), 1e-4))
        if k % 10 == 0:
            samples.append(UsblSample(t, R @ over_ground * t + 0.1 * rng.standard_normal(3), np.full(3, 0.01)))
        fed.process(samples)
    assert plain.covariance().shape == (15, 15) and plain.current_ned() is None
    assert np.array_equal(plain.nominal(), fed.nominal()) and np.array_equal(plain.covariance(), fed.covariance())
    assert fed.counters["water_track"].ignored == 51
    assert "water_track_ignored" not in fed.statistics()  # its diagnostics keys are those of a filter without it


def test_gauss_markov_current_states_decay_towards_still_water_between_pings():
    ekf = _filter(current_time_constant=100.0)
    _static_run(ekf, np.array([0.3, 0.0, 0.0]), seconds=5.0)
    c0 = ekf.current_ned()[0]
    ekf.predict_to(ekf.time + 50.0)
    assert ekf.current_ned()[0] == pytest.approx(c0 * math.exp(-0.5), rel=1e-9)


# ----------------------------------------------------------------- guidance


def test_crab_angle_cancels_the_beam_current():
    # leg north (χ = 0), current 0.2 m/s toward the east (right of the course), 0.5 m/s through the water
    beta = crab_angle(0.0, np.array([0.0, 0.2, 0.0]), 0.5, math.radians(45.0))
    assert beta == pytest.approx(math.asin(0.4))
    heading = -beta  # steer left into it: the cross component of U(cos ψ, sin ψ) + c vanishes
    assert 0.5 * math.sin(heading) + 0.2 == pytest.approx(0.0, abs=1e-12)
    assert crab_angle(0.0, np.array([0.3, 0.0, 0.0]), 0.5, 1.0) == 0.0  # along the leg: no crab
    assert crab_angle(0.0, np.array([0.0, 0.2, 0.0]), 0.0, 1.0) == 0.0  # not moving through the water


@pytest.mark.parametrize("law", ["ilos", "alos"])
def test_feed_forward_removes_the_steady_offset_plain_los_keeps(law):
    """A kinematic vehicle that holds ψ_d, flying north at 0.5 m/s in a 0.2 m/s east current, Δ = 5 m."""
    c, speed, delta, dt = np.array([0.0, 0.2, 0.0]), 0.5, 5.0, 0.1

    def fly(config: GuidanceConfig, with_estimate: bool) -> float:
        law_ = HeadingLaw(config)
        e = 0.0
        for _ in range(3000):
            crab = crab_angle(0.0, c, speed, config.max_compensation) if with_estimate else None
            psi = law_.heading(0.0, e, delta, dt, crab)
            e += dt * (speed * math.sin(psi) + c[1])  # east = right of a north leg
        return e

    plain = fly(GuidanceConfig(law="los"), with_estimate=True)  # plain LOS ignores the estimate
    assert plain == pytest.approx(steady_los_offset(delta, 0.2, speed), rel=1e-3)
    no_integrator = GuidanceConfig(law=law, integral_gain=0.0, adaptation_gain=0.0)
    assert abs(fly(no_integrator, with_estimate=True)) <= 1e-6  # the feed-forward alone holds the track
    assert fly(no_integrator, with_estimate=False) == pytest.approx(plain, rel=1e-3)


def test_the_constant_velocity_filter_passes_over_water_track_samples():
    from auv_estimation.ekf_config import estimates_current
    from auv_estimation.filters import make_filter

    sensors = {**BASE, "dvl_water": WATER}
    ekf = make_filter(EkfConfig(process_model="constant_velocity"))
    samples = _samples(sensors, steps=50)
    assert any(isinstance(s, WaterTrackSample) for s in samples)
    ekf.process(samples)  # no current states: the water track is refused, never an error
    assert estimates_current({}, sensors) and not estimates_current({"process_model": "constant_velocity"}, sensors)
    assert not estimates_current({"estimate_current": False}, sensors) and not estimates_current({}, BASE)
