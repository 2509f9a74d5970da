"""The bag cache behind a run's summary and report (auv_common.bag): one read per bag, the same messages
and the same metrics, to the last bit, as reading the bag afresh on every call; never a stale bag. And the
report's whole-topic conversions (report.series) give the numbers the per-message frames functions give.

One 20 s batch-engine run is recorded with its report on (so the report is written through the cache,
as bringup writes it); the uncached reference reads the bag once per call, as the reader did before.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

import auv_common.bag as bag_module
from auv_bringup.graph import GraphRun, RunOptions
from auv_bringup.report import run_metrics, write_report
from auv_bringup.report.series import read_series
from auv_bringup.run_report import analyse_bag
from auv_common import frames
from auv_common.rotations import euler_from_quaternion
from auv_common.stamps import header_ns
from auv_guidance.mission import load_mission

pytestmark = pytest.mark.graph

SIM_TIME = 20.0
RUN_FIGURES = {"run", "vehicle", "mission", "controller", "seed", "mode", "ok", "error", "wall_time",
               "real_time_factor"}


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    runs = tmp_path_factory.mktemp("cache_runs")
    summary = GraphRun(RunOptions(name="cached", sim_time=SIM_TIME, runs_dir=runs, progress=False, report=True,
                                  engine="batch")).execute()
    assert summary["error"] is None, summary["error"]
    return summary, runs / "cached"


@pytest.fixture
def uncached(monkeypatch):
    """Every read goes to the bag (one pass over the asked topics per call): the reader before the cache."""
    bag_module.clear_cache()
    monkeypatch.setattr(bag_module, "CACHE_LIMIT_BYTES", -1)
    yield
    bag_module.clear_cache()


@pytest.fixture
def loads(monkeypatch):
    """How many times the cache opened and read a bag."""
    bag_module.clear_cache()
    calls: list[Path] = []
    original = bag_module._load

    def counted(bag, key):
        calls.append(Path(bag))
        return original(bag, key)

    monkeypatch.setattr(bag_module, "_load", counted)
    yield calls
    bag_module.clear_cache()


def _all_topics(bag: Path) -> list[str]:
    with Reader(bag) as reader:
        return sorted({c.topic for c in reader.connections})


def _wire(messages: list) -> list[bytes]:
    """Messages serialised back to CDR: equal bytes, equal messages (every field, every bit)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    return [bytes(store.serialize_cdr(m, type(m).__msgtype__)) for m in messages]


def _normalised(metrics: dict) -> dict:
    return json.loads(json.dumps(metrics))


def test_cached_messages_are_the_bags_messages(small_run):
    _summary, run_dir = small_run
    bag = run_dir / "bag"
    bag_module.clear_cache()
    topics = _all_topics(bag)
    cached = bag_module.read_messages(bag, topics)
    fresh = bag_module.read_messages(bag, topics, cache=False)
    assert set(cached) == set(topics)
    for topic in topics:
        assert len(cached[topic]) == len(fresh[topic]) > 0, topic
        assert _wire(cached[topic]) == _wire(fresh[topic]), topic
    assert bag_module.message_counts(bag) == bag_module.message_counts(bag, cache=False)
    assert list(bag_module.message_counts(bag)) == list(bag_module.message_counts(bag, cache=False))  # same order


def test_report_metrics_equal_an_uncached_computation_exactly(small_run, uncached):
    summary, run_dir = small_run
    mission = load_mission(run_dir / "config" / "mission.yaml")
    bag = run_dir / "bag"
    expected = _normalised(run_metrics(bag, mission))  # every read opens the bag again
    assert expected["sim_time"] == pytest.approx(SIM_TIME) and expected["cross_track_rms_straight"] is not None
    written = json.loads((run_dir / "metrics.json").read_text())  # bringup's report, through the cache
    assert set(written) == set(expected) | RUN_FIGURES
    assert {k: v for k, v in written.items() if k not in RUN_FIGURES} == expected  # floats compared exactly
    for key in expected:
        if key != "message_counts":
            assert summary[key] == expected[key], key
    assert summary["message_counts"] == expected["message_counts"]


def test_summary_and_report_read_the_bag_once(small_run, loads, tmp_path):
    _summary, run_dir = small_run
    mission = load_mission(run_dir / "config" / "mission.yaml")
    bag = run_dir / "bag"
    first = analyse_bag(bag, mission)  # bringup's summary ...
    metrics = write_report(bag, tmp_path / "report", mission)  # ... then its report
    again = analyse_bag(bag, mission)
    assert loads == [bag]
    assert first == again and {k: metrics[k] for k in first} == first
    bag_module.clear_cache()
    assert analyse_bag(bag, mission) == first and len(loads) == 2


