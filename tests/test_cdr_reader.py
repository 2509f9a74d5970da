"""The generated CDR reader gives the message rclpy's deserialisation gives, field by field.

Random messages of every type the graph sends (tests/random_messages.py) are serialised by rclpy
and read back both ways; the two objects must be equal (`==`) and alike in every field: the same
Python type (numpy array, array.array and its type code, list, bytes, bool, int, float, str), the same
dtype and writability of arrays, the same `_check_fields`. A node therefore cannot tell a message read
here from one rclpy took. Malformed and big-endian payloads go to rclpy, whose error is kept.
"""

from __future__ import annotations

import random

import pytest
from nav_msgs.msg import Odometry
from random_messages import TYPES, difference, random_message, type_name
from rclpy.serialization import deserialize_message, serialize_message

from auv_common.ros import cdr_reader
from auv_common.ros.cdr_writer import writer_for

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("cls", TYPES, ids=type_name)
def test_reader_gives_rclpys_message(cls: type) -> None:
    rng = random.Random("read " + type_name(cls))
    reader = cdr_reader.reader_for(cls)
    assert reader is not None
    for i in range(150):
        data = serialize_message(random_message(rng, cls))  # rclpy's bytes, padding as DDS leaves it
        expected = deserialize_message(data, cls)
        got = reader(data)
        assert got == expected, f"message {i}"
        assert difference(got, expected) is None
        assert reader(writer_for(cls)(got)) == expected  # the canonical bytes read the same


def test_malformed_and_big_endian_payloads_are_rclpys_to_judge() -> None:
    msg = random_message(random.Random(3), Odometry)
    data = serialize_message(msg)
    with pytest.raises(Exception) as read_here:  # noqa: PT011 - whatever rclpy raises
        cdr_reader.read(data[:40], Odometry)
    with pytest.raises(type(read_here.value)):
        deserialize_message(data[:40], Odometry)
    big = bytes([0, 0, 0, 0]) + bytes(len(data) - 4)  # big-endian header: rclpy decides
    assert cdr_reader.read(big, Odometry) == deserialize_message(big, Odometry)
