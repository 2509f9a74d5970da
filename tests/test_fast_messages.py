"""A message made by `fast_messages.new` is the message the class's constructor makes.

Equal (`==`) and alike in every field's representation (tests/random_messages.difference: numpy
arrays of the same dtype, array.array of the same type code, lists, `_check_fields`), for every type
the graph sends, and independent: changing one made message changes no other (each gets its own
arrays, lists and nested messages).
"""

from __future__ import annotations

import pytest
from random_messages import TYPES, difference, type_name
from sensor_msgs.msg import Imu, JointState

from auv_common.ros.fast_messages import new

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("cls", TYPES, ids=type_name)
def test_new_is_the_constructors_message(cls: type) -> None:
    made = new(cls)
    assert made == cls()
    assert difference(made, cls()) is None


def test_made_messages_share_nothing() -> None:
    first, second = new(Imu), new(Imu)
    first.orientation_covariance[4] = 2.5
    first.header.frame_id = "base_link"
    first.header.stamp.sec = 7
    assert second == Imu()
    joints = new(JointState)
    joints.name.append("t1")
    joints.position.append(1.0)
    assert new(JointState) == JointState()
