"""The scenario pieces compose the way the simulator will call them, one physics step at a time."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_common.samples import DvlSample, UsblSample
from auv_dynamics.plant_variation import ParameterVariation
from auv_dynamics.scenario import load_scenario
from auv_dynamics.simulator import SimClock, Simulator, disturbances_from_scenario

pytestmark = pytest.mark.unit

DT_NS = 10_000_000  # one physics step per control step, so every physics state is seen


def fly(name: str, seconds: float, variation: ParameterVariation | None = None):
    """Zero thrust through the simulator core (the node's Simulator), one 10 ms step at a time."""
    s = load_scenario(name)
    environment = disturbances_from_scenario(s, s.seed)
    if variation is not None:
        environment = dataclasses.replace(environment, parameter_variation=variation)
    sim = Simulator(s.plant(), SimClock(step_ns=DT_NS, substeps=1), s.seed, s.initial_nav_state(), environment)
    samples, states = [], [sim.x.copy()]
    for _ in range(round(seconds * 1e9 / DT_NS)):
        samples.extend(sim.advance())
        states.append(sim.x.copy())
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
