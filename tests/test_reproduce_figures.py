"""`auv reproduce`'s figure definitions on synthetic series with known answers, and its case table.

The functions of auv_bringup/reproduce/figures.py and the bag-independent parts of the cases are
checked on series built here (a first-order settle, a linear drift, a critically damped error, a
rudder with known swings, a path crossing a leg), so a figure printed beside a published value is
the quantity the paper means. The T3D curve the page draws under F16 is checked against the
notes' figures (Mehdi 2017 §5 V7: 1.38 %, 46.9 s, 0.0765 m/s).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auv_bringup.reproduce import figures as fig
from auv_bringup.reproduce.cases import CASES, FT, L, U, _new_leg_overshoot, _switch, t3d_step
from auv_bringup.reproduce.flight import Flight
from auv_bringup.reproduce.model import Measure, below, within
from auv_bringup.reproduce.table import FAIL, PASS, markdown, measured_row, parse_markdown
from auv_guidance.mission import Mission, Waypoint
from auv_guidance.track import Leg

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parent.parent


def test_settling_time_of_a_first_order_step_is_tau_ln_100() -> None:
    t = np.arange(0.0, 100.0, 0.01)
    y = 10.0 * (1.0 - np.exp(-t / 5.0))
    assert fig.settling_time(t, y, 10.0, 0.1) == pytest.approx(5.0 * math.log(100.0), abs=0.011)
    assert fig.settling_time(t, y, 10.0, 20.0) == 0.0
    assert fig.settling_time(t[:1000], y[:1000], 10.0, 0.1) == math.inf  # not settled by the end


def test_steady_value_and_drift_rate() -> None:
    t = np.arange(0.0, 300.0, 0.1)
    settled = 0.6 + np.exp(-t / 10.0)
    assert fig.steady_value(t, settled, 50.0) == pytest.approx(0.6, abs=1e-4)
    drifting = 3.0 + 0.1675 * t + 2.0 * np.exp(-t / 5.0)
    late, earlier = fig.drift_rate(t, drifting, 60.0)
    assert late == pytest.approx(0.1675, rel=1e-6) and earlier == pytest.approx(0.1675, rel=1e-6)


def test_overshoots() -> None:
    approached_from_left = np.array([-3.0, -1.0, 0.5, 0.8, 0.2, 0.0])  # e < 0 = left: crossed to the right by 0.8
    assert fig.overshoot_beyond(approached_from_left, -1.0) == pytest.approx(0.8)
    assert fig.overshoot_beyond(np.array([-3.0, -1.0, -0.1]), -1.0) == 0.0
    assert fig.settle_overshoot(np.array([0.0, 2.0, 0.5, -0.3, 0.0])) == pytest.approx(0.3)
    assert fig.settle_overshoot(np.array([0.0, -2.0, -0.5, 0.0])) == 0.0
    assert fig.settle_overshoot(np.array([0.4, -2.0, -0.5, 0.1, 0.0])) == pytest.approx(0.1)  # the start is not one
    assert fig.settle_overshoot(np.array([0.0, -1.0, 0.5, 2.0, -0.3, 0.0])) == pytest.approx(2.0)  # swung across


def test_reversals_count_swings_through_the_band_not_noise() -> None:
    band = math.radians(1.0)
    t = np.arange(0.0, 10.0, 0.1)
    swings = np.radians(5.0) * np.sign(np.sin(2 * math.pi * 0.5 * t + 0.1))  # 0.5 Hz square: 1 reversal per s
    assert fig.reversals(swings, band) == 9
    noise = np.random.default_rng(1).normal(0.0, band / 10.0, 1000)
    assert fig.reversals(noise, band) == 0


def test_critically_damped_error_has_zero_deviation_and_a_first_order_one_does_not() -> None:
    t = np.arange(0.0, 10.0, 0.01)
    assert fig.critically_damped_deviation(t, 0.2 * (1 + 2 * t) * np.exp(-2 * t), 0.2) < 1e-12
    assert fig.critically_damped_deviation(t, 0.2 * np.exp(-2 * t), 0.2) > 0.2


def test_t3d_curve_under_f16_is_the_notes_figures() -> None:
    t, z = t3d_step()
    r = fig.step_response(t, z, 1.0, 0.02)
    assert r["overshoot_percent"] == pytest.approx(1.38, abs=0.05)
    assert r["settling_time"] == pytest.approx(46.9, abs=0.5)
    assert r["peak_rate"] == pytest.approx(0.0765, abs=0.0005)


def test_kinematic_los_stand_off_is_the_readme_figure() -> None:
    assert fig.kinematic_los_offset(2 * L, 2 * FT, U) == pytest.approx(3.750, abs=5e-4)


def _flight(path: np.ndarray, legs_at: list[int], waypoints: list[tuple[float, float]]) -> Flight:
    n = len(path)
    mission = Mission(name="m", waypoints=tuple(Waypoint(x, y, 10.0, 1.8) for x, y in waypoints),
                      acceptance_radius=1.0, lookahead=5.0, switching="acceptance")
    points = [path[0]] + [w.position_ned for w in mission.waypoints]
    legs = [Leg(points[i], points[i + 1]) for i in range(len(points) - 1)]
    nan = np.full((n, 3), np.nan)
    return Flight("f", Path("."), np.arange(n) * 0.1, path, np.zeros(n), np.array(legs_at), ["active"] * n,
                  ["acceptance" if i and legs_at[i] != legs_at[i - 1] else "" for i in range(n)],
                  np.full((n, 4), np.nan), nan, np.zeros((n, 3)), nan, np.zeros(3), np.zeros(n, bool),
                  np.zeros(0), np.zeros((0, 0)), np.zeros(0), np.zeros((0, 3)), mission, legs)


def test_switch_distance_and_new_leg_overshoot_on_a_synthetic_turn() -> None:
    """North to (100, 0), then east: switched 12 m before the corner, then 1.5 m past the new leg (north of it)."""
    north = [np.array([x, 0.0, 10.0]) for x in np.arange(0.0, 88.5, 0.5)]
    turn = [np.array([88.0 + 13.5 * math.sin(a), 13.5 * (1 - math.cos(a)), 10.0])
            for a in np.linspace(0.05, math.pi / 2, 40)]
    after = [np.array([101.5 - 1.5 * (1 - math.exp(-k / 10)), 13.5 + k * 0.5, 10.0]) for k in range(60)]
    path = np.array(north + turn + after)
    legs_at = [0] * len(north) + [1] * (len(turn) + len(after))
    f = _flight(path, legs_at, [(100.0, 0.0), (100.0, 50.0)])
    distance, reason = _switch(f, 1)
    assert distance == pytest.approx(100.0 - turn[0][0], abs=1e-9) and reason == "acceptance"
    assert _new_leg_overshoot(f, 1) == pytest.approx(1.5, abs=1e-9)


def test_table_rows_aggregate_seeds_and_round_trip() -> None:
    per_seed = [Measure("y_s", v, "0.6291 L", "±5 %", within(0.6291, rel=0.05), unit="L", why="cause")
                for v in (0.63, 0.62)]
    row = measured_row("F2", per_seed)
    assert row.result == PASS and row.values == (0.63, 0.62) and row.why == ""
    bad = measured_row("F2", per_seed + [Measure("y_s", 0.4, "0.6291 L", "±5 %", within(0.6291, rel=0.05),
                                                 why="over-ground sway")])
    assert bad.result == FAIL and bad.why == "over-ground sway"
    assert not Measure("x", math.nan, "", "", below(1.0)).passed  # unmeasurable never passes
    parsed = parse_markdown(markdown([row, bad]))
    assert [p["result"] for p in parsed] == [PASS, FAIL] and parsed[0]["measured"].startswith("0.63 L; seeds:")


def test_every_case_flies_shipped_scenarios_or_says_why_not() -> None:
    scenarios = REPO / "ros_ws/src/auv_dynamics/config/scenarios"
    ids = [c.id for c in CASES]
    assert len(ids) == len(set(ids))
    for case in CASES:
        assert case.runs or case.not_flown, case.id
        assert (case.evaluate is None) == (not case.runs), case.id
        for run in case.runs:
            assert (scenarios / f"{run.scenario}.yaml").is_file(), run.scenario
        for _quantity, _published, why in case.not_flown:
            assert len(why) > 20  # a reason, not a placeholder