def test_callers_cannot_change_the_cached_bag(small_run, loads):
    _summary, run_dir = small_run
    bag = run_dir / "bag"
    topic = "/auv/ground_truth/odometry"
    messages = bag_module.read_messages(bag, [topic])
    counts = bag_module.message_counts(bag)
    n = len(messages[topic])
    messages[topic].clear()
    messages[topic] = None
    counts[topic] = -1
    counts.clear()
    assert len(bag_module.read_messages(bag, [topic])[topic]) == n
    assert bag_module.message_counts(bag)[topic] == n
    assert len(loads) == 1


def _truncated_copy(bag: Path, out: Path, stop_ns: int) -> None:
    """The bag's messages logged before stop_ns, written as a new bag (same topics, types and QoS)."""
    with Reader(bag) as reader, Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        store = get_typestore(Stores.ROS2_JAZZY)
        connections = {}
        for c in reader.connections:
            connections[c.id] = writer.add_connection(c.topic, c.msgtype, typestore=store,
                                                      offered_qos_profiles=c.ext.offered_qos_profiles)
        for conn, t, data in reader.messages():
            if t < stop_ns:
                writer.write(connections[conn.id], t, data)


def test_a_bag_rewritten_at_the_same_path_is_read_afresh(small_run, loads, tmp_path):
    _summary, run_dir = small_run
    mission = load_mission(run_dir / "config" / "mission.yaml")
    bag = tmp_path / "bag"
    shutil.copytree(run_dir / "bag", bag)
    before = analyse_bag(bag, mission)
    before_counts = bag_module.message_counts(bag)

    _truncated_copy(run_dir / "bag", tmp_path / "shorter", stop_ns=int(SIM_TIME / 2 * 1e9))
    shutil.rmtree(bag)
    (tmp_path / "shorter").rename(bag)  # another run's bag, at the same path
    after = analyse_bag(bag, mission)
    assert len(loads) == 2
    assert after["sim_time"] < before["sim_time"] and bag_module.message_counts(bag) != before_counts
    assert bag_module.message_counts(bag) == bag_module.message_counts(bag, cache=False)
    assert after == analyse_bag(bag, mission) and len(loads) == 2


def test_only_the_most_recent_bag_is_kept_and_a_large_bag_is_not_cached(small_run, loads, tmp_path, monkeypatch):
    _summary, run_dir = small_run
    a, b = run_dir / "bag", tmp_path / "bag"
    shutil.copytree(a, b)
    for bag in (a, a, b, b, a):
        bag_module.message_counts(bag)
    assert loads == [a, b, a]
    monkeypatch.setattr(bag_module, "CACHE_LIMIT_BYTES", 1)
    bag_module.clear_cache()
    assert bag_module.message_counts(b) == bag_module.message_counts(a)
    assert len(bag_module.read_messages(b, ["/auv/mission/status"])["/auv/mission/status"]) > 0
    assert len(loads) == 3 and bag_module._cached is None


def test_series_equal_a_per_message_conversion_exactly(small_run):
    """read_series converts whole topics at once; each number is the one the per-message frames functions give."""
    _summary, run_dir = small_run
    bag = run_dir / "bag"
    series = read_series(bag)
    raw = bag_module.read_messages(bag, ["/auv/ground_truth/odometry", "/auv/odometry/filtered",
                                         "/auv/guidance/reference", "/auv/actuators/state"], cache=False)
    for track, topic in ((series.truth, "/auv/ground_truth/odometry"), (series.estimate, "/auv/odometry/filtered"),
                         (series.reference, "/auv/guidance/reference")):
        messages = raw[topic]
        position = [frames.enu_to_ned(np.array([m.pose.pose.position.x, m.pose.pose.position.y,
                                                m.pose.pose.position.z])) for m in messages]
        q = [m.pose.pose.orientation for m in messages]
        euler = [euler_from_quaternion(frames.quat_enu_flu_to_ned_frd(np.array([o.w, o.x, o.y, o.z]))) for o in q]
        cov = [np.asarray(m.pose.covariance, dtype=float).reshape(6, 6) for m in messages]
        sigma = [np.sqrt(np.clip([c[1, 1], c[0, 0], c[2, 2]], 0.0, None)) for c in cov]
        assert np.array_equal(track.t, [header_ns(m) / 1e9 for m in messages]), topic
        assert np.array_equal(track.position, np.array(position)), topic
        assert np.array_equal(track.euler, np.array(euler)), topic
        assert np.array_equal(track.sigma, np.array(sigma)), topic
    assert np.array_equal(series.delivered.effort, np.array([list(m.effort) for m in raw["/auv/actuators/state"]]))
    assert series.delivered.effort.shape[1] == len(series.delivered.names) > 0
