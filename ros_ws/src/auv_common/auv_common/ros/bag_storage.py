"""A rosbags MCAP writer that leaves a recoverable bag behind a SIGKILL or a power cut.

rosbags' McapWriter buffers a whole chunk (1 MiB, ~15 s of a run) in memory and writes the file
through Python's buffered I/O: a SIGKILLed bringup left a bag with no complete chunk, often a
0-byte bag.mcap, and never a summary section, so the seeking readers refused it.
`DurableMcapWriter` changes only when bytes reach the disk, and where chunks end:

* the file is written unbuffered (every record is in the OS as soon as it is complete), so a
  SIGKILL loses at most the chunk still being filled;
* a chunk also ends when a message's log time reaches the next whole CHUNK_NS (1 s of sim time),
  so that chunk holds at most a second; the boundary depends on the written messages only, so
  same-seed bags stay byte-identical between runs and engines (every engine records with this);
* fsync after a chunk when FSYNC_INTERVAL_S wall seconds passed since the last one, and at close
  (the bag folder and its parent once, when the file is created): a power cut loses at most that.

`python -m auv_bringup.recover_bag` rebuilds a finalised bag from what a killed run left. An OSError while
writing names the file (`exc.filename`), so the recorder can say which file failed.
"""

from __future__ import annotations

import contextlib
import os
import struct
import time
from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionMode
from rosbags.rosbag2.storage_mcap import McapWriter

# An MCAP Message record's head: opcode, record length, channel id, sequence, log time, publish time.
_MESSAGE_RECORD = struct.Struct("<BQHIQQ")
_MESSAGE_FIXED = 2 + 4 + 8 + 8  # the record's bytes before the payload (after opcode and length)
MCAP_CHUNK_BYTES = 2**20  # McapWriter ends a chunk past 1 MiB
CHUNK_NS = 1_000_000_000  # a chunk ends where a message's log time crosses a whole second
FSYNC_INTERVAL_S = 2.0


class DurableFile:
    """The part of a binary file McapWriter uses (write, tell, close): unbuffered, appending, with fsync."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        self._position = os.fstat(self._fd).st_size
        self._last_sync = time.monotonic()

    def _failed(self, exc: OSError) -> OSError:
        return OSError(exc.errno, exc.strerror, str(self.path))

    def write(self, data) -> int:  # noqa: ANN001 - bytes, bytearray or memoryview
        view = memoryview(data).cast("B")
        done = 0
        try:
            while done < len(view):
                done += os.write(self._fd, view[done:])
        except OSError as exc:
            raise self._failed(exc) from exc
        finally:
            self._position += done
        return done

    def tell(self) -> int:
        return self._position

    def sync(self, every: float = 0.0) -> None:
        """fsync, unless the last one is less than `every` wall seconds ago."""
        if time.monotonic() - self._last_sync < every:
            return
        try:
            os.fsync(self._fd)
        except OSError as exc:
            raise self._failed(exc) from exc
        self._last_sync = time.monotonic()

    def close(self) -> None:
        if self._fd < 0:
            return
        fd, self._fd = self._fd, -1
        try:
            os.fsync(fd)
        except OSError as exc:
            raise self._failed(exc) from exc
        finally:
            os.close(fd)

    def abandon(self) -> None:
        """Close without fsync and without raising (after a failed write)."""
        if self._fd >= 0:
            fd, self._fd = self._fd, -1
            with contextlib.suppress(OSError):
                os.close(fd)


def _sync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


class DurableMcapWriter(McapWriter):
    """McapWriter writing unbuffered, ending a chunk every CHUNK_NS of log time, fsyncing at intervals."""

    def __init__(self, path: Path, compression) -> None:  # noqa: ANN001 - rosbags' CompressionMode
        super().__init__(path, compression)  # creates the file, the MCAP header in a write buffer
        try:
            self.bio.close()  # the header on disk, then the same file unbuffered
        except OSError as exc:
            raise OSError(exc.errno, exc.strerror, str(self.path)) from exc
        self.bio = self.durable = DurableFile(self.path)
        _sync_dir(path)
        _sync_dir(path.parent)
        self._chunk_until = -1

    def write(self, connection, timestamp: int, data) -> None:  # noqa: ANN001
        if self.chunk.msgs and timestamp >= self._chunk_until:
            self.close_chunk()
        chunk = self.chunk
        if not chunk.msgs:
            self._chunk_until = (timestamp // CHUNK_NS + 1) * CHUNK_NS
        # McapWriter.write, the same bytes: the Message record (opcode 0x05, length, channel id, sequence 0,
        # log and publish time) packed at once instead of five writes into a BytesIO copied into the chunk.
        self.message_start_time = min(timestamp, self.message_start_time)
        self.message_end_time = max(timestamp, self.message_end_time)
        self.channel_stats[connection.id] += 1
        chunk.message_start_time = min(timestamp, chunk.message_start_time)
        chunk.message_end_time = max(timestamp, chunk.message_end_time)
        bio = chunk.bio
        chunk.msgs[connection.id].append((timestamp, bio.tell()))
        bio.write(_MESSAGE_RECORD.pack(0x05, _MESSAGE_FIXED + len(data), connection.id, 0, timestamp, timestamp))
        bio.write(data)
        if bio.tell() > MCAP_CHUNK_BYTES:
            self.close_chunk()

    def close_chunk(self) -> None:
        super().close_chunk()
        self.durable.sync(every=FSYNC_INTERVAL_S)

    def abort(self) -> None:
        self.durable.abandon()


class BagWriter(Writer):
    """rosbags' Writer (MCAP, version 9) on DurableMcapWriter."""

    STORAGE_PLUGINS = {StoragePlugin.MCAP: DurableMcapWriter}  # noqa: RUF012 - rosbags' class attribute

    def __init__(self, path: Path) -> None:
        super().__init__(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._known: set[int] = set()  # ids of the connection objects added here

    def add_connection(self, *args, **kwargs):  # noqa: ANN002, ANN003, ANN201 - rosbags' signature
        connection = super().add_connection(*args, **kwargs)
        self._known.add(id(connection))
        return connection

    def write(self, connection, timestamp: int, data) -> None:  # noqa: ANN001
        """Writer.write without its check `connection in self.connections`, a dataclass comparison with
        every connection of the bag per message: a connection this writer added is known by identity."""
        if id(connection) not in self._known or self.compression_mode == CompressionMode.MESSAGE or not self.storage:
            super().write(connection, timestamp, data)
            return
        self.storage.write(connection, timestamp, data)
        self.counts[connection.id] += 1
        self.min_timestamp = min(timestamp, self.min_timestamp)
        self.max_timestamp = max(timestamp, self.max_timestamp)
