"""The inertial filter's current states on the default survey in a wandering current, offline (nav_harness).

Truth: the kinematic vehicle of nav_harness flies the shipped default survey through the water while
the ibubble_current scenario's Gauss–Markov current (mean 0.15 m/s toward the east, speed std 0.03 m/s,
direction std 15°) carries it; a fresh realisation per seed. Sensors: iBubble's with IMU biases, plus the
vehicle file's water track (5 Hz, 0.01 m/s, 2 % dropout). Method as test_ins_accuracy: the NEES averaged
over 20 seeds must lie in the two-sided 95 % χ² band of 20 × dof, now with the current in the state.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_harness import BIASED_SENSORS, fly, survey_commands
from scipy.stats import chi2

from auv_common.vehicle import load_vehicle, vehicle_file
from auv_dynamics.scenario import load_scenario, scenario_file

pytestmark = pytest.mark.validation

SEEDS = range(20)
FULL_DOF = 11  # position, velocity, attitude, current N/E
CURRENT_DOF = 2
WATER_SENSORS = {**BIASED_SENSORS, "dvl_water": dict(load_vehicle(vehicle_file("ibubble")).sensors["dvl_water"])}


def _current(seed: int):
    model = load_scenario(scenario_file("ibubble_current")).environment.make_current(seed)
    return lambda t: np.asarray(model.velocity(t), dtype=float)


def _runs(params: dict, duration: float) -> list:
    return [fly(survey_commands(), duration, seed=s, sensors=WATER_SENSORS, params=params, current=_current(s))
            for s in SEEDS]


def _band(dof: int) -> tuple[float, float]:
    n = len(SEEDS)
    return chi2.ppf(0.025, n * dof) / n, chi2.ppf(0.975, n * dof) / n


@pytest.fixture(scope="module")
def runs():
    return _runs({}, 120.0)


def test_nees_with_the_current_states_lies_in_the_95_percent_chi2_band(runs):
    settled = runs[0].t >= 20.0
    for name, dof, field in (("full", FULL_DOF, "nees_full"), ("current", CURRENT_DOF, "nees_current")):
        nees = np.mean([getattr(r, field)[settled] for r in runs], axis=0)
        lo, hi = _band(dof)
        inside = float(np.mean((nees >= lo) & (nees <= hi)))
        print(f"\nNEES {name} ({dof} dof) over {len(SEEDS)} seeds: {nees.mean():.2f} in [{lo:.2f}, {hi:.2f}]; "
              f"{inside:.0%} of the steps inside")
        assert lo <= nees.mean() <= hi
        assert inside >= 0.5


def test_the_current_converges_within_ten_seconds_to_5_cm_s(runs):
    worst_time, worst_after = 0.0, 0.0
    for r in runs:
        error = r.current_error
        above = np.nonzero(~(error <= 0.05))[0]  # nan (before initialisation) counts as not converged
        t_conv = r.t[above[-1] + 1] if len(above) else r.t[0]
        worst_time = max(worst_time, float(t_conv))
        worst_after = max(worst_after, float(np.nanmax(error[r.t >= t_conv])))
    rms = math.sqrt(np.nanmean(np.concatenate([r.current_error[r.t >= 20.0] for r in runs]) ** 2))
    print(f"\ncurrent over {len(SEEDS)} seeds: within 0.05 m/s from {worst_time:.1f} s at the latest, worst "
          f"error after {worst_after:.4f} m/s, RMS after 20 s {rms:.4f} m/s")
    assert worst_time <= 10.0
    assert worst_after <= 0.05


def test_a_filter_sure_of_a_still_current_fails_the_nees_test():
    """Current declared known and constant (tiny sigma and walk) while it wanders: errors far beyond P."""
    confident = {"initial_current_sigma": 1e-3, "current_walk": 1e-6}
    runs = _runs(confident, 60.0)
    settled = runs[0].t >= 20.0
    nees = np.mean([r.nees_current[settled] for r in runs], axis=0)
    lo, hi = _band(CURRENT_DOF)
    print(f"\nover-confident current NEES: {nees.mean():.1f} (band [{lo:.2f}, {hi:.2f}])")
    assert nees.mean() > hi
