"""The generated canonical-CDR writer gives exactly the bytes the recorder made of rclpy's serializer.

The reference is rclpy's own `serialize_message`, made canonical by the recorder's walk
(`auv_common.cdr_canonical`) and, independently, by a `rosbags` decode and re-encode. Every message
type the graph records is filled with random values in every field (tests/random_messages.py), so a
field out of order, a padding gap missed or an element size wrong changes the bytes. The writer's
bytes must also decode with rclpy to the message written.
"""

from __future__ import annotations

import random

import pytest
from nav_msgs.msg import Odometry
from random_messages import TYPES, random_message, type_name
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore

from auv_common.cdr_canonical import canonical_cdr, compile_plan
from auv_common.ros.cdr_writer import canonical_bytes, writer_for

pytestmark = pytest.mark.unit

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.mark.parametrize("cls", TYPES, ids=type_name)
def test_writer_equals_rclpy_made_canonical(cls: type) -> None:
    rng = random.Random(type_name(cls))
    plan = compile_plan(TYPESTORE, type_name(cls))
    writer = writer_for(cls)
    assert writer is not None
    for i in range(150):
        msg = random_message(rng, cls)
        reference = serialize_message(msg)
        got = writer(msg)
        walked = canonical_cdr(plan, reference)
        assert got == walked, f"message {i}: {msg}"
        assert deserialize_message(got, cls) == msg
        if i < 20:  # the rosbags round trip, a reference independent of the walk's padding
            decoded = TYPESTORE.deserialize_cdr(walked, type_name(cls))
            assert got == bytes(TYPESTORE.serialize_cdr(decoded, type_name(cls)))


def test_a_field_the_writer_cannot_write_falls_back() -> None:
    class Wide:  # a message class with a wide string, which no standard message the graph uses has
        @staticmethod
        def get_fields_and_field_types() -> dict[str, str]:
            return {"text": "wstring"}

    assert writer_for(Wide) is None


def test_canonical_bytes_of_the_graph_messages() -> None:
    """The bus's entry point gives the generated writer's bytes (and so rclpy's, made canonical)."""
    msg = random_message(random.Random(7), Odometry)
    assert canonical_bytes(msg) == canonical_cdr(compile_plan(TYPESTORE, "nav_msgs/msg/Odometry"),
                                                 serialize_message(msg))
