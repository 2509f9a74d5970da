"""The inertial filter on the default survey with the simulator's IMU biases on, offline (nav_harness).

Truth: a kinematic vehicle flying the shipped default survey (LOS guidance on the true state);
sensors: iBubble's, plus turn-on biases (0.002 rad/s, 0.01 m/s² std) and bias walks. Figures
come from physics: USBL alone would give 0.15 · √2 = 0.21 m horizontal; the DVL (3 mm/s) carries
the position between fixes, so the fused estimate must be well under that.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_harness import BIASED_SENSORS, fly, survey_commands, vehicle_with
from scipy.stats import chi2

from auv_estimation.ekf_config import ekf_config_from_params
from auv_estimation.ins_ekf import InsEkf

pytestmark = pytest.mark.validation

SEEDS = range(20)
NEES_DOF = 9  # position, velocity, attitude


@pytest.fixture(scope="module")
def survey():
    return fly(survey_commands(), 200.0, seed=1)


def test_default_survey_with_imu_biases_meets_the_accuracy_targets(survey):
    horizontal, depth = survey.rms(10.0)  # after the dive's first fixes
    print(f"\nsurvey, biases on: horizontal RMS {horizontal:.4f} m, depth RMS {depth:.4f} m")
    assert horizontal <= 0.10
    assert depth <= 0.02
    assert sum(survey.filter.rejections.values()) <= 2


def test_estimated_imu_biases_converge_to_the_true_ones(survey):
    P = survey.filter.covariance()
    for name, est, true, block in (("gyro", survey.gyro_bias, survey.true_gyro_bias, slice(9, 12)),
                                   ("accel", survey.accel_bias, survey.true_accel_bias, slice(12, 15))):
        start, end = np.linalg.norm(est[0] - true[0]), np.linalg.norm(est[-1] - true[-1])
        sigma = np.sqrt(np.diag(P[block, block]))
        print(f"{name} bias: true {true[-1]}, estimated {est[-1]}, error {end:.2e} (start {start:.2e}), "
              f"sigma {sigma}")
        assert end <= 0.25 * np.linalg.norm(true[-1])  # the bias (turn-on + 200 s of walk) is learnt ...
        assert np.all(np.abs(est[-1] - true[-1]) <= 3.0 * sigma)  # ... and the filter knows how well


def _average_nees(params: dict, duration: float) -> np.ndarray:
    runs = [fly(survey_commands(), duration, seed=s, params=params) for s in SEEDS]
    settled = runs[0].t >= 20.0
    return np.mean([r.nees[settled] for r in runs], axis=0)  # over seeds, per step


def _band() -> tuple[float, float]:
    n = len(SEEDS)
    return chi2.ppf(0.025, n * NEES_DOF) / n, chi2.ppf(0.975, n * NEES_DOF) / n


def test_nees_over_20_seeds_lies_in_the_95_percent_chi2_band():
    nees = _average_nees({}, 120.0)
    lo, hi = _band()
    inside = float(np.mean((nees >= lo) & (nees <= hi)))
    print(f"\nNEES (9 dof) averaged over {len(SEEDS)} seeds: {nees.mean():.2f} in [{lo:.2f}, {hi:.2f}]; "
          f"{inside:.0%} of the steps inside")
    assert lo <= nees.mean() <= hi
    assert inside >= 0.5


def test_an_over_confident_filter_fails_the_nees_test():
    """Biases declared known (tiny initial sigma, no walk) while the IMU has them: errors far beyond P."""
    confident = {"initial_gyro_bias_sigma": 1e-5, "gyro_bias_walk": 1e-7, "initial_accel_bias_sigma": 1e-4,
                 "accel_bias_walk": 1e-6}
    nees = _average_nees(confident, 60.0)
    lo, hi = _band()
    print(f"\nover-confident NEES: {nees.mean():.1f} (band [{lo:.2f}, {hi:.2f}])")
    assert nees.mean() > hi


def test_f10_fused_position_sigma_of_ins_0_1_and_fls_0_2_is_0_0894():
    """Roy et al. 2013 §3: σ3² = σ1² σ2² / (σ1² + σ2²) = 0.008 for σ1 = 0.1 (INS), σ2 = 0.2 (FLS)."""
    ekf = InsEkf(ekf_config_from_params({}, vehicle_with(BIASED_SENSORS)))
    ekf.set_pose(0.0, np.array([3.0, 4.0, 2.0]), np.array([1.0, 0.0, 0.0, 0.0]), np.diag([0.01] * 3 + [1e-4] * 3))
    from auv_common.samples import UsblSample

    ekf.fuse(UsblSample(0.0, np.array([3.1, 3.9, 2.0]), np.full(3, 0.04)))
    sigma = math.sqrt(ekf.covariance()[0, 0])
    assert sigma == pytest.approx(0.0894, abs=1e-4)
    assert ekf.nav_state().position_ned[0] == pytest.approx(3.0 + 0.2 * 0.1)  # weights 0.8 / 0.2
