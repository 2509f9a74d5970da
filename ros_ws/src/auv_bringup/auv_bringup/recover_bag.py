#!/usr/bin/env python3
"""Rebuild the bag of a run that did not finish (bringup SIGKILLed, a power cut, a full disk).

    python -m auv_bringup.recover_bag RUN_DIR

What the killed recorder left in RUN_DIR/bag/bag.mcap (no metadata.yaml, no summary section, maybe
a torn last record) is read as a stream of complete records: every schema, channel and message up
to the last complete chunk (its CRC checked when it has one); a torn or corrupt tail is dropped.
From those a finalised bag is written with the recorder's own writer (bag.mcap + metadata.yaml,
readable by rosbags, the mcap seeking reader and Foxglove); the file as the run left it is kept as
bag/bag.mcap.torn. summary.yaml gets the run's figures from the recovered bag
(auv_bringup.run_report.analyse_bag), `recovered: true` and `error: "recovered after ..."`
(the summary a failed run wrote is kept and completed; fleet runs get the message counts only).

Exit status: 0 recovered (or the bag was finalised already), 1 nothing recoverable (not one
complete chunk), 2 bad input (one line naming the path).
"""

from __future__ import annotations

import argparse
import os
import shutil
import struct
import sys
import zlib
from dataclasses import dataclass, field
from pathlib import Path

MAGIC = b"\x89MCAP0\r\n"
OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_DATA_END = 0x02, 0x03, 0x04, 0x05, 0x06, 0x0F
TORN_SUFFIX = ".torn"


class BadInputError(Exception):
    """RUN_DIR is not a run folder with a bag to recover."""


@dataclass
class Recovered:
    """What the stream held, in file order."""

    schemas: dict[int, tuple[str, str, str]] = field(default_factory=dict)  # id -> (name, encoding, text)
    channels: dict[int, tuple[int, str, str, dict[str, str]]] = field(default_factory=dict)  # id -> schema, topic..
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)  # (channel id, log time, data)
    chunks: int = 0
    good_bytes: int = 0  # where the last complete record ends
    file_bytes: int = 0
    stopped: str = "end of file"  # why reading stopped


class _TornError(Exception):
    pass


