"""The flying graph agrees with the model (issue 24): SDV turns through every node against the model closed loop.

Each shipped turn scenario (sdv_turn_5/45/90: Chism's DEC law with the thesis's noise remedy, the
leading-track switch) is flown twice: through the whole graph (batch engine: simulator, sensors, EKF,
planner, controller, fin actuation; figures from the bag's ground truth) and by the model closed loop
(tests/sdv_closed_loop.py: the 6-DOF SDV, the same law and parameters, the planner's pure guidance, the
same fin servo, true velocities). The graph adds navigation noise and the lockstep nodes, nothing else,
so the figures must agree: the leg switch within 15 % of the model's distance, the turn's overshoot
and the cross-track RMS on the new leg within twice the model's (sdv_graph_vs_model.py defines them).
Twice a figure near zero is no bound, so both carry a floor: the EKF's own horizontal error, which no
navigation-fed law can beat (the bag's estimator_horizontal_rms, measured per run).

Measured (seed 1): switch 2.40/2.78/4.03 L in the graph, 2.46/2.77/4.00 L in the model (5/45/90°);
overshoot 0.004/0.000/0.456 L against 0.000/0.000/0.326 L; cross-track RMS 0.017/0.116/1.127 m
against 0.016/0.118/0.763 m.
"""

from __future__ import annotations

import pytest
from sdv_graph_vs_model import L_M, graph_figures, model_figures

from auv_bringup.graph import GraphRun, RunOptions

pytestmark = pytest.mark.graph

TURNS = {5: "sdv_turn_5", 45: "sdv_turn_45", 90: "sdv_turn_90"}


@pytest.fixture(scope="module")
def flown(tmp_path_factory) -> dict[int, tuple]:
    tmp = tmp_path_factory.mktemp("sdv_graph_model")
    out = {}
    for angle, scenario in TURNS.items():
        summary = GraphRun(RunOptions(scenario=scenario, engine="batch", runs_dir=tmp, name=scenario,
                                      progress=False)).execute()
        assert summary["error"] is None and summary["mission_status"] == "completed", summary.get("error")
        nav = float(summary["estimator_horizontal_rms"])
        out[angle] = (graph_figures(tmp / scenario / "bag", scenario), model_figures(scenario), nav)
    return out


@pytest.mark.parametrize("angle", list(TURNS))
def test_leading_track_switch_distance_agrees_with_the_model(flown, angle: int) -> None:
    graph, model, _nav = flown[angle]
    print(f"{angle}°: leading-track switch {graph.switch_to_go:.2f} L in the graph, {model.switch_to_go:.2f} L "
          "in the model")
    assert model.switch_to_go > 0.1  # the monitor switched ahead of the way-point, not at it
    assert graph.switch_to_go == pytest.approx(model.switch_to_go, rel=0.15)


@pytest.mark.parametrize("angle", list(TURNS))
def test_turn_overshoot_and_cross_track_within_twice_the_model(flown, angle: int) -> None:
    graph, model, nav = flown[angle]
    print(f"{angle}°: overshoot {graph.overshoot:.3f} L graph / {model.overshoot:.3f} L model; cross-track RMS "
          f"{graph.cross_track_rms:.3f} m graph / {model.cross_track_rms:.3f} m model (EKF horizontal {nav:.3f} m)")
    assert graph.completed and model.completed
    assert graph.overshoot <= 2.0 * max(model.overshoot, nav / L_M)
    assert graph.cross_track_rms <= 2.0 * max(model.cross_track_rms, nav)
