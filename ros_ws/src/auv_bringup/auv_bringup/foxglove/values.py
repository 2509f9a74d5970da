"""ROS parameter values (rcl_interfaces/ParameterValue) <-> Foxglove parameters, and Foxglove names.

Foxglove names a node's parameter as foxglove_bridge does: '<node full name>.<parameter>', e.g.
'/auv/controller.pid.surge.kp' (a node name has no '.', so the first one ends it).
"""

from __future__ import annotations

# rcl_interfaces/ParameterType codes
NOT_SET, BOOL, INTEGER, DOUBLE, STRING, BYTE_ARRAY, BOOL_ARRAY, INTEGER_ARRAY, DOUBLE_ARRAY, STRING_ARRAY = range(10)


def foxglove_name(node: str, parameter: str) -> str:
    return f"{node}.{parameter}"


def split_name(name: str) -> tuple[str, str] | None:
    """'/auv/controller.pid.surge.kp' -> ('/auv/controller', 'pid.surge.kp'); None when it names no node."""
    node, dot, parameter = name.partition(".")
    if not dot or not node.startswith("/") or not parameter:
        return None
    return node, parameter


def python_value(value) -> object:  # noqa: ANN001 - rcl_interfaces/ParameterValue
    """The Python value of a ParameterValue message (None when not set)."""
    from rclpy.parameter import parameter_value_to_python

    return None if value.type == NOT_SET else parameter_value_to_python(value)


def to_json(name: str, value) -> dict:  # noqa: ANN001 - rcl_interfaces/ParameterValue
    """The protocol's parameter: {"name", "value", "type"?}; the type says what JSON would lose (a whole
    double 5.0 would read back as the integer 5; bytes go as base64). A value not set has no "value"."""
    import base64

    native = python_value(value)
    if native is None:
        return {"name": name}
    if value.type == DOUBLE:
        return {"name": name, "value": float(native), "type": "float64"}
    if value.type == DOUBLE_ARRAY:
        return {"name": name, "value": [float(v) for v in native], "type": "float64_array"}
    if value.type == BYTE_ARRAY:
        data = b"".join(native) if all(isinstance(b, bytes) for b in native) else bytes(native)  # rclpy: [b'\x01']
        return {"name": name, "value": base64.b64encode(data).decode(), "type": "byte_array"}
    if value.type in (BOOL_ARRAY, INTEGER_ARRAY, STRING_ARRAY):
        native = list(native)
    return {"name": name, "value": native}


def from_json(entry: dict) -> object:
    """A client's parameter value as Python (None: no value given, i.e. unset)."""
    import base64

    value = entry.get("value")
    kind = entry.get("type")
    if kind == "byte_array" and isinstance(value, str):
        return base64.b64decode(value)
    if kind == "float64" and isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if kind == "float64_array" and isinstance(value, list):
        return [float(v) if isinstance(v, int | float) and not isinstance(v, bool) else v for v in value]
    return value