def _string(body: memoryview, at: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", body, at)
    if at + 4 + n > len(body):
        raise _TornError("a string runs past its record")
    return bytes(body[at + 4:at + 4 + n]).decode(), at + 4 + n


def _records(data: memoryview, at: int, end: int):  # noqa: ANN202 - (opcode, body, end offset)
    """Complete records of data[at:end]; raises _TornError at the first that is not."""
    while at < end:
        if end - at < 9:
            raise _TornError(f"a record header torn at byte {at}")
        op, length = data[at], struct.unpack_from("<Q", data, at + 1)[0]
        if length > end - at - 9:
            raise _TornError(f"a record (opcode 0x{op:02x}) torn at byte {at}")
        yield op, data[at + 9:at + 9 + length], at + 9 + length
        at += 9 + length


def _decompress(compression: str, payload: bytes, size: int) -> bytes:
    if compression == "":
        return payload
    if compression == "zstd":
        try:
            from compression import zstd
        except ImportError:
            from backports import zstd
        return zstd.decompress(payload)
    if compression == "lz4":
        from lz4.frame import decompress

        return decompress(payload)
    raise _TornError(f"a chunk compressed with unknown {compression!r}")


def _inner(rec: Recovered, op: int, body: memoryview, pending: list) -> None:
    """A schema, channel or message record (at top level or in a chunk); others are skipped."""
    if op == OP_SCHEMA:
        (sid,) = struct.unpack_from("<H", body, 0)
        name, at = _string(body, 2)
        encoding, at = _string(body, at)
        (n,) = struct.unpack_from("<I", body, at)
        rec.schemas.setdefault(sid, (name, encoding, bytes(body[at + 4:at + 4 + n]).decode()))
    elif op == OP_CHANNEL:
        cid, sid = struct.unpack_from("<HH", body, 0)
        topic, at = _string(body, 4)
        encoding, at = _string(body, at)
        (n,) = struct.unpack_from("<I", body, at)
        at, end, metadata = at + 4, at + 4 + n, {}
        while at < end:
            key, at = _string(body, at)
            metadata[key], at = _string(body, at)
        rec.channels.setdefault(cid, (sid, topic, encoding, metadata))
    elif op == OP_MESSAGE:
        cid, _seq, log_time, _publish = struct.unpack_from("<HIQQ", body, 0)
        if cid not in rec.channels:
            raise _TornError(f"a message on unknown channel {cid}")
        pending.append((cid, log_time, bytes(body[22:])))


def read_stream(path: Path) -> Recovered:
    """Every complete record of an MCAP file, the torn or corrupt tail dropped."""
    rec = Recovered()
    data = memoryview(path.read_bytes())
    rec.file_bytes = len(data)
    if bytes(data[:8]) != MAGIC:
        rec.stopped = "no MCAP header" if len(data) else "an empty file"
        return rec
    rec.good_bytes = 8
    try:
        for op, body, end in _records(data, 8, len(data)):
            if op in (OP_FOOTER, OP_DATA_END):
                rec.good_bytes = end
                rec.stopped = "the data end"
                break
            pending: list = []
            if op == OP_CHUNK:
                _start, _end, size, crc = struct.unpack_from("<QQQI", body, 0)
                compression, at = _string(body, 28)
                (n,) = struct.unpack_from("<Q", body, at)
                if at + 8 + n > len(body):
                    raise _TornError("a chunk's records run past it")
                records = _decompress(compression, bytes(body[at + 8:at + 8 + n]), size)
                if len(records) != size or (crc and zlib.crc32(records) != crc):
                    raise _TornError(f"a corrupt chunk (CRC or size) at byte {end - len(body) - 9}")
                for inner_op, inner_body, _e in _records(memoryview(records), 0, len(records)):
                    _inner(rec, inner_op, inner_body, pending)
                rec.chunks += 1
            else:
                _inner(rec, op, body, pending)
            rec.messages.extend(pending)  # a chunk counts whole or not at all
            rec.good_bytes = end
    except (_TornError, struct.error, UnicodeDecodeError, ValueError) as exc:
        rec.stopped = str(exc) if isinstance(exc, _TornError) else f"a malformed record after byte {rec.good_bytes}"
    return rec


def _typestore(rec: Recovered):  # noqa: ANN202 - a rosbags Typestore knowing every recorded type
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    for name, encoding, text in rec.schemas.values():
        if name in store.fielddefs or encoding != "ros2msg":
            continue
        parts = [(name, text)]  # a ros2msg schema: the type, then '====\nMSG: <dependency>' sections
        sections = text.split("\n" + "=" * 80 + "\n")
        if len(sections) > 1:
            parts = [(name, sections[0])] + [
                (s.split("\n", 1)[0].removeprefix("MSG: ").strip(), s.split("\n", 1)[1] if "\n" in s else "")
                for s in sections[1:]]
        types: dict = {}
        for typename, definition in parts:
            full = typename if "/msg/" in typename else typename.replace("/", "/msg/", 1)
            if full not in store.fielddefs:
                types.update(get_types_from_msg(definition, full))
        store.register(types)
    return store


def write_bag(rec: Recovered, bag_dir: Path) -> None:
    """A finalised bag (the recorder's writer) from the recovered records."""
    import yaml
    from rosbags.rosbag2.metadata import parse_qos

    from auv_common.ros.bag_storage import BagWriter

    store = _typestore(rec)
    writer = BagWriter(bag_dir)
    writer.open()
    connections = {}
    try:
        for cid in sorted(rec.channels):
            sid, topic, encoding, metadata = rec.channels[cid]
            type_name, _enc, text = rec.schemas[sid]
            qos = parse_qos(yaml.safe_load(metadata.get("offered_qos_profiles", "")) or [])
            connections[cid] = writer.add_connection(topic, type_name, msgdef=text, rihs01=store.hash_rihs01(type_name),
                                                     serialization_format=encoding, offered_qos_profiles=qos)
        for cid, log_time, data in rec.messages:
            writer.write(connections[cid], log_time, data)
    except BaseException:
        writer.abort()
        raise
    writer.close()


def _summary(run_dir: Path, bag_dir: Path, rec: Recovered, cause: str) -> dict:
    import yaml

    from auv_bringup.run_report import analyse_bag, bag_namespaces

    path = run_dir / "summary.yaml"
    summary: dict = {}
    if path.is_file():
        try:
            summary = yaml.safe_load(path.read_text()) or {}
        except (OSError, yaml.YAMLError, UnicodeDecodeError):
            summary = {}
    summary.setdefault("run", run_dir.name)
    mission_file = run_dir / "config" / "mission.yaml"
    namespaces = bag_namespaces(bag_dir)
    if mission_file.is_file() and len(namespaces) == 1:
        from auv_guidance.mission import load_mission

        summary.update(analyse_bag(bag_dir, load_mission(mission_file), namespace=namespaces[0]))
    else:
        from auv_common.bag import message_counts

        summary["message_counts"] = message_counts(bag_dir)
    summary["bag"] = str(bag_dir)
    summary["ok"] = False
    summary["recovered"] = True
    summary["error"] = cause
    summary["recovered_messages"] = len(rec.messages)
    summary["recovered_up_to"] = round(max((t for _c, t, _d in rec.messages), default=0) / 1e9, 3)
    path.write_text(yaml.safe_dump(summary, sort_keys=False))
    return summary


def recover(run_dir: Path) -> tuple[int, str]:
    """(exit status, one line for the user)."""
    from rosbags.rosbag2 import Reader

    if not run_dir.is_dir():
        raise BadInputError(f"{run_dir}: not a run folder")
    bag_dir = run_dir / "bag"
    mcap = bag_dir / "bag.mcap"
    torn = bag_dir / ("bag.mcap" + TORN_SUFFIX)
    if (bag_dir / "metadata.yaml").is_file() and mcap.is_file():
        try:
            with Reader(bag_dir):
                pass
        except Exception as exc:  # noqa: BLE001 - any reader problem: recover from the file itself
            del exc
        else:
            return 0, f"{bag_dir} is finalised already; nothing to recover"
    source = torn if torn.is_file() and not mcap.is_file() else mcap
    if not source.is_file():
        raise BadInputError(f"{mcap}: no bag to recover")
    rec = read_stream(source)
    if not rec.messages:
        return 1, (f"{source}: nothing recoverable ({rec.file_bytes} bytes, no complete chunk; "
                   f"reading stopped at {rec.stopped})")
    if source == mcap:
        os.replace(mcap, torn)
    (bag_dir / "metadata.yaml").unlink(missing_ok=True)
    scratch = run_dir / ".recovering"
    if scratch.exists():
        shutil.rmtree(scratch)
    write_bag(rec, scratch / "bag")  # the recorder's writer: bag.mcap + a metadata.yaml naming it
    for name in ("bag.mcap", "metadata.yaml"):
        os.replace(scratch / "bag" / name, bag_dir / name)
    shutil.rmtree(scratch)
    up_to = max(t for _c, t, _d in rec.messages) / 1e9
    summary = _summary(run_dir, bag_dir, rec, cause=f"recovered after the run stopped unfinished: {len(rec.messages)} "
                       f"messages up to sim time {up_to:.3f} s ({rec.file_bytes - rec.good_bytes} bytes of torn tail "
                       f"dropped)")
    return 0, (f"{len(rec.messages)} messages in {rec.chunks} chunks up to sim time {up_to:.3f} s recovered into "
               f"{bag_dir} (the original kept as {torn.name}); summary in {run_dir / 'summary.yaml'} "
               f"(mission {summary.get('mission_status', 'unknown')})")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", help="the run folder (runs/<name>/) whose bag/ is to be recovered")
    args = parser.parse_args(argv)
    try:
        code, line = recover(Path(args.run_dir))
    except BadInputError as exc:
        print(f"recover_bag: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"recover_bag: {exc.filename or args.run_dir}: {(exc.strerror or str(exc)).lower()}", file=sys.stderr)
        return 2 if code_for_input(exc) else 1
    print(f"recover_bag: {line}", file=sys.stderr if code else sys.stdout)
    return code


def code_for_input(exc: OSError) -> bool:
    """An OSError about reading the input (missing, permission) rather than writing the result."""
    import errno

    return exc.errno in (errno.ENOENT, errno.EACCES, errno.ENOTDIR, errno.EISDIR)


if __name__ == "__main__":
    raise SystemExit(main())
