"""The whole graph in free-running mode (docs/lockstep.md, "Free-running mode"): the default mission completes
within the lockstep's bounds at real time and at four times real time, on a loaded machine too.

Free-running runs are not reproducible, so only the mission's figures are asserted, never the speed.
RTF 1 costs the mission's duration in wall time (~135 s); RTF 4 ~35 s idle, more on a busy machine,
where the world waits for the late loop (pacing.py LoopLead) and the achieved RTF drops instead of
the controller holding on stale inputs. Measured with `../shared/tools/under-load` (2 cores, other
jobs too, load average 14-20): completed 115.3 s / 115.0 s, cross-track 0.030 / 0.031 m, estimator
0.165 / 0.165 m, achieved RTF 3.18 / 2.13; RTF 1: 115.5 s, 0.027 m, 0.141 m, 0.98. Lockstep: 115.2 s,
0.028 m, 0.130 m. RTF 2 (asserted before RTF 4 could be) is no longer run, to keep the suite's time.
RTF 1 flies the mission's first 45 s (the dive and the first legs), not the whole of it: its wall time
is its sim time, and the whole mission at RTF 1 cost 2 minutes of the suite for what RTF 4 already
shows (lockstep at 45 s: cross-track 0.026 m, estimator 0.047 m).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_bringup.graph import GraphRun, RunOptions

pytestmark = pytest.mark.graph

SIM_TIME = 130.0  # the default mission completes at ~115 s sim time in lockstep
REAL_TIME_SIM_TIME = 45.0  # RTF 1: the dive and the first straight legs


def _run(tmp: Path, rtf: float, sim_time: float) -> dict:
    options = RunOptions(name=f"free_rtf{rtf:g}", sim_time=sim_time, runs_dir=tmp, progress=False,
                         free_running=True, real_time_factor=rtf)
    return GraphRun(options).execute()


def _check_flight(s: dict, sim_time: float) -> None:
    print({k: s.get(k) for k in ("mission_status", "mission_completed_at", "cross_track_rms_straight",
                                 "estimator_horizontal_rms", "estimator_depth_rms", "real_time_factor",
                                 "sim_time")})  # real_time_factor: achieved
    assert s["error"] is None, s["error"]
    assert s["mode"] == "free_running"
    assert s["sim_time"] >= sim_time - 0.2  # the run ends on /clock
    assert s["cross_track_rms_straight"] <= 0.3
    assert s["estimator_horizontal_rms"] <= 0.5
    assert not s["crashed_nodes"]


def test_default_mission_completes_free_running_at_four_times_real_time_within_the_lockstep_bounds(tmp_path):
    s = _run(tmp_path, 4.0, SIM_TIME)
    _check_flight(s, SIM_TIME)
    assert s["mission_status"] == "completed"
    assert s["ok"] is True


def test_the_first_legs_fly_free_running_at_real_time_within_the_lockstep_bounds(tmp_path):
    s = _run(tmp_path, 1.0, REAL_TIME_SIM_TIME)
    _check_flight(s, REAL_TIME_SIM_TIME)
    assert s["mission_status"] == "active"  # still on its legs, no monitor tripped, nothing aborted
    assert not s.get("failed_monitors")
