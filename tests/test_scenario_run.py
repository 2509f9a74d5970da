"""The scenario pieces compose the way the simulator will call them, one physics step at a time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.nav_types import NavState
from auv_common.samples import DvlSample, UsblSample
from auv_dynamics.fossen import QUAT, FossenModel
from auv_dynamics.integrator import step_vehicle
from auv_dynamics.plant_variation import ParameterVariation
from auv_dynamics.scenario import load_scenario
from auv_dynamics.sensors import SensorSuite

DT = 0.01


def fly(name: str, seconds: float, variation: ParameterVariation | None = None):
    """Zero thrust; per step: plant model at t, current at t, τ_env at the step midpoint, then sensors."""
    s = load_scenario(name)
    vehicle = s.vehicle_params()
    base = FossenModel(s.plant(vehicle))
    current = s.environment.make_current(s.seed)
    disturbance = s.environment.disturbance
    sensors = SensorSuite(vehicle.sensors, s.seed, vehicle.rho, vehicle.gravity, vehicle.geodetic_origin,
                          s.environment.seabed_depth)
    n0 = s.initial_nav_state()
    x = base.constrain_state(np.concatenate([n0.position_ned, n0.quaternion, n0.velocity_body]))
    samples, states = [], [x]
    for n in range(round(seconds / DT)):
        t = n * DT
        model = base if variation is None else variation.apply(base, t)
        env = None if disturbance is None else disturbance.wrench(t + 0.5 * DT, x[QUAT])
        x = step_vehicle(model, x, np.zeros(6), DT, current.velocity(t), env)
        states.append(x)
        nav = NavState(position_ned=x[0:3].copy(), quaternion=x[3:7].copy(), velocity_body=x[7:13].copy())
        samples.extend(sensors.sample(n + 1, DT, nav, model.acceleration(x, np.zeros(6), current.velocity(t + DT))[:3]))
    return np.array(states), samples


def test_song_scenario_drifts_north_sinks_and_stays_level() -> None:
    states, samples = fly("song2016_station_keeping", 30.0, ParameterVariation(0.2, 0.2, omega=0.2))
    start = states[0]
    assert states[-1, 0] - start[0] > 0.5  # pushed north by 10-15 N, ~0.09 m/s terminal
    assert states[-1, 2] - start[2] > 2.0  # sinks under its 31 N: 0.13 m/s terminal
    assert np.all(states[:, 4] == 0.0) and np.all(states[:, 5] == 0.0)  # roll, pitch locked
    dvl = [s for s in samples if isinstance(s, DvlSample)]
    assert len(dvl) == 150 and all(s.bottom_lock for s in dvl)  # 25 m seabed: altitude 21-25 m
    assert len([s for s in samples if isinstance(s, UsblSample)]) == 30


def test_ibubble_current_carries_the_vehicle_east() -> None:
    """No thrust: a neutrally trimmed hull drifts with the water, ≈ 0.15 m/s east after a few time constants."""
    states, _ = fly("ibubble_current", 40.0)
    east_speed = (states[-1, 1] - states[-1001, 1]) / 10.0
    assert east_speed == pytest.approx(0.15, abs=0.05)
    assert abs(math.atan2(states[-1, 1], states[-1, 0])) > math.radians(45.0)
