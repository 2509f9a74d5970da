"""Chism's F7 finding in the graph (Chism 1990 notes §4.9, Figs. 46 and 52): noisy navigation makes the
nominal DEC law (φ = 0.5, no lag) chatter its rudder; the software rudder lag T_r = 0.5 s every other
SDV scenario ships suppresses it. sdv_f7_chatter_current flies the nominal law on purpose, against
sdv_single_waypoint_current, the same run with the remedy (batch engine, the EKF on the vehicle's
sensors is the noise). Chatter is the commanded rudder's step-to-step motion on the straight leg,
mean |δ_k − δ_k−1| (rad per step); the track must be held in both (the thesis: y "does not differ
significantly").
"""

from __future__ import annotations

import numpy as np
import pytest

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.bag import read_messages
from auv_common.stamps import header_ns
from auv_common.wire import figures_from

pytestmark = pytest.mark.graph

SIM_TIME = 72.0  # s: the way-point (150 m at 1.83 m/s) is not reached before ~75 s
STRAIGHT_FROM = 35.0  # s: the initial 45° turn onto the leg is done


def rudder_chatter(tmp, scenario: str) -> tuple[float, float]:
    summary = GraphRun(RunOptions(scenario=scenario, engine="batch", runs_dir=tmp, name=scenario,
                                  sim_time=SIM_TIME, progress=False)).execute()
    assert summary["error"] is None, summary["error"]
    msgs = read_messages(tmp / scenario / "bag", ["/auv/actuators/command", "/auv/mission/figures"])
    t = np.array([header_ns(m) for m in msgs["/auv/actuators/command"]]) / 1e9
    rudder = np.array([m.position[0] for m in msgs["/auv/actuators/command"]])[t >= STRAIGHT_FROM]
    track = [figures_from(m.name, m.position)["cross_track"] for m in msgs["/auv/mission/figures"]
             if header_ns(m) / 1e9 >= STRAIGHT_FROM]
    return float(np.mean(np.abs(np.diff(rudder)))), float(np.sqrt(np.mean(np.square(track))))


def test_the_rudder_lag_suppresses_the_nominal_laws_chatter(tmp_path) -> None:
    chatter, track = rudder_chatter(tmp_path, "sdv_f7_chatter_current")
    remedied, track_remedied = rudder_chatter(tmp_path, "sdv_single_waypoint_current")
    print(f"F7 in the graph: rudder motion {chatter:.4f} rad/step nominal, {remedied:.4f} with T_r = 0.5 s; "
          f"cross-track RMS (estimate) {track:.3f} / {track_remedied:.3f} m")
    # "chattering reduced significantly" (Fig. 52; the thesis gives no figure). Measured 0.0227 -> 0.0108
    # rad/step: the EKF's noise is smaller than the thesis's (yaw 0.0006 rad vs 0.1°), so is the chatter.
    assert remedied < chatter / 2.0
    assert max(track, track_remedied) < 1.0  # m: the track is held in both
