"""The inertial estimator through the whole graph with realistic navigation sensors (scenario
ibubble_nav_sensors: IMU biases and walks, DVL and USBL lever arms, DVL turned 45°, USBL 1 s late).

Bringup hands the estimator the vehicle file with the scenario's sensors merged in, so the filter
undoes the simulator's geometry and fuses every late fix at its ping stamp. The first second has
only the surface GPS (1.5 m noise, the first USBL fix is still in flight), so the figure is taken
after 5 s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.bag import positions_ned, read_messages
from auv_common.stamps import header_ns

pytestmark = pytest.mark.graph


def test_realistic_navigation_sensors_through_the_graph(tmp_path: Path) -> None:
    s = GraphRun(RunOptions(name="nav", scenario="ibubble_nav_sensors", runs_dir=tmp_path, progress=False,
                            engine="batch")).execute()
    assert s["error"] is None, s["error"]
    assert s["mission_status"] == "completed" and s["ok"] is True
    bag = Path(s["bag"])
    recorded = read_messages(bag, ("/auv/odometry/filtered", "/auv/ground_truth/odometry"))
    estimate, truth = (positions_ned(recorded[t]) for t in ("/auv/odometry/filtered", "/auv/ground_truth/odometry"))
    stamps = [t for t in sorted(set(estimate) & set(truth)) if t >= 5_000_000_000]
    error = np.array([estimate[t] - truth[t] for t in stamps])
    horizontal = float(np.sqrt(np.mean(error[:, 0] ** 2 + error[:, 1] ** 2)))
    depth = float(np.sqrt(np.mean(error[:, 2] ** 2)))
    status = [st for m in read_messages(bag, ("/diagnostics",))["/diagnostics"] for st in m.status
              if st.name == "estimator" and header_ns(m) > 0]
    last = {kv.key: kv.value for kv in status[-1].values}
    print(f"\nnav sensors through the graph: horizontal RMS after 5 s {horizontal:.4f} m (whole run "
          f"{s['estimator_horizontal_rms']} m), depth {depth:.4f} m; late USBL fixes fused at their stamp "
          f"{last['position_late']}, DVL rejected {last['dvl_rejected']}")
    assert horizontal <= 0.10 and depth <= 0.02
    assert int(last["position_late"]) >= 100 and int(last["position_late_as_fresh"]) == 0
    assert int(last["dvl_reinitialised"]) == 0 and int(last["position_reinitialised"]) == 0
