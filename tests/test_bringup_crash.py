"""A run that cannot finish its bag still leaves one: SIGKILL, disk full, read-only.

* SIGKILL of bringup mid-run (processes and batch engines): python -m auv_bringup.recover_bag rebuilds a
  finalised bag with every topic, every message up to the last complete chunk, equal to the same
  seed's bag from a run that finished, readable by rosbags and the mcap seeking reader;
* a full disk (a 2 MiB tmpfs) stops the run: exit 1, one line naming the cause and the file, no
  traceback; what was written is recoverable;
* a file system that turns read-only mid-run (the OSError injected into the writer, in-process):
  the same line, summary.yaml written, the bag recoverable.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

import auv_bringup.recover_bag as recover_bag
from auv_bringup.graph import GraphRun, RunOptions, ros_environment
from auv_common.ros import bag_storage

pytestmark = pytest.mark.graph

STORE = get_typestore(Stores.ROS2_JAZZY)
COMPARED_NS = 15_000_000_000  # the reference run flies 20 s: compared up to 15 s, clear of its end


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> list[tuple[str, int, bytes]]:
    """(topic, log time, data) of a finished same-seed batch run of 20 s (engines give equal bags)."""
    runs = tmp_path_factory.mktemp("reference")
    summary = GraphRun(RunOptions(name="ref", runs_dir=runs, progress=False, engine="batch", sim_time=20.0)).execute()
    assert summary["error"] is None
    return _read(Path(summary["bag"]))


def _read(bag: Path) -> list[tuple[str, int, bytes]]:
    """Every message through the mcap seeking reader (summary required) and rosbags' Reader; equal."""
    with (bag / "bag.mcap").open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes, f"{bag}: no summary section"
        seeking = [(c.topic, m.log_time, bytes(m.data)) for _s, c, m in reader.iter_messages(log_time_order=False)]
    with Reader(bag) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        ours = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert sorted(ours) == sorted(seeking)
    for topic, _t, data in seeking:  # every message decodes
        STORE.deserialize_cdr(data, types[topic])
    return seeking


def _bringup(runs: Path, name: str, *args: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "auv_bringup.bringup", "--runs-dir", str(runs), "--name", name,
           "--no-progress", "--no-report", *args]
    return subprocess.Popen(cmd, env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _chunks(mcap: Path) -> int:
    return recover_bag.read_stream(mcap).chunks if mcap.is_file() else 0


def _recover(run_dir: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "auv_bringup.recover_bag", str(run_dir)],
                          env=ros_environment(), capture_output=True, text=True, timeout=120)


def _check_recovered(run_dir: Path, reference: list, at_least_ns: int) -> dict:
    """The recovered bag: ordered, equal to the reference as far as both go, every topic; its summary."""
    messages = _read(run_dir / "bag")
    end = max(t for _c, t, _d in messages)
    assert end >= at_least_ns
    times = [t for _c, t, _d in messages]
    assert times == sorted(times), "the recovered bag is out of log-time order"
    cut = min(end - end % 1_000_000_000, COMPARED_NS)  # whole seconds: every message of them is in
    ours = [m for m in messages if m[1] < cut]
    theirs = [m for m in reference if m[1] < cut]
    assert {m[0] for m in ours} == {m[0] for m in theirs}
    assert ours == theirs, "the recovered messages differ from the finished run's"
    summary = yaml.safe_load((run_dir / "summary.yaml").read_text())
    assert summary["recovered"] is True and summary["ok"] is False
    assert summary["error"].startswith("recovered after ")
    assert abs(summary["sim_time"] - end / 1e9) < 0.2
    return summary


@pytest.mark.parametrize("engine", ["processes", "batch"])
def test_sigkilled_bringup_leaves_a_bag_recover_bag_rebuilds(tmp_path, reference, engine):
    proc = _bringup(tmp_path, "killed", "--engine", engine, "--sim-time", "600")
    run_dir = tmp_path / "killed"
    mcap = run_dir / "bag" / "bag.mcap"
    try:
        deadline = time.monotonic() + 180
        while _chunks(mcap) < 6 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()[1]
        assert _chunks(mcap) >= 6, "the bag never got 6 s in it"
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert not (run_dir / "bag" / "metadata.yaml").exists() and not (run_dir / "summary.yaml").exists()
    time.sleep(1.0)  # the children go with bringup (PR_SET_PDEATHSIG); nothing writes the bag any more
    result = _recover(run_dir)
    assert result.returncode == 0, result.stderr
    assert "recovered" in result.stdout and result.stderr == ""
    summary = _check_recovered(run_dir, reference, at_least_ns=5_000_000_000)
    assert summary["mission_status"] == "active"
    assert (run_dir / "bag" / "bag.mcap.torn").is_file()


