"""The run's events: what a person watching would want told (faults and their reports, swaps, pauses,
trips, sensor timeouts, refused inputs), printed live in the terminal, listed in summary.yaml and
metrics.json, and tabled and marked in report.html, all from the same /diagnostics."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from auv_bringup.graph import ros_environment
from auv_common import events
from auv_common.ros.conversions import time_msg

pytestmark = pytest.mark.graph


def _array(t: float, own: tuple[int, str, str], *extra: tuple[int, str, str, str]) -> DiagnosticArray:
    msg = DiagnosticArray()
    msg.header.stamp = time_msg(round(t * 1e9))
    level, name, message = own
    msg.status = [DiagnosticStatus(level=bytes([level]), name=name, message=message, hardware_id=name)]
    msg.status += [DiagnosticStatus(level=bytes([lv]), name=nm, message=text, hardware_id=hw,
                                    values=[KeyValue(key="k", value="v")]) for lv, nm, hw, text in extra]
    return msg


def test_explicit_events_level_changes_and_grouped_refusals():
    log = events.EventLog()
    assert log.offer(_array(0.0, (0, "estimator", "tracking"))) == []  # the first status is the baseline
    new = log.offer(_array(2.0, (1, "estimator", "tracking; dvl silent 2.1 s")))
    assert [e.line() for e in new] == ["[    2.000 s] WARN  estimator: status OK -> WARN: tracking; dvl silent 2.1 s"]
    # a node that says why in the same message: its explicit event, not the bare level change
    log.offer(_array(3.0, (0, "planner", "mission active")))
    new = log.offer(_array(4.0, (1, "planner", "mission paused"), (1, "planner", "planner", "mission: paused")))
    assert [(e.node, e.message) for e in new] == [("planner", "mission: paused")]
    for t in (5.0, 5.1, 5.2):
        log.offer(_array(t, (0, "controller", "ok"), (1, "controller: input rejected", "controller",
                                                      "/auv/odometry/filtered: stale stamp 1.000 s")))
    rejected = [e for e in log.events if e.message.startswith("refused")]
    assert len(rejected) == 1 and rejected[0].count == 3 and rejected[0].t == 5.0
    assert log.summary()[-1] == {"t": 5.0, "node": "controller", "level": "WARN",
                                 "message": "refused /auv/odometry/filtered: stale stamp 1.000 s", "count": 3}


def test_the_log_keeps_a_bounded_list_and_counts_the_rest(monkeypatch):
    monkeypatch.setattr(events, "MAX_EVENTS", 3)
    log = events.EventLog()
    for i in range(5):
        log.offer(_array(float(i), (0, "simulator", "running"), (1, "simulator", "simulator", f"event {i}")))
    assert [e.message for e in log.events] == ["event 0", "event 1", "event 2"] and log.dropped == 2


def test_fault_report_outage_timeout_and_law_swap_reach_terminal_summary_metrics_and_report(tmp_path):
    scenario = tmp_path / "eventful.yaml"
    scenario.write_text(yaml.safe_dump({
        "name": "eventful", "description": "a thruster fault, a DVL outage and a law swap", "vehicle": "ibubble",
        "mission": "default_survey", "seed": 1, "duration": 60.0,
        "faults": {"thrusters": [{"thruster": "T3", "mode": "dead", "at": 20.0, "reported_after": 1.0}],
                   "sensor_outages": [{"sensor": "dvl", "start": 30.0, "end": 45.0}]},
        "control": {"law_schedule": ["roc@25"]},
    }))
    result = subprocess.run([sys.executable, "-m", "auv_bringup.bringup", "--engine", "batch", "--scenario",
                             str(scenario), "--runs-dir", str(tmp_path), "--name", "eventful", "--no-progress"],
                            env=ros_environment(), capture_output=True, text=True, timeout=600)
    assert result.returncode in (0, 1), result.stderr[-3000:]
    expected = [  # (sim time, node, words of the message)
        (20.0, "simulator", "injected fault: thruster T3 dead"),
        (21.0, "thrusters", "failed thrusters: T3"),
        (25.0, "controller", "control law changed from 'pid' to 'roc'"),
        (30.0, "simulator", "injected fault: dvl outage from 30.000 s"),
        (None, "estimator", "dvl silent"),
        (45.0, "simulator", "dvl outage over"),
    ]
    run = tmp_path / "eventful"
    summary = yaml.safe_load((run / "summary.yaml").read_text())
    metrics = json.loads((run / "metrics.json").read_text())
    page = (run / "report.html").read_text()
    terminal = result.stderr
    assert summary["events"] == metrics["events"]
    for t, node, words in expected:
        found = [e for e in summary["events"] if e["node"] == node and words in e["message"]]
        assert found, f"{node}: {words!r} not among {summary['events']}"
        if t is not None:
            assert found[0]["t"] == pytest.approx(t)
        line = [ln for ln in terminal.splitlines() if f"{node}: " in ln and words in ln]
        assert line, f"no terminal line for {node}: {words!r}"
        assert words.replace("'", "&#x27;") in page
    assert "events " in result.stdout  # the terminal table counts them
    assert '<h2>Events</h2>' in page
