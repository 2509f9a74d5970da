"""Taking one message from a DDS subscription together with the GID of the publisher that sent it.

rclpy (Jazzy, 7.1) hands a subscription's message info without the writer's GID (only timestamps and
sequence numbers), but rcl has it: `rcl_take_serialized_message` fills an `rmw_message_info_t` whose
`publisher_gid` is the writer's GID, the same 16 bytes `get_publishers_info_by_topic` gives as a
publisher's `endpoint_gid` (rmw_fastrtps: the writer's GUID). This module calls it through ctypes on
the rcl the rclpy extension already loaded (the subscription's `handle.pointer` is its
`rcl_subscription_t *`), into one serialized-message buffer per thread that rmw grows as needed.
The payload is the CDR bytes rclpy's own raw take would give; a typed subscription deserializes
them with rclpy's serializer, so the message is the one `take_message` would have returned.

Struct layouts are Jazzy's (rmw/types.h, RMW_GID_STORAGE_SIZE 16); tests/test_publisher_allow_list.py
checks the GIDs taken here against the endpoint info of two known publishers.
"""

from __future__ import annotations

import ctypes
import sys
import threading
from pathlib import Path

from rclpy.serialization import deserialize_message

RMW_GID_STORAGE_SIZE = 16
RCL_RET_OK = 0
RCL_RET_SUBSCRIPTION_TAKE_FAILED = 401
INITIAL_CAPACITY = 4096  # bytes; rmw grows the buffer for a larger message


class RmwGid(ctypes.Structure):
    _fields_ = [("implementation_identifier", ctypes.c_char_p),
                ("data", ctypes.c_uint8 * RMW_GID_STORAGE_SIZE)]


class RmwMessageInfo(ctypes.Structure):
    _fields_ = [("source_timestamp", ctypes.c_int64),
                ("received_timestamp", ctypes.c_int64),
                ("publication_sequence_number", ctypes.c_uint64),
                ("reception_sequence_number", ctypes.c_uint64),
                ("publisher_gid", RmwGid),
                ("from_intra_process", ctypes.c_bool)]


class RcutilsAllocator(ctypes.Structure):
    _fields_ = [("allocate", ctypes.c_void_p), ("deallocate", ctypes.c_void_p),
                ("reallocate", ctypes.c_void_p), ("zero_allocate", ctypes.c_void_p), ("state", ctypes.c_void_p)]


class SerializedMessage(ctypes.Structure):  # rcutils_uint8_array_t
    _fields_ = [("buffer", ctypes.c_void_p), ("buffer_length", ctypes.c_size_t),
                ("buffer_capacity", ctypes.c_size_t), ("allocator", RcutilsAllocator)]


def _library(name: str) -> ctypes.CDLL:
    """The copy rclpy's extension loaded (dlopen by soname finds it), else the venv's own."""
    try:
        return ctypes.CDLL(name)
    except OSError:
        return ctypes.CDLL(str(Path(sys.prefix) / "lib" / name))


def _bind() -> tuple:
    from rclpy.impl.implementation_singleton import rclpy_implementation  # noqa: F401 - loads rcl

    rcl, rcutils = _library("librcl.so"), _library("librcutils.so")
    take = rcl.rcl_take_serialized_message
    take.argtypes = [ctypes.c_void_p, ctypes.POINTER(SerializedMessage), ctypes.POINTER(RmwMessageInfo),
                     ctypes.c_void_p]
    take.restype = ctypes.c_int32
    allocator = rcutils.rcutils_get_default_allocator
    allocator.argtypes = []
    allocator.restype = RcutilsAllocator
    init = rcutils.rcutils_uint8_array_init
    init.argtypes = [ctypes.POINTER(SerializedMessage), ctypes.c_size_t, ctypes.POINTER(RcutilsAllocator)]
    init.restype = ctypes.c_int32
    error = rcutils.rcutils_get_error_string
    error.restype = ctypes.c_char * 1024
    reset = rcutils.rcutils_reset_error
    return take, allocator, init, error, reset


_lock = threading.Lock()
_bound: tuple | None = None
_local = threading.local()


def _functions() -> tuple:
    global _bound
    if _bound is None:
        with _lock:
            if _bound is None:
                _bound = _bind()
    return _bound


def _buffers() -> tuple[SerializedMessage, RmwMessageInfo]:
    """This thread's serialized-message buffer and message info (kept for the thread's life)."""
    buffers = getattr(_local, "buffers", None)
    if buffers is None:
        _take, allocator, init, _error, _reset = _functions()
        message, alloc = SerializedMessage(), allocator()
        if init(ctypes.byref(message), INITIAL_CAPACITY, ctypes.byref(alloc)) != RCL_RET_OK:
            raise MemoryError("rcutils_uint8_array_init failed")
        buffers = _local.buffers = (message, RmwMessageInfo())
    return buffers


def take_with_gid(subscription) -> tuple[bytes, bytes, dict] | None:  # noqa: ANN001 - an rclpy Subscription
    """(CDR bytes, publisher GID, message info as rclpy gives it) of the oldest queued message, or None
    when nothing is queued.

    The caller holds the subscription's handle (`with subscription.handle:`), as rclpy's take does.
    """
    take, _allocator, _init, error, reset = _functions()
    message, info = _buffers()
    ret = take(subscription.handle.pointer, ctypes.byref(message), ctypes.byref(info), None)
    if ret == RCL_RET_SUBSCRIPTION_TAKE_FAILED:
        reset()
        return None
    if ret != RCL_RET_OK:
        text = error().value.decode(errors="replace")
        reset()
        raise RuntimeError(f"rcl_take_serialized_message failed ({ret}): {text}")
    data = ctypes.string_at(message.buffer, message.buffer_length)
    return data, bytes(info.publisher_gid.data), {
        "source_timestamp": info.source_timestamp, "received_timestamp": info.received_timestamp,
        "publication_sequence_number": info.publication_sequence_number,
        "reception_sequence_number": info.reception_sequence_number}


def decode(subscription, data: bytes) -> object:  # noqa: ANN001
    """What rclpy's take gives for these CDR bytes: the bytes themselves for a raw subscription."""
    return data if subscription.raw else deserialize_message(data, subscription.msg_type)


def gid_text(gid: bytes | list[int]) -> str:
    """A GID as the dotted hex ROS 2 tools print ('01.0f.2a....')."""
    return ".".join(f"{b:02x}" for b in bytes(gid)[:RMW_GID_STORAGE_SIZE])