@pytest.fixture
def small_disk(tmp_path):
    """A 2 MiB tmpfs (root only); unmounted at teardown."""
    mount = tmp_path / "disk"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)], capture_output=True,
                          text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs for a full disk (needs root): {done.stderr.strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)


@pytest.mark.parametrize("engine", ["batch", "processes"])
def test_disk_full_stops_the_run_with_one_line_and_leaves_the_bag_recoverable(tmp_path, small_disk, reference,
                                                                             engine):
    proc = _bringup(small_disk, "full", "--engine", engine, "--sim-time", "120")
    try:
        _out, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 1, err
    assert "Traceback" not in err
    failure = [line for line in err.splitlines() if "recording failed" in line]
    assert len(failure) == 1, err
    assert failure[0].startswith("bringup: recording failed: no space left on device (bag.mcap)"), err
    assert "auv bag recover" in failure[0]
    summary = small_disk / "full" / "summary.yaml"  # written if it fitted, never left torn
    assert not summary.exists() or yaml.safe_load(summary.read_text())["recording_failed"].startswith("no space")
    assert summary.exists() or "summary not written: no space left on device (summary.yaml)" in failure[0]
    copy = tmp_path / "full"
    shutil.copytree(small_disk / "full", copy, symlinks=True)  # room to rebuild it
    result = _recover(copy)
    assert result.returncode == 0, result.stderr
    _check_recovered(copy, reference, at_least_ns=10_000_000_000)


def test_read_only_mid_run_stops_the_run_writes_the_summary_and_keeps_the_bag(tmp_path, reference, monkeypatch,
                                                                              capsys):
    """The OSError a remount read-only gives, injected into the bag's writes once it holds ~8 s."""
    import auv_bringup.bringup as bringup
    write = bag_storage.DurableFile.write

    def read_only(self, data):  # noqa: ANN001, ANN202
        if self.tell() > 500_000:
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(self.path))
        return write(self, data)

    monkeypatch.setattr(bag_storage.DurableFile, "write", read_only)
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        code = bringup.main(["--runs-dir", str(tmp_path), "--name", "ro", "--no-progress", "--no-report",
                             "--engine", "batch", "--sim-time", "60"])
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
    err = capsys.readouterr().err
    assert code == 1, err
    failure = [line for line in err.splitlines() if "recording failed" in line]
    assert failure and failure[0].startswith("bringup: recording failed: read-only file system (bag.mcap)"), err
    summary = yaml.safe_load((tmp_path / "ro" / "summary.yaml").read_text())
    assert summary["ok"] is False and summary["error"] == "recording failed: read-only file system (bag.mcap)"
    assert summary["recording_failed"] == "read-only file system (bag.mcap)"
    monkeypatch.undo()
    assert recover_bag.main([str(tmp_path / "ro")]) == 0
    recovered = _check_recovered(tmp_path / "ro", reference, at_least_ns=5_000_000_000)
    assert recovered["engine"] == "batch"  # the failed run's summary, completed with the figures


def test_a_bag_that_cannot_be_created_stops_the_run_before_release(tmp_path, monkeypatch, capsys):
    """The file system turns read-only between the checks and the recorder's start: exit 1, one line."""
    import auv_bringup.bringup as bringup
    def read_only(self, path):  # noqa: ANN001, ANN202
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path))

    monkeypatch.setattr(bag_storage.DurableFile, "__init__", read_only)
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        code = bringup.main(["--runs-dir", str(tmp_path), "--name", "ro", "--no-progress", "--no-report",
                             "--engine", "batch", "--sim-time", "5"])
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
    err = capsys.readouterr().err
    assert code == 1, err
    assert "bringup: recording failed: read-only file system (bag.mcap)" in err.splitlines(), err
    assert "Traceback" not in err
    summary = yaml.safe_load((tmp_path / "ro" / "summary.yaml").read_text())
    assert summary["error"] == "recording failed: read-only file system (bag.mcap)" and summary["ok"] is False
