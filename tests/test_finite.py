"""The finiteness check every lockstep input goes through: the planned fast path refuses exactly what the
field-by-field walk refuses, on rclpy and rosbags messages, whatever the first message of a class held."""

from __future__ import annotations

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState

from auv_common import finite

pytestmark = pytest.mark.unit


def _fields(msg) -> list[str]:  # noqa: ANN001
    finite._CHECKS.clear()  # every case plans afresh
    return finite.non_finite_fields(msg)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_every_kind_of_float_field_is_named(bad):
    odom = Odometry()
    assert _fields(odom) == []
    odom.pose.pose.position.x = bad
    odom.twist.covariance[35] = bad
    assert _fields(odom) == ["pose.pose.position.x", "twist.covariance[35]"]
    joints = JointState(position=[1.0, 2.0], effort=[0.0, bad])
    assert _fields(joints) == ["effort[1]"]
    status = DiagnosticArray(status=[DiagnosticStatus(values=[KeyValue(key="k", value="nan")])])
    assert _fields(status) == []  # strings are not numbers


def test_a_class_planned_on_a_finite_message_still_refuses_a_later_non_finite_one():
    finite._CHECKS.clear()
    assert finite.non_finite_problem(Odometry()) == ""
    later = Odometry()
    later.pose.pose.orientation.w = math.nan
    assert finite.non_finite_problem(later) == "non-finite pose.pose.orientation.w"
    assert finite.is_finite(Odometry())


def test_rosbags_messages_planned_on_int_valued_fields_still_check_them():
    store = get_typestore(Stores.ROS2_JAZZY)
    Vector3 = store.types["geometry_msgs/msg/Vector3"]  # noqa: N806 - a message class
    finite._CHECKS.clear()
    assert finite.non_finite_fields(Vector3(x=0, y=1, z=2)) == []  # hand-made, ints
    assert finite.non_finite_fields(Vector3(x=0.0, y=math.nan, z=2.0)) == ["y"]
    Imu = store.types["sensor_msgs/msg/Imu"]  # noqa: N806
    decoded = store.deserialize_cdr(store.serialize_cdr(Imu(
        header=store.types["std_msgs/msg/Header"](stamp=store.types["builtin_interfaces/msg/Time"](sec=1, nanosec=0),
                                                  frame_id="base_link"),
        orientation=store.types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=np.zeros(9), angular_velocity=Vector3(x=0.0, y=0.0, z=0.0),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=Vector3(x=0.0, y=0.0, z=9.8),
        linear_acceleration_covariance=np.full(9, math.inf)), "sensor_msgs/msg/Imu"), "sensor_msgs/msg/Imu")
    assert finite.non_finite_fields(decoded) == [f"linear_acceleration_covariance[{i}]" for i in range(9)]


def test_huge_finite_values_whose_sums_overflow_are_still_finite():
    """The quick check sums the floats and squares the arrays (non-finite in, non-finite out); a finite
    message whose sum or squares overflow to inf must still pass, and one NaN among them must not."""
    msg = Odometry()
    msg.pose.pose.position.x = msg.pose.pose.position.y = 1e308
    msg.pose.covariance[0] = msg.pose.covariance[7] = 1e200
    assert finite.non_finite_fields(msg) == []
    msg.pose.covariance[35] = math.nan
    assert finite.non_finite_fields(msg) == ["pose.covariance[35]"]
    msg.pose.covariance[35] = 0.0
    msg.twist.twist.angular.z = -math.inf
    assert finite.non_finite_fields(msg) == ["twist.twist.angular.z"]
