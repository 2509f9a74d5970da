"""The generated canonical-CDR writer gives exactly the bytes the recorder made of rclpy's serializer.

The reference is rclpy's own `serialize_message`, made canonical by the recorder's walk
(`auv_common.cdr_canonical`) and, independently, by a `rosbags` decode and re-encode. Every message
type the graph records is filled with random values in every field (random lengths for strings and
sequences, empty ones included, non-ASCII text, integers over their whole range), so a field out of
order, a padding gap missed or an element size wrong changes the bytes. The writer's bytes must also
decode with rclpy to the message written.
"""

from __future__ import annotations

import random

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState, NavSatFix
from std_msgs.msg import Bool, ByteMultiArray, Empty, Float64MultiArray, String, UInt8MultiArray
from visualization_msgs.msg import Marker, MarkerArray

from auv_common.cdr_canonical import canonical_cdr, compile_plan
from auv_common.ros.cdr_writer import PRIMITIVES, _is_string, _parse, canonical_bytes, message_type, writer_for

pytestmark = pytest.mark.unit

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
# every type the graph records, and types with the field kinds those lack (bool, octet, uint8 sequences,
# sequences of 4-byte-aligned messages, empty messages)
TYPES = [Odometry, Path, Imu, JointState, FluidPressure, NavSatFix, TwistWithCovarianceStamped, WrenchStamped,
         PoseWithCovarianceStamped, DiagnosticArray, Clock, MarkerArray, Marker, Empty, String, Bool,
         Float64MultiArray, ByteMultiArray, UInt8MultiArray]
TEXT = "abz_/ é°ß"


def _type_name(cls: type) -> str:
    package, kind = cls.__module__.split(".")[:2]
    return f"{package}/{kind}/{cls.__name__}"


def _random_value(rng: random.Random, field_type: str):  # noqa: ANN202 - any field value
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
        return _random_message(rng, message_type(element))

    if kind == "one":
        return one()
    return [one() for _ in range(count if count is not None else rng.randrange(0, 5))]


def _random_message(rng: random.Random, cls: type):  # noqa: ANN202
    msg = cls()
    for field, field_type in cls.get_fields_and_field_types().items():
        setattr(msg, field, _random_value(rng, field_type))
    return msg


@pytest.mark.parametrize("cls", TYPES, ids=_type_name)
def test_writer_equals_rclpy_made_canonical(cls: type) -> None:
    rng = random.Random(_type_name(cls))
    plan = compile_plan(TYPESTORE, _type_name(cls))
    writer = writer_for(cls)
    assert writer is not None
    for i in range(150):
        msg = _random_message(rng, cls)
        reference = serialize_message(msg)
        got = writer(msg)
        walked = canonical_cdr(plan, reference)
        assert got == walked, f"message {i}: {msg}"
        assert deserialize_message(got, cls) == msg
        if i < 20:  # the rosbags round trip, a reference independent of the walk's padding
            decoded = TYPESTORE.deserialize_cdr(walked, _type_name(cls))
            assert got == bytes(TYPESTORE.serialize_cdr(decoded, _type_name(cls)))


def test_a_field_the_writer_cannot_write_falls_back() -> None:
    class Wide:  # a message class with a wide string, which no standard message the graph uses has
        @staticmethod
        def get_fields_and_field_types() -> dict[str, str]:
            return {"text": "wstring"}

    assert writer_for(Wide) is None


def test_canonical_bytes_of_the_graph_messages() -> None:
    """The bus's entry point gives the generated writer's bytes (and so rclpy's, made canonical)."""
    msg = _random_message(random.Random(7), Odometry)
    assert canonical_bytes(msg) == canonical_cdr(compile_plan(TYPESTORE, "nav_msgs/msg/Odometry"),
                                                 serialize_message(msg))
