"""Taking one message from a DDS subscription together with the GID of the publisher that sent it.

rclpy (Jazzy, 7.1) hands a subscription's message info without the writer's GID (only timestamps and
sequence numbers), but rcl has it: `rcl_take` and `rcl_take_serialized_message` fill an
`rmw_message_info_t` whose `publisher_gid` is the writer's GID, the same 16 bytes
`get_publishers_info_by_topic` gives as a publisher's `endpoint_gid` (rmw_fastrtps: the writer's
GUID). This module calls them through ctypes on the rcl the rclpy extension already loaded (the
subscription's `handle.pointer` is its `rcl_subscription_t *`), exactly as rclpy's own take does:
* typed: the message type's own C functions (the capsules rosidl gives its class: create,
  convert to Python, destroy) around `rcl_take`, so the message is the one `take_message` gives;
* raw: `rcl_take_serialized_message` into one buffer per thread that rmw grows as needed, the CDR
  bytes rclpy's raw take gives.

Struct layouts are Jazzy's (rmw/types.h, RMW_GID_STORAGE_SIZE 16); tests/test_publisher_allow_list.py
checks the GIDs taken here against the endpoint info of two known publishers.
"""

from __future__ import annotations

import ctypes
import sys
import threading
from pathlib import Path

from rclpy.type_support import check_for_type_support

from auv_common.ros import cdr_reader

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


class ErrorString(ctypes.Structure):  # rcutils_error_string_t
    _fields_ = [("text", ctypes.c_char * 1024)]


def _library(name: str, kind: type = ctypes.CDLL) -> ctypes.CDLL:
    """The copy rclpy's extension loaded (dlopen by soname finds it), else the venv's own."""
    try:
        return kind(name)
    except OSError:
        return kind(str(Path(sys.prefix) / "lib" / name))


def _bind() -> tuple:
    from rclpy.impl.implementation_singleton import rclpy_implementation  # noqa: F401 - loads rcl

    rcutils = _library("librcutils.so")
    # The takes keep the GIL (a take never blocks) and have no argtypes: every argument is passed as a
    # ready ctypes object (c_void_p, byref), which halves the cost of a call that finds nothing.
    rcl = _library("librcl.so", ctypes.PyDLL)
    take, take_typed = rcl.rcl_take_serialized_message, rcl.rcl_take
    take.restype = take_typed.restype = ctypes.c_int32
    allocator = rcutils.rcutils_get_default_allocator
    allocator.argtypes = []
    allocator.restype = RcutilsAllocator
    init = rcutils.rcutils_uint8_array_init
    init.argtypes = [ctypes.POINTER(SerializedMessage), ctypes.c_size_t, ctypes.POINTER(RcutilsAllocator)]
    init.restype = ctypes.c_int32
    error = rcutils.rcutils_get_error_string
    error.argtypes, error.restype = [], ErrorString
    reset = rcutils.rcutils_reset_error
    return take, allocator, init, error, reset, take_typed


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


def _buffers() -> tuple:
    """This thread's serialized-message buffer and message info, and references to them (kept for the
    thread's life)."""
    buffers = getattr(_local, "buffers", None)
    if buffers is None:
        _take, allocator, init, _error, _reset, _take_typed = _functions()
        message, alloc = SerializedMessage(), allocator()
        if init(ctypes.byref(message), INITIAL_CAPACITY, ctypes.byref(alloc)) != RCL_RET_OK:
            raise MemoryError("rcutils_uint8_array_init failed")
        info = RmwMessageInfo()
        buffers = _local.buffers = (message, info, ctypes.byref(message), ctypes.byref(info))
    return buffers


# The C functions of a message type, from the capsules rosidl puts on its class.
_CREATE = ctypes.CFUNCTYPE(ctypes.c_void_p)
_DESTROY = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
_TO_PY = ctypes.PYFUNCTYPE(ctypes.c_void_p, ctypes.c_void_p)  # Python C API: called with the GIL held
_capsule = ctypes.pythonapi.PyCapsule_GetPointer
_capsule.argtypes, _capsule.restype = [ctypes.py_object, ctypes.c_char_p], ctypes.c_void_p
_decref = ctypes.pythonapi.Py_DecRef
_decref.argtypes, _decref.restype = [ctypes.c_void_p], None
_types: dict[type, tuple] = {}


