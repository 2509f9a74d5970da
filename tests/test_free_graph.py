"""The whole graph in free-running mode (docs/lockstep.md, "Free-running mode"): the default mission completes
within the lockstep's bounds at real time and at four times real time, on a loaded machine too.

Free-running runs are not reproducible, so only the mission's figures are asserted, never the speed.
RTF 1 costs the mission's duration in wall time (~135 s); RTF 4 ~35 s idle, more on a busy machine,
where the world waits for the late loop (pacing.py LoopLead) and the achieved RTF drops instead of
the controller holding on stale inputs. Measured with `../shared/tools/under-load` (2 cores, other
jobs too, load average 14-20): completed 115.3 s / 115.0 s, cross-track 0.030 / 0.031 m, estimator
0.165 / 0.165 m, achieved RTF 3.18 / 2.13; RTF 1: 115.5 s, 0.027 m, 0.141 m, 0.98. Lockstep: 115.2 s,
0.028 m, 0.130 m. RTF 2 (asserted before RTF 4 could be) is no longer run, to keep the suite's time.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_bringup.graph import GraphRun, RunOptions

pytestmark = pytest.mark.graph

SIM_TIME = 130.0  # the default mission completes at ~115 s sim time in lockstep


def _run(tmp: Path, rtf: float) -> dict:
    options = RunOptions(name=f"free_rtf{rtf:g}", sim_time=SIM_TIME, runs_dir=tmp, progress=False,
                         free_running=True, real_time_factor=rtf)
    return GraphRun(options).execute()


@pytest.mark.parametrize("rtf", [1.0, 4.0])
def test_default_mission_completes_free_running_within_the_lockstep_bounds(tmp_path, rtf):
    s = _run(tmp_path, rtf)
    print({k: s.get(k) for k in ("mission_completed_at", "cross_track_rms_straight", "estimator_horizontal_rms",
                                 "estimator_depth_rms", "real_time_factor", "sim_time")})  # real_time_factor: achieved
    assert s["error"] is None, s["error"]
    assert s["mode"] == "free_running"
    assert s["mission_status"] == "completed"
    assert s["ok"] is True
    assert s["sim_time"] >= SIM_TIME - 0.2  # the run ends on /clock
    assert s["cross_track_rms_straight"] <= 0.3
    assert s["estimator_horizontal_rms"] <= 0.5
    assert not s["crashed_nodes"]
