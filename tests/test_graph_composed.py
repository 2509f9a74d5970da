"""bringup --composed: the five nodes in one process on one executor record the same bag, byte for byte
on every topic, as the five-process graph for the same seed; the nodes stay five separate nodes."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import bringup_refusal
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_bringup.graph import NODES, GraphRun, RunOptions

pytestmark = pytest.mark.graph

SIM_TIME = 25.0


def _run(tmp: Path, name: str, composed: bool) -> dict:
    options = RunOptions(name=name, seed=3, sim_time=SIM_TIME, runs_dir=tmp, progress=False, composed=composed,
                         current=[0.1, -0.05, 0.0])
    return GraphRun(options).execute()


def _bag(summary: dict) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(Path(summary["bag"])) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


def test_composed_graph_records_the_multi_process_bag_byte_for_byte(tmp_path):
    multi = _run(tmp_path, "multi", composed=False)
    composed = _run(tmp_path, "composed", composed=True)
    for s in (multi, composed):
        assert s["error"] is None, s["error"]
        assert s["sim_time"] == pytest.approx(SIM_TIME)
        assert not s["crashed_nodes"]
    assert set(multi["pids"]) == {name for name, _ in NODES}
    assert list(composed["pids"]) == ["graph"] and composed["composed"] is True  # one process ...
    a, b = _bag(multi), _bag(composed)
    assert set(a) == set(b)
    for topic in a:
        assert a[topic] == b[topic], f"{topic} differs between the composed and the multi-process graph"
    assert len(a["/auv/actuators/state"]) == round(SIM_TIME * 10) + 1
    # ... and still five nodes: each reports on /diagnostics under its own name
    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(Path(composed["bag"])) as reader:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        names = {s.hardware_id or s.name for _c, _t, raw in reader.messages(connections=conns)
                 for s in store.deserialize_cdr(raw, "diagnostic_msgs/msg/DiagnosticArray").status}
    for node, _module in NODES:
        assert any(node in n for n in names), f"no diagnostics from {node}: {sorted(names)}"


def test_composed_is_refused_with_a_fleet_before_any_node_starts(tmp_path):
    line = bringup_refusal(tmp_path, "--name", "bad", "--composed", "--fleet", "ibubble_jhurov")  # in-process
    assert line.startswith("bringup: --composed:")
