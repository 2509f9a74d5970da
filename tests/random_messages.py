"""Random rclpy messages of the graph's types, every field filled (for the CDR codec tests).

Random lengths for strings and sequences (empty ones included), non-ASCII text, integers over
their whole range, doubles over many magnitudes.
"""

from __future__ import annotations

import array
import random

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rcl_interfaces.msg import ParameterEvent
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState, NavSatFix
from std_msgs.msg import Bool, ByteMultiArray, Empty, Float64MultiArray, String, UInt8MultiArray
from visualization_msgs.msg import Marker, MarkerArray

from auv_common.ros.cdr_writer import PRIMITIVES, _is_string, _parse, message_type

# every type the graph records, and types with the field kinds those lack (bool, octet, uint8 sequences,
# sequences of 4-byte-aligned messages, empty messages, parameter values of every kind)
TYPES = [Odometry, Path, Imu, JointState, FluidPressure, NavSatFix, TwistWithCovarianceStamped, WrenchStamped,
         PoseWithCovarianceStamped, DiagnosticArray, Clock, MarkerArray, Marker, Empty, String, Bool,
         Float64MultiArray, ByteMultiArray, UInt8MultiArray, ParameterEvent]
TEXT = "abz_/ é°ß"


def type_name(cls: type) -> str:
    package, kind = cls.__module__.split(".")[:2]
    return f"{package}/{kind}/{cls.__name__}"


def random_value(rng: random.Random, field_type: str):  # noqa: ANN202 - any field value
    kind, element, count = _parse(field_type)

    def one():  # noqa: ANN202
        if element in PRIMITIVES:
            if element == "boolean":
                return rng.random() < 0.5
            if element == "octet":
                return bytes([rng.randrange(256)])
            if element == "double":
                return rng.uniform(-1e6, 1e6) * 10.0 ** rng.randrange(-5, 5)
            if element == "float":
                return float(np.float32(rng.uniform(-1e3, 1e3)))
            bits = 8 * PRIMITIVES[element][1]
            low = -(2 ** (bits - 1)) if element.startswith("int") else 0
            return rng.randrange(low, low + 2**bits)
        if _is_string(element):
            return "".join(rng.choice(TEXT) for _ in range(rng.randrange(0, 12)))
        return random_message(rng, message_type(element))

    if kind == "one":
        return one()
    return [one() for _ in range(count if count is not None else rng.randrange(0, 5))]


def random_message(rng: random.Random, cls: type):  # noqa: ANN202
    msg = cls()
    for field, field_type in cls.get_fields_and_field_types().items():
        setattr(msg, field, random_value(rng, field_type))
    return msg


def difference(a: object, b: object, path: str = "msg") -> str | None:
    """Where two decoded values differ in value or representation (None: nowhere)."""
    if type(a) is not type(b):
        return f"{path}: {type(a).__name__} vs {type(b).__name__}"
    if hasattr(type(a), "get_fields_and_field_types"):
        if a._check_fields != b._check_fields:
            return f"{path}._check_fields"
        for field in type(a).get_fields_and_field_types():
            found = difference(getattr(a, field), getattr(b, field), f"{path}.{field}")
            if found:
                return found
        return None
    if isinstance(a, np.ndarray):
        alike = (a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
                 and a.flags.writeable == b.flags.writeable and a.flags.owndata == b.flags.owndata)
        return None if alike else f"{path}: array {a!r} vs {b!r}"
    if isinstance(a, array.array):
        return None if a.typecode == b.typecode and a == b else f"{path}: {a!r} vs {b!r}"
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} vs {len(b)} items"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            found = difference(x, y, f"{path}[{i}]")
            if found:
                return found
        return None
    return None if a == b else f"{path}: {a!r} vs {b!r}"
