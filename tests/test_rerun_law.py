"""python -m auv_bringup.rerun_law: a law's core re-run open-loop on a bag reproduces the recorded wrench bit for bit.

One short recorded graph run (20 s: pid, then roc from 10 s by the scenario's law_schedule) serves
every check: the law and parameters that flew give the recorded wrench exactly (the swap
included); a changed ROC gain changes only the steps after the swap; a bad option exits 2.
"""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_bringup.graph import GraphRun, RunOptions
from auv_bringup.rerun_law import main as rerun_main

pytestmark = pytest.mark.graph


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("rerun")
    scenario = tmp / "swap.yaml"
    scenario.write_text(yaml.safe_dump({"name": "rerun", "vehicle": "ibubble", "mission": "default_survey",
                                        "duration": 20.0, "seed": 3, "control": {"law_schedule": ["roc@10"]}}))
    summary = GraphRun(RunOptions(scenario=str(scenario), name="rerun", runs_dir=tmp, progress=False,
                                  engine="batch")).execute()
    assert summary["error"] is None, summary["error"]
    return Path(summary["bag"])


def _rows(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    with path.open() as f:
        rows = list(csv.reader(f))[1:]
    data = np.array([[float(v) for v in row] for row in rows])
    return data[:, 0], data[:, 1::2], data[:, 2::2]


def test_the_law_that_flew_reproduces_the_recorded_wrench_bit_for_bit(bag: Path, tmp_path, capsys) -> None:
    out = tmp_path / "same.csv"
    assert rerun_main([str(bag), "--csv", str(out)]) == 0
    t, recorded, rerun = _rows(out)
    assert len(t) == 201  # 20 s at 10 Hz, t = 0 included
    assert np.array_equal(recorded, rerun)  # repr() round-trips floats exactly: bit for bit
    assert np.abs(recorded).max() > 1.0  # the vehicle was actually driven
    assert "201 wrenches identical" in capsys.readouterr().out


def test_another_gain_changes_only_the_steps_after_the_swap(bag: Path, tmp_path) -> None:
    out = tmp_path / "beta.csv"
    assert rerun_main([str(bag), "--set", "roc.k1.x=1.0", "--csv", str(out)]) == 0
    t, recorded, rerun = _rows(out)
    before, after = t < 10.0 - 1e-9, t >= 10.0 - 1e-9
    assert np.array_equal(recorded[before], rerun[before])  # pid flew then
    assert not np.array_equal(recorded[after], rerun[after])


def test_bad_options_exit_2(bag: Path, capsys) -> None:
    assert rerun_main([str(bag), "--law", "lqr"]) == 2
    assert "unknown control law" in capsys.readouterr().err
    assert rerun_main([str(bag.parent / "nowhere" / "bag")]) == 2


def test_a_bag_without_the_leg_is_refused_naming_the_wire_version(bag: Path, tmp_path, capsys) -> None:
    """A bag recorded before wire version 2 has no guidance/leg: re-running the controller on it would
    leave the cross-track laws without their course, so it is refused with one line."""
    from rosbags.rosbag2 import Reader, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from auv_common import wire

    run = tmp_path / "old"
    shutil.copytree(bag.parent, run, ignore=shutil.ignore_patterns("bag"))
    with Reader(bag) as reader, Writer(run / "bag", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        store = get_typestore(Stores.ROS2_JAZZY)
        kept = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=store,
                                            offered_qos_profiles=c.ext.offered_qos_profiles)
                for c in reader.connections if c.topic != "/auv/guidance/leg"}
        for conn, t, data in reader.messages():
            if conn.id in kept:
                writer.write(kept[conn.id], t, data)
    assert rerun_main([str(run / "bag")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "/auv/guidance/leg" in err and f"wire version {wire.WIRE_VERSION}" in err
