"""The recorder's canonical CDR (padding zeroed without decoding) equals the rosbags round trip.

The reference is independent of the walk: `rosbags` decodes the payload and encodes it again, which
writes zero padding and no trailing bytes. Every message type the graph publishes is checked, with
content in every variable-length field (strings, sequences of messages, sequences of primitives,
empty sequences), and every single byte of each payload is overwritten in turn with junk: whenever
the junk payload still decodes, the walk must give exactly the round trip's bytes, so a padding byte
the walk misses, or a field it misplaces, fails.
"""

from __future__ import annotations

import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState, NavSatFix
from std_msgs.msg import Bool, Float64MultiArray, MultiArrayDimension, String
from visualization_msgs.msg import Marker, MarkerArray

from auv_common.cdr_canonical import canonical_cdr, compile_plan

pytestmark = pytest.mark.unit

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def _stamp(sec: int = 12, nanosec: int = 300_000_000) -> Time:
    return Time(sec=sec, nanosec=nanosec)


def _odometry() -> Odometry:
    m = Odometry()
    m.header.stamp, m.header.frame_id, m.child_frame_id = _stamp(), "map", "base_link"
    m.pose.pose.position.x, m.pose.pose.orientation.w = 1.5, 1.0
    m.pose.covariance[7] = 0.25
    m.twist.twist.angular.z = -0.1
    return m


def _diagnostics() -> DiagnosticArray:
    m = DiagnosticArray()
    m.header.stamp = _stamp()
    m.status = [
        DiagnosticStatus(level=DiagnosticStatus.WARN, name="estimator: fusion", message="late usbl", hardware_id="x",
                         values=[KeyValue(key="rejected./auv/usbl/pose", value="3"), KeyValue(key="a", value="")]),
        DiagnosticStatus(level=DiagnosticStatus.OK, name="sim", message="", hardware_id="", values=[]),
    ]
    return m


def _path() -> Path:
    m = Path()
    m.header.stamp, m.header.frame_id = _stamp(), "map"
    for i in range(3):
        p = PoseStamped()
        p.header.frame_id = "map" * (i + 1)  # strings of different lengths shift every later field
        p.pose.position.x = float(i)
        m.poses.append(p)
    return m


def _joint_state(names: list[str]) -> JointState:
    m = JointState()
    m.header.stamp, m.header.frame_id = _stamp(), "base_lin"  # 9 bytes with NUL: padding follows
    m.name = names
    m.position = [0.1 * i for i in range(len(names))]
    m.velocity = [2.0] * len(names)
    m.effort = [-1.0] * len(names)  # (an empty float sequence at the end makes rclpy append bytes rosbags refuses)
    return m


def _markers() -> MarkerArray:
    marker = Marker()
    marker.header.frame_id, marker.ns, marker.text = "map", "auv/mission", "WP1"
    marker.type, marker.scale.x = Marker.LINE_STRIP, 0.05
    marker.points = [PoseStamped().pose.position] * 2
    return MarkerArray(markers=[marker, Marker()])


def _multi_array() -> Float64MultiArray:
    m = Float64MultiArray()
    m.layout.dim = [MultiArrayDimension(label="thrusters", size=6, stride=6)]
    m.data = [1.0, -2.0, 3.5]
    return m


def _imu() -> Imu:
    m = Imu()
    m.header.stamp, m.header.frame_id = _stamp(), "imu_lin"
    m.orientation.w, m.linear_acceleration.z = 1.0, 9.81
    return m


