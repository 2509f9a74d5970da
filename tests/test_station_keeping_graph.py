"""Song & Arshad 2016 station keeping flown through the graph (batch engine): the paper's step, the paper's yaw.

The shipped scenario song2016_station_keeping holds a station way-point with a fixed heading, so the
planner's reference is the paper's η_d = [10 m N, 10 m E, 10 m down, 1 rad] relative to the start from
the first step (not the closest point of a leg gliding down to it, nor the line-of-sight course).
The yaw channel (K_P 0.4, K_D 2.2, robust filter 6/30 rad/s) then settles within 1 % of the 1 rad step
in 23.5 s in the paper (notes §5; the pure-core test: 23.41 s); 40 s of flight shows it. The position's
251 s settling is `auv reproduce F11` (280 s of flight, too long for the suite).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auv_bringup.graph import GraphRun, RunOptions
from auv_bringup.reproduce.figures import settling_time
from auv_bringup.reproduce.flight import read_flight

pytestmark = pytest.mark.graph

PAPER_YAW_SETTLING = 23.5  # s, 1 % of the 1 rad step (notes §5)


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    out = tmp_path_factory.mktemp("station")
    s = GraphRun(RunOptions(name="song", scenario="song2016_station_keeping", runs_dir=out, progress=False,
                            engine="batch", sim_time=40.0)).execute()
    assert s["error"] is None, s["error"]
    return read_flight(Path(s["bag"]).parent)


def test_the_reference_is_the_papers_step_from_the_first_step(flight) -> None:
    ref = flight.reference[np.isfinite(flight.reference[:, 0])]
    assert len(ref) >= 0.9 * len(flight.t)
    start_yaw = flight.yaw[0]
    np.testing.assert_allclose(ref[:, :3] - flight.position[0], np.tile([10.0, 10.0, 10.0], (len(ref), 1)), atol=1e-6)
    np.testing.assert_allclose(ref[:, 3] - start_yaw, 1.0, atol=1e-6)


def test_yaw_settles_as_the_paper_within_five_percent(flight) -> None:
    held = flight.mission.waypoints[0].yaw
    e = np.angle(np.exp(1j * (flight.yaw - held)))
    assert abs(e[0]) == pytest.approx(1.0, abs=1e-6)
    settle = settling_time(flight.t - flight.t[0], e, 0.0, 0.01 * abs(e[0]))
    assert math.isfinite(settle)
    assert settle == pytest.approx(PAPER_YAW_SETTLING, rel=0.05)
