"""Messages for viewers (Foxglove, RViz) derived from the graph's own: /tf and mission markers.

The live graph has no tf2_msgs wheel, so /tf is built with the `rosbags` type store (it has the type)
and goes into the bag only: map -> base_link from the ground truth (the vehicle as it is) and
map -> base_link_estimated from the estimate (the vehicle as the autopilot believes it is). The mission
markers (visualization_msgs, in the wheels) are built from the recorded /<ns>/mission/path; the
recorder writes them into the bag and bringup publishes them live, latched. Both are functions of
recorded messages only, so they are as reproducible as the rest of the bag.
"""

from __future__ import annotations

import math

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

TF_TOPIC = "/tf"
TF_TYPE = "tf2_msgs/msg/TFMessage"
MARKERS = "mission/markers"  # relative: /<ns>/mission/markers
MARKERS_TYPE = "visualization_msgs/msg/MarkerArray"
ESTIMATED_SUFFIX = "_estimated"
WAYPOINT_DIAMETER = 0.4  # m
PATH_WIDTH = 0.05  # m


def is_vehicle_pose(odometry, map_frame: str) -> bool:
    """An Odometry in the map frame with a finite pose: one a transform may be made of."""
    p, q = odometry.pose.pose.position, odometry.pose.pose.orientation
    return odometry.header.frame_id == map_frame and all(
        math.isfinite(v) for v in (p.x, p.y, p.z, q.x, q.y, q.z, q.w))


def transform_stamped(typestore, odometry, child_frame_id: str):
    """The Odometry's pose as a TransformStamped (rosbags type) frame_id -> child_frame_id at its stamp."""
    types = typestore.types
    p, q = odometry.pose.pose.position, odometry.pose.pose.orientation
    return types["geometry_msgs/msg/TransformStamped"](
        header=types["std_msgs/msg/Header"](
            stamp=types["builtin_interfaces/msg/Time"](sec=odometry.header.stamp.sec,
                                                        nanosec=odometry.header.stamp.nanosec),
            frame_id=odometry.header.frame_id),
        child_frame_id=child_frame_id,
        transform=types["geometry_msgs/msg/Transform"](
            translation=types["geometry_msgs/msg/Vector3"](x=p.x, y=p.y, z=p.z),
            rotation=types["geometry_msgs/msg/Quaternion"](x=q.x, y=q.y, z=q.z, w=q.w)),
    )


def tf_message(typestore, transforms) -> bytes:
    """One TFMessage (canonical CDR) holding the transforms, ordered by child frame: one message per
    stamp, whatever order its parts arrived in."""
    ordered = sorted(transforms, key=lambda tf: tf.child_frame_id)
    return bytes(typestore.serialize_cdr(typestore.types[TF_TYPE](transforms=ordered), TF_TYPE))


def _color(r: float, g: float, b: float, a: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=r, g=g, b=b, a=a)


def mission_markers(path, namespace: str) -> MarkerArray:
    """The mission Path (decoded, any message library) as a line strip, a sphere and a label per way-point."""
    points = [Point(x=float(s.pose.position.x), y=float(s.pose.position.y), z=float(s.pose.position.z))
              for s in path.poses]
    frame, sec, nanosec = path.header.frame_id, int(path.header.stamp.sec), int(path.header.stamp.nanosec)

    def marker(marker_id: int, kind: int) -> Marker:
        m = Marker()
        m.header.frame_id = frame
        m.header.stamp.sec, m.header.stamp.nanosec = sec, nanosec
        m.ns, m.id, m.type, m.action = f"{namespace}/mission", marker_id, kind, Marker.ADD
        m.pose.orientation.w = 1.0
        return m

    line = marker(0, Marker.LINE_STRIP)
    line.scale.x = PATH_WIDTH
    line.color = _color(0.2, 0.2, 0.2)
    line.points = list(points)
    out = [line]
    for i, point in enumerate(points, start=1):
        sphere = marker(i, Marker.SPHERE)
        sphere.pose.position = point
        sphere.scale.x = sphere.scale.y = sphere.scale.z = WAYPOINT_DIAMETER
        sphere.color = _color(0.9, 0.5, 0.1)
        label = marker(1000 + i, Marker.TEXT_VIEW_FACING)
        label.pose.position = Point(x=point.x, y=point.y, z=point.z + WAYPOINT_DIAMETER)
        label.scale.z = WAYPOINT_DIAMETER
        label.color = _color(1.0, 1.0, 1.0)
        label.text = f"WP{i}"
        out += [sphere, label]
    return MarkerArray(markers=out)
