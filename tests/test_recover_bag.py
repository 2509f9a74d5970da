"""python -m auv_bringup.recover_bag rebuilds a finalised bag from what a killed recorder left, and the recorder's
writer (auv_common.ros.bag_storage) leaves something to rebuild: complete chunks on disk, one per second.

Bags here are written with the recorder's own writer, no graph; the recorder killed mid-run is in
tests/test_bringup_crash.py.
"""

from __future__ import annotations

import errno
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

import auv_bringup.recover_bag as recover_bag
from auv_common.ros import bag_storage
from auv_common.ros.bag_storage import BagWriter
from auv_common.ros.recorder import TF_QOS, describe_os_error

pytestmark = pytest.mark.unit

STORE = get_typestore(Stores.ROS2_JAZZY)
Header = STORE.types["std_msgs/msg/Header"]
Time = STORE.types["builtin_interfaces/msg/Time"]
STEP_NS = 50_000_000


def _write_run(run_dir: Path, seconds: float = 6.0, finalise: bool = True) -> list[tuple[str, int, bytes]]:
    """A run folder whose bag holds /a (Header) and /b (Time) every 50 ms; (topic, log time, data) written."""
    writer = BagWriter(run_dir / "bag")
    writer.open()
    a = writer.add_connection("/a", "std_msgs/msg/Header", typestore=STORE, offered_qos_profiles=[TF_QOS])
    b = writer.add_connection("/b", "builtin_interfaces/msg/Time", typestore=STORE)
    written = []
    for i in range(round(seconds * 1e9 / STEP_NS)):
        t = i * STEP_NS
        stamp = Time(sec=t // 1_000_000_000, nanosec=t % 1_000_000_000)
        for connection, data in ((a, STORE.serialize_cdr(Header(stamp=stamp, frame_id="map" * (i % 7)), a.msgtype)),
                                 (b, STORE.serialize_cdr(stamp, b.msgtype))):
            writer.write(connection, t, bytes(data))
            written.append((connection.topic, t, bytes(data)))
    if finalise:
        writer.close()
    else:
        writer.abort()  # what a SIGKILL leaves: no summary section, no metadata.yaml
    return written


def _messages(bag: Path) -> list[tuple[str, int, bytes]]:
    """Through the mcap seeking reader (which needs the summary), and the same through rosbags' Reader."""
    with (bag / "bag.mcap").open("rb") as f:
        reader = make_reader(f)
        assert reader.get_summary() is not None and reader.get_summary().chunk_indexes
        seeking = [(c.topic, m.log_time, bytes(m.data)) for _s, c, m in reader.iter_messages(log_time_order=False)]
    with Reader(bag) as reader:
        ours = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert sorted(ours) == sorted(seeking)
    return seeking


def test_the_writer_ends_a_chunk_every_second_and_a_finished_bag_reads_as_before(tmp_path):
    written = _write_run(tmp_path / "run")
    with (tmp_path / "run/bag/bag.mcap").open("rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert [c.message_start_time for c in chunks] == [s * 1_000_000_000 for s in range(6)]
    assert _messages(tmp_path / "run/bag") == written


def test_an_aborted_bag_has_every_complete_chunk_on_disk(tmp_path):
    """Unbuffered: what abort (or a SIGKILL) leaves is every chunk closed so far, not a 0-byte file."""
    _write_run(tmp_path / "run", finalise=False)
    rec = recover_bag.read_stream(tmp_path / "run/bag/bag.mcap")
    assert rec.chunks == 5  # the sixth second was still being filled
    assert {t for _c, t, _d in rec.messages} == {i * STEP_NS for i in range(100)}


@pytest.mark.parametrize("cut", ["chunk_end", "mid_chunk", "mid_header", "no_cut"])
def test_recover_a_killed_bag_up_to_its_last_complete_chunk(tmp_path, cut, capsys):
    written = _write_run(tmp_path / "run", finalise=False)
    mcap = tmp_path / "run/bag/bag.mcap"
    size = mcap.stat().st_size
    data = mcap.read_bytes()
    ends = _chunk_ends(data)
    at = {"chunk_end": ends[2], "mid_chunk": (ends[2] + ends[3]) // 2, "mid_header": ends[2] + 4, "no_cut": size}[cut]
    mcap.write_bytes(data[:at])
    assert recover_bag.main([str(tmp_path / "run")]) == 0
    expected_seconds = 5 if cut == "no_cut" else 3
    recovered = _messages(tmp_path / "run/bag")
    assert recovered == [m for m in written if m[1] < expected_seconds * 1_000_000_000]
    for topic, _t, payload in recovered:  # decodable
        STORE.deserialize_cdr(payload, "std_msgs/msg/Header" if topic == "/a" else "builtin_interfaces/msg/Time")
    meta = yaml.safe_load((tmp_path / "run/bag/metadata.yaml").read_text())["rosbag2_bagfile_information"]
    topics = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    assert topics["/a"]["topic_metadata"]["type_description_hash"] == STORE.hash_rihs01("std_msgs/msg/Header")
    assert topics["/a"]["message_count"] == expected_seconds * 20
    with Reader(tmp_path / "run/bag") as reader:
        qos = next(c for c in reader.connections if c.topic == "/a").ext.offered_qos_profiles
    assert qos == [TF_QOS]
    assert (tmp_path / "run/bag/bag.mcap.torn").read_bytes() == data[:at]  # the run's file is kept
    summary = yaml.safe_load((tmp_path / "run/summary.yaml").read_text())
    assert summary["recovered"] is True and summary["ok"] is False
    assert summary["error"].startswith("recovered after ")
    assert summary["message_counts"] == {"/a": expected_seconds * 20, "/b": expected_seconds * 20}
    assert "recovered" in capsys.readouterr().out
    assert recover_bag.main([str(tmp_path / "run")]) == 0  # once finalised: nothing more to do
    assert "finalised already" in capsys.readouterr().out


def _chunk_ends(data: bytes) -> list[int]:
    """Where each chunk's message indexes end (the next chunk starts) in a bag the writer wrote."""
    starts, at = [], 8
    for op, _body, end in recover_bag._records(memoryview(data), 8, len(data)):
        if op == recover_bag.OP_CHUNK:
            starts.append(at)
        at = end
    return starts[1:]


def test_a_corrupt_chunk_ends_the_recovery_there(tmp_path):
    _write_run(tmp_path / "run", finalise=False)
    mcap = tmp_path / "run/bag/bag.mcap"
    data = bytearray(mcap.read_bytes())
    ends = _chunk_ends(bytes(data))
    data[ends[1] + 57] ^= 0xFF  # the third chunk's first record: its length runs past the chunk
    mcap.write_bytes(bytes(data))
    assert recover_bag.main([str(tmp_path / "run")]) == 0
    assert max(t for _c, t, _d in _messages(tmp_path / "run/bag")) < 2_000_000_000


@pytest.mark.parametrize("content", [b"", b"\x89MCAP0\r\n", b"\x89MCAP0\r\n\x01\x10\x00", b"not an mcap"])
def test_nothing_recoverable_exits_1_with_one_line(tmp_path, content, capsys):
    (tmp_path / "run/bag").mkdir(parents=True)
    (tmp_path / "run/bag/bag.mcap").write_bytes(content)
    assert recover_bag.main([str(tmp_path / "run")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nothing recoverable" in err and "bag.mcap" in err
    assert (tmp_path / "run/bag/bag.mcap").read_bytes() == content  # left as it was


@pytest.mark.parametrize("kind", ["missing", "file", "no_bag"])
def test_bad_input_exits_2_naming_the_path(tmp_path, kind, capsys):
    path = tmp_path / "run"
    if kind == "file":
        path.write_text("x")
    elif kind == "no_bag":
        path.mkdir()
    assert recover_bag.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and "Traceback" not in err


def test_a_failed_write_names_the_cause_and_the_file(tmp_path, monkeypatch):
    def full(_fd, _data):  # noqa: ANN001, ANN202
        raise OSError(errno.ENOSPC, "No space left on device")

    writer = BagWriter(tmp_path / "bag")
    writer.open()
    a = writer.add_connection("/b", "builtin_interfaces/msg/Time", typestore=STORE)
    monkeypatch.setattr(bag_storage.os, "write", full)
    with pytest.raises(OSError) as failed:
        for i in range(100):
            writer.write(a, i * 100_000_000, bytes(STORE.serialize_cdr(Time(sec=i, nanosec=0), a.msgtype)))
    writer.abort()
    assert describe_os_error(failed.value) == "no space left on device (bag.mcap)"
