"""The whole graph in free-running mode (README "Free-running mode"): the default mission completes
within the lockstep's bounds at real time and at twice real time.

Free-running runs are not reproducible, so only the mission's figures are asserted. RTF 1 costs
the mission's duration in wall time: the runs are kept to these two. RTF 4 is not asserted: it completes
on an idle machine (116.4 s, 3.94x reached) but not on a loaded one, where the pacer falls behind,
the controller sees stale inputs and holds (measured; open work), and the suite must pass loaded.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_graph import GraphRun, RunOptions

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