def _message_functions(msg_type: type) -> tuple:
    functions = _types.get(msg_type)
    if functions is None:
        check_for_type_support(msg_type)
        meta = type(msg_type)
        functions = _types[msg_type] = (_CREATE(_capsule(meta._CREATE_ROS_MESSAGE, None)),
                                        _TO_PY(_capsule(meta._CONVERT_TO_PY, None)),
                                        _DESTROY(_capsule(meta._DESTROY_ROS_MESSAGE, None)))
    return functions


def _raise(ret: int, what: str) -> None:
    _take, _allocator, _init, error, reset, _take_typed = _functions()
    text = error().text.decode(errors="replace")
    reset()
    raise RuntimeError(f"{what} failed ({ret}): {text}")


def _message_info(info: RmwMessageInfo) -> dict:
    return {"source_timestamp": info.source_timestamp, "received_timestamp": info.received_timestamp,
            "publication_sequence_number": info.publication_sequence_number,
            "reception_sequence_number": info.reception_sequence_number}


def handle_pointer(subscription) -> ctypes.c_void_p:  # noqa: ANN001
    """The subscription's `rcl_subscription_t *` as the takes want it (valid while the handle lives)."""
    return ctypes.c_void_p(subscription.handle.pointer)


def take_with_gid(subscription, pointer: ctypes.c_void_p | None = None) -> tuple[object, bytes, dict] | None:  # noqa: ANN001
    """(message, publisher GID, message info) of the oldest queued message, or None when nothing is
    queued: the message and info as `handle.take_message(msg_type, raw)` gives them (CDR bytes for a
    raw subscription, unless GraphNode made it raw for speed: then the message read from them by
    auv_common.ros.cdr_reader). The caller holds the subscription's handle (`with subscription.handle:`);
    `pointer` is its `handle_pointer` if the caller keeps it."""
    take, _allocator, _init, _error, _reset, take_typed = _bound or _functions()
    message, info, message_ref, info_ref = getattr(_local, "buffers", None) or _buffers()
    if pointer is None:
        pointer = handle_pointer(subscription)
    if subscription.raw:
        ret = take(pointer, message_ref, info_ref, None)
        if ret == RCL_RET_OK:
            data = ctypes.string_at(message.buffer, message.buffer_length)
            cls = getattr(subscription, "_cdr_type", None)
            return (data if cls is None else cdr_reader.read(data, cls), bytes(info.publisher_gid.data),
                    _message_info(info))
        what = "rcl_take_serialized_message"
    else:
        create, to_py, destroy = _message_functions(subscription.msg_type)
        ros_message = create()
        if not ros_message:
            raise MemoryError(f"could not create a {subscription.msg_type.__name__} message")
        try:
            ret = take_typed(pointer, ctypes.c_void_p(ros_message), info_ref, None)
            if ret == RCL_RET_OK:
                pointer = to_py(ros_message)
                if not pointer:
                    raise RuntimeError(f"could not convert a taken {subscription.msg_type.__name__} to Python")
                taken = ctypes.cast(pointer, ctypes.py_object).value  # a reference of our own ...
                _decref(pointer)  # ... so the one convert_to_py returned is given back
                return taken, bytes(info.publisher_gid.data), _message_info(info)
        finally:
            destroy(ros_message)
        what = "rcl_take"
    if ret == RCL_RET_SUBSCRIPTION_TAKE_FAILED:  # nothing queued (rcl sets no error for it)
        return None
    _raise(ret, what)
    return None


def gid_text(gid: bytes | list[int]) -> str:
    """A GID as the dotted hex ROS 2 tools print ('01.0f.2a....')."""
    return ".".join(f"{b:02x}" for b in bytes(gid)[:RMW_GID_STORAGE_SIZE])