MESSAGES = {
    "nav_msgs/msg/Odometry": _odometry(),
    "diagnostic_msgs/msg/DiagnosticArray": _diagnostics(),
    "nav_msgs/msg/Path": _path(),
    "sensor_msgs/msg/JointState": _joint_state(["t1", "thruster_2", "t3"]),
    "visualization_msgs/msg/MarkerArray": _markers(),
    "std_msgs/msg/Float64MultiArray": _multi_array(),
    "sensor_msgs/msg/Imu": _imu(),
    "sensor_msgs/msg/NavSatFix": NavSatFix(latitude=43.1, longitude=5.9, position_covariance_type=2),
    "sensor_msgs/msg/FluidPressure": FluidPressure(fluid_pressure=120_000.0, variance=4.0),
    "geometry_msgs/msg/WrenchStamped": WrenchStamped(),
    "geometry_msgs/msg/PoseWithCovarianceStamped": PoseWithCovarianceStamped(),
    "geometry_msgs/msg/TwistWithCovarianceStamped": TwistWithCovarianceStamped(),
    "rosgraph_msgs/msg/Clock": Clock(clock=_stamp()),
    "std_msgs/msg/Bool": Bool(data=True),
    "std_msgs/msg/String": String(data="odd length"),
}


def round_trip(data: bytes, type_name: str) -> bytes:
    return bytes(TYPESTORE.serialize_cdr(TYPESTORE.deserialize_cdr(data, type_name), type_name))


@pytest.mark.parametrize("type_name", sorted(MESSAGES))
def test_canonical_bytes_equal_the_rosbags_round_trip_for_every_single_byte_of_junk(type_name: str) -> None:
    plan = compile_plan(TYPESTORE, type_name)
    assert plan is not None
    clean = bytes(serialize_message(MESSAGES[type_name]))
    assert canonical_cdr(plan, clean) == round_trip(clean, type_name)
    checked = 0
    for flip in (0x01, 0xA5):  # 0x01 keeps ASCII text ASCII; 0xA5 sets high bits everywhere
        for i in range(4, len(clean)):
            junk = bytearray(clean)
            junk[i] ^= flip
            try:
                expected = round_trip(bytes(junk), type_name)
            except Exception:  # noqa: BLE001 - a junk length or a non-UTF-8 string: not a message any more
                continue
            assert canonical_cdr(plan, bytes(junk)) == expected, f"byte {i} of {len(clean)} ^ {flip:#x}"
            checked += 1
    assert checked > len(clean) // 2  # most bytes are values or padding, not lengths


def test_padding_junk_and_trailing_bytes_give_the_clean_bytes() -> None:
    """What DDS delivers: junk in the gaps after the odd-length strings, options set, bytes after the end."""
    type_name = "sensor_msgs/msg/JointState"
    plan = compile_plan(TYPESTORE, type_name)
    clean = round_trip(bytes(serialize_message(MESSAGES[type_name])), type_name)
    differs = 0
    for i in range(4, len(clean)):
        junk = bytearray(clean)
        junk[i] = 0xEE
        try:
            same_value = round_trip(bytes(junk), type_name) == clean
        except Exception:  # noqa: BLE001
            continue
        if same_value:  # byte i is padding
            differs += 1
            delivered = bytes(junk[:2]) + b"\x00\x03" + bytes(junk[4:]) + b"\xde\xad\xbe"
            assert canonical_cdr(plan, delivered) == clean
    assert differs >= 3  # the frame_id, a name and the sequence starts leave gaps


def test_big_endian_payloads_are_walked_with_their_own_byte_order() -> None:
    type_name = "diagnostic_msgs/msg/DiagnosticArray"
    plan = compile_plan(TYPESTORE, type_name)
    decoded = TYPESTORE.deserialize_cdr(bytes(serialize_message(MESSAGES[type_name])), type_name)
    big = bytes(TYPESTORE.serialize_cdr(decoded, type_name, little_endian=False))
    assert big[1] == 0
    assert canonical_cdr(plan, big) == big


def test_a_truncated_payload_is_refused() -> None:
    plan = compile_plan(TYPESTORE, "nav_msgs/msg/Path")
    clean = bytes(serialize_message(MESSAGES["nav_msgs/msg/Path"]))
    with pytest.raises(ValueError, match="ends inside a field"):
        canonical_cdr(plan, clean[: len(clean) // 2])
    with pytest.raises(ValueError, match="no encapsulation header"):
        canonical_cdr(plan, b"\x00")
