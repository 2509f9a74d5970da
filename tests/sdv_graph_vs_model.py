"""The SDV's figures measured two ways: the graph's bag (ground truth) and the model closed loop.

Used by tests/test_sdv_graph_model.py (and `python tests/sdv_graph_vs_model.py <scenario>` to print
them). A figure is the same function of a trajectory on both sides:
  switch distance   along-track distance to go (L) on leg 0 at the leading-track switch; the graph's
                    from the ground truth at the first step the planner reports leg 1;
  overshoot         furthest excursion (L) beyond the new leg, on the side opposite the approach;
  cross-track RMS   RMS (m) of the cross-track to the new leg from 2 L after the switch to the end.
The model closed loop (sdv_closed_loop.nonlinear_run) flies the scenario's law with the scenario's
parameters, the planner's pure guidance on the scenario's mission, the actuation's fin servo and
rpm lag (servo=True, as the graph) and the true velocity through the water; the graph adds the
sensors, the EKF and the lockstep nodes.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

L_M = 17.4 * 0.3048
SETTLE_L = 2.0


@dataclass(frozen=True)
class TurnFigures:
    switch_to_go: float  # L
    overshoot: float  # L
    cross_track_rms: float  # m, on the new leg from SETTLE_L after the switch
    completed: bool


def turn_figures(positions: np.ndarray, leg: np.ndarray, legs, completed: bool) -> TurnFigures:
    """The figures of a two-leg run from NED positions and the active leg index per step."""
    first, second = legs[0], legs[1]
    on_second = np.flatnonzero(leg >= 1)
    switch = int(on_second[0]) if on_second.size else len(leg) - 1
    to_go = first.to_go(positions[switch]) / L_M
    side = math.copysign(1.0, second.cross_track(first.start))
    after = positions[switch:]
    e = np.array([second.cross_track(p) for p in after])
    overshoot = max(0.0, float(np.max(-side * e))) / L_M if e.size else math.nan
    along = np.array([second.along_track(p) for p in after])
    settled = e[(along >= SETTLE_L * L_M) & (along <= second.length)]
    rms = float(np.sqrt(np.mean(settled**2))) if settled.size else math.nan
    return TurnFigures(to_go, overshoot, rms, completed)


def model_figures(scenario: str, duration: float | None = None) -> TurnFigures:
    """The scenario flown by the model closed loop (module docstring)."""
    from sdv_closed_loop import SDV, mission_guidance, nonlinear_run

    from auv_dynamics.scenario import load_scenario, scenario_file
    from auv_guidance.mission import load_mission, mission_file
    from auv_guidance.tracker import WaypointTracker

    sc = load_scenario(scenario_file(scenario))
    mission = load_mission(mission_file(sc.mission))
    law = sc.controller or "sdv_dec"
    params = {k.removeprefix(f"{law}."): v for k, v in (sc.control_parameters or {}).items()
              if k.startswith(f"{law}.")}
    guidance = WaypointTracker(mission, np.array([0.0, 0.0, 10.0]), SDV)
    current = sc.environment.current.velocity(0.0)  # NED
    run = nonlinear_run(law, params, mission_guidance(guidance), duration or sc.duration,
                        current_ned=current, guidance=guidance, servo=True)
    return turn_figures(run.position, run.leg, guidance.legs, run.completed)


def graph_figures(bag: Path, scenario: str) -> TurnFigures:
    """The figures of a recorded run of the scenario (ground truth, planner's leg per step)."""
    from auv_common.bag import positions_ned, read_messages
    from auv_dynamics.scenario import load_scenario, scenario_file
    from auv_guidance.mission import load_mission, mission_file
    from auv_guidance.track import Leg

    sc = load_scenario(scenario_file(scenario))
    mission = load_mission(mission_file(sc.mission))
    msgs = read_messages(bag, ["/auv/ground_truth/odometry", "/auv/mission/status"])
    truth = positions_ned(msgs["/auv/ground_truth/odometry"])
    legs_by_t, completed = {}, False
    from auv_common.stamps import header_ns

    for m in msgs["/auv/mission/status"]:
        values = {kv.key: kv.value for kv in m.status[0].values}
        if "leg" in values and m.status[0].message in ("active", "completed"):
            legs_by_t[header_ns(m)] = int(values["leg"]) if m.status[0].message == "active" else 99
            completed = completed or m.status[0].message == "completed"
    stamps = [t for t in sorted(truth) if t in legs_by_t and legs_by_t[t] != 99]
    positions = np.array([truth[t] for t in stamps])
    leg = np.array([legs_by_t[t] for t in stamps])
    points = [positions[0]] + [wp.position_ned for wp in mission.waypoints]
    legs = [Leg(a, b) for a, b in zip(points[:-1], points[1:], strict=True)]
    return turn_figures(positions, leg, legs, completed)


if __name__ == "__main__":
    name = sys.argv[1]
    print("model", model_figures(name))
    if len(sys.argv) > 2:
        print("graph", graph_figures(Path(sys.argv[2]), name))
