"""Chism's DEC law (k_n = 2, 2 ft/s current) through the graph (batch engine): y -> 0 on the leg the planner flies.

The planner starts leg 0 at its first estimate (the first USBL fix puts it 7.9 cm from the truth on seed 1),
so the figures measure the true vehicle against that line, read from the bag's guidance/leg: against a
line from the true start, the same flight reads 0.0076 L off at 150 s, the tilt of a 750 m leg whose
start moved 0.013 L across it. Thesis Fig. 20 (≈ Fig. 17): y -> 0; the tolerance of `auv reproduce F4`
is 0.005 L. The law has recovered from the current's push (1.07 L at 10 s) by 40 s; 60 s of flight shows it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from auv_bringup.graph import GraphRun, RunOptions
from auv_bringup.reproduce.flight import read_flight

pytestmark = pytest.mark.graph

L = 17.4 * 0.3048  # m: the SDV's length, Chism's unit
SETTLED = 0.005  # L


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    out = tmp_path_factory.mktemp("dec")
    s = GraphRun(RunOptions(name="dec", scenario="repro_f4_dec_kn2", runs_dir=out, progress=False, engine="batch",
                            sim_time=60.0)).execute()
    assert s["error"] is None, s["error"]
    return read_flight(Path(s["bag"]).parent)


def test_leg_zero_starts_where_the_planner_started_it(flight) -> None:
    first = int(np.flatnonzero(flight.leg >= 0)[0])
    start = flight.legs[0].start
    assert np.linalg.norm(start - flight.position[first]) > 0.01  # the first fix is not the truth
    assert np.linalg.norm(start - flight.estimate[first]) < 0.05  # the estimate the planner began with


def test_dec_brings_the_vehicle_onto_the_planners_leg(flight) -> None:
    late = (flight.t >= flight.t[-1] - 20.0) & (flight.leg == 0)
    y = np.array([flight.legs[0].cross_track(p) for p in flight.position[late]]) / L
    assert late.sum() > 150
    assert abs(float(np.mean(y))) < SETTLED
