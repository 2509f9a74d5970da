"""A two-vehicle fleet tells estimator health apart per vehicle (batch engine, 8 s of sim time).

Two iBubbles fly the default survey in one graph; auv1's DVL goes silent at 1 s. Each estimator
publishes its health on its own namespace's `estimator/health` (auv_common.wire) and each planner
reads only its own: auv1's sensor-timeout monitor (5 s on the DVL, the default survey's) trips at
6-7 s, auv2's never does. Read off the shared /diagnostics by node name, as before wire version 2,
auv1's planner also saw auv2's growing DVL counter and tripped nothing. The same bag shows every
recorded topic with the type wire.TOPICS gives it, the leg and figures on every step, and the
figures equal to the status text people read.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

from auv_bringup.graph import GraphRun, RunOptions
from auv_common import topics, wire
from auv_common.bag import read_messages
from auv_common.stamps import header_ns

pytestmark = pytest.mark.graph

SIM_TIME = 8.0
SILENT_FROM = 1.0  # s: auv1's DVL (and its water track) silent from here to the end
SCENARIO = f"""name: dvl_silent
description: iBubble on the default survey, its DVL silent from {SILENT_FROM} s.
vehicle: ibubble
mission: default_survey
initial_state: {{x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}}
faults:
  sensor_outages:
    - {{sensor: dvl, start: {SILENT_FROM}, end: 1000.0}}
    - {{sensor: dvl_water, start: {SILENT_FROM}, end: 1000.0}}
"""


@pytest.fixture(scope="module")
def fleet_run(tmp_path_factory) -> dict:
    tmp = tmp_path_factory.mktemp("wire_fleet")
    (tmp / "dvl_silent.yaml").write_text(SCENARIO)
    (tmp / "fleet.yaml").write_text(f"""name: health_apart
description: two iBubbles, the first one's DVL silent.
vehicles:
  - {{namespace: auv1, scenario: {tmp / 'dvl_silent.yaml'}}}
  - {{namespace: auv2, scenario: default, initial_pose: [-20.0, 0.0, 0.0, 0.0]}}
""")
    options = RunOptions(fleet=str(tmp / "fleet.yaml"), name="health", sim_time=SIM_TIME, seed=1, runs_dir=tmp,
                         progress=False, engine="batch")
    summary = GraphRun(options).execute()
    assert summary["error"] is None, summary["error"]
    return summary


def test_only_the_vehicle_whose_dvl_is_silent_trips_its_sensor_timeout(fleet_run) -> None:
    trips = {ns: v["monitor_trips"] for ns, v in fleet_run["vehicles"].items()}
    assert trips["auv2"] == []
    assert [(t["monitor"], t["level"]) for t in trips["auv1"]] == [("estimator", "WARN")]
    assert "no dvl measurement fused for 5 s" in trips["auv1"][0]["message"]
    # 5 s after the last fused ping (just before 1 s), seen through the 1 Hz reports, one step late
    assert SILENT_FROM + 5.0 <= trips["auv1"][0]["t"] <= SILENT_FROM + 6.5


def test_each_estimator_reports_its_health_in_its_own_namespace(fleet_run) -> None:
    names = {ns: topics.resolve(topics.ESTIMATOR_HEALTH, ns) for ns in ("auv1", "auv2")}
    got = read_messages(Path(fleet_run["bag"]), names.values())
    counts = {}
    for ns, topic in names.items():
        reports = sorted(got[topic], key=header_ns)
        assert len(reports) >= SIM_TIME  # at least once a second of sim time
        for m in reports:
            assert [(s.name, s.hardware_id) for s in m.status] == [(f"/{ns}/estimator", ns)]
        counts[ns] = [(header_ns(m) / 1e9, wire.health_counts({kv.key: kv.value for kv in m.status[0].values}))
                      for m in reports]
    silent = [c["dvl"] for t, c in counts["auv1"] if t >= SILENT_FROM + 0.5]
    flying = [c["dvl"] for t, c in counts["auv2"] if t >= SILENT_FROM + 0.5]
    assert len(silent) >= 6 and len(set(silent)) == 1  # frozen from the outage on
    assert all(later > earlier for earlier, later in zip(flying, flying[1:], strict=False))  # grows every report
    assert silent[0] < flying[0]
    assert counts["auv1"][-1][1]["depth"] == counts["auv2"][-1][1]["depth"] > 0  # the same pressure fixes on both


def test_every_recorded_topic_has_its_wire_type_and_the_new_topics_every_step(fleet_run) -> None:
    with Reader(Path(fleet_run["bag"])) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
    checked = 0
    for topic, msgtype in types.items():
        relative = topic if topic.startswith("/") and topic.count("/") == 1 else topic.split("/", 2)[-1]
        if relative in wire.TOPICS:
            assert msgtype == wire.TOPICS[relative].type, topic
            checked += 1
    assert checked >= 2 * 15
    counts = fleet_run["message_counts"]
    steps = int(SIM_TIME * 10) + 1
    for ns in ("auv1", "auv2"):
        for relative in (topics.LEG, topics.MISSION_FIGURES, topics.REFERENCE, topics.MISSION_STATUS):
            assert counts[topics.resolve(relative, ns)] == steps, (ns, relative)


def test_the_figures_are_the_numbers_the_status_text_shows(fleet_run) -> None:
    from auv_common.ros.conversions import leg_from_path

    for ns in ("auv1", "auv2"):
        names = [topics.resolve(t, ns) for t in (topics.MISSION_FIGURES, topics.MISSION_STATUS, topics.LEG)]
        got = read_messages(Path(fleet_run["bag"]), names)
        figures = {header_ns(m): wire.figures_from(m.name, m.position) for m in got[names[0]]}
        legs = {header_ns(m): leg_from_path(m) for m in got[names[2]]}
        compared = 0
        for m in got[names[1]]:
            text = {kv.key: kv.value for kv in m.status[0].values}
            if "cross_track" not in text:
                continue
            f = figures[header_ns(m)]
            for key in ("cross_track", "along_track_to_go", "distance_to_waypoint"):
                assert f"{f[key]:.6g}" == text[key], (ns, header_ns(m), key)
            assert 0.0 < f["position_std"] < 3.0  # the estimate's horizontal sigma, m
            compared += 1
        assert compared >= SIM_TIME * 10 - 1
        assert sum(leg is not None for leg in legs.values()) > 0  # the survey's first leg is followed
