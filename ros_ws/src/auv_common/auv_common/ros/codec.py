"""The generated CDR codecs on DDS endpoints: publish written bytes, take bytes and read them.

rclpy converts a Python message to C and back on every publish and take, by the message classes'
constructors and properties; the generated writer and reader (auv_common.ros.cdr_writer,
auv_common.ros.cdr_reader) do the same work in a fraction of the time and give the same bytes and the
same objects (tests/test_cdr_writer.py, tests/test_cdr_reader.py). GraphNode applies them to every DDS
publisher and subscription of a type they cover; `AUV_CDR_CODEC=0` in the environment turns them off
(rclpy's conversions then, as before).
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable

from auv_common.ros import cdr_reader, cdr_writer


def enabled() -> bool:
    return os.environ.get("AUV_CDR_CODEC", "1") != "0"


def publish_serialized(publisher, msg_type: type) -> None:  # noqa: ANN001 - an rclpy Publisher
    """`publisher.publish(msg)` publishes the written CDR bytes of a `msg_type` message (rclpy's publish of
    serialized bytes); bytes and messages of other types go to rclpy's publish as before."""
    writer = cdr_writer.writer_for(msg_type)
    if writer is None:
        return
    publish = publisher.publish

    def publish_written(msg) -> None:  # noqa: ANN001
        publish(writer(msg) if type(msg) is msg_type else msg)

    publisher.publish = publish_written


def readable(msg_type: type, callback: Callable) -> bool:
    """The reader covers the type and the callback is a plain function of the message alone (not of its
    info too, not a coroutine, which the executor must await)."""
    if inspect.iscoroutinefunction(callback):
        return False
    try:
        inspect.signature(callback).bind(object())
    except (TypeError, ValueError):
        return False
    return cdr_reader.reader_for(msg_type) is not None


def reading(callback: Callable, msg_type: type) -> Callable:
    """The callback of a raw subscription whose bytes are read into a `msg_type` message first. Takes
    through auv_common.ros.publisher_filter give the message already; any other executor gives bytes."""

    def on_message(msg) -> None:  # noqa: ANN001
        callback(cdr_reader.read(msg, msg_type) if isinstance(msg, bytes) else msg)

    return on_message
