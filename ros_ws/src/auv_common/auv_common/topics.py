"""The topic names of the graph, one constant each (what each carries: auv_common.wire, docs/wire.md).

Relative names (no leading '/'): every node is started in the graph's namespace (bringup's
`--namespace`, default `auv`, given as `-r __ns:=/auv`), so `IMU` is `/auv/imu/data` on the wire.
`/clock` and `/diagnostics` are global by ROS convention and stay absolute. Use `resolve` for the
name a topic has on the wire under a namespace (recorder, bringup's tables, tests).
"""

from __future__ import annotations

import re

DEFAULT_NAMESPACE = "auv"

CLOCK = "/clock"
DIAGNOSTICS = "/diagnostics"

GROUND_TRUTH = "ground_truth/odometry"
IMU = "imu/data"
DVL = "dvl/twist"
DVL_WATER = "dvl/water_track"  # water-track velocity (through the water), only from a DVL that has it
PRESSURE = "pressure"
USBL = "usbl/pose"
GPS = "gps/fix"
SIM_STEP = "sim/step"
ESTIMATE = "odometry/filtered"
CURRENT = "current"  # the estimator's water current (map ENU), only while the filter estimates it
ESTIMATOR_SET_POSE = "set_pose"  # operator input of the estimator (robot_localization's name)
# Topics a node subscribes to that only an operator publishes: bringup records them only if published.
OPERATOR_INPUTS = (ESTIMATOR_SET_POSE,)
MISSION_PATH = "mission/path"
MISSION_STATUS = "mission/status"
MISSION_FIGURES = "mission/figures"  # the figures a person plots, as numbers (auv_common.wire.FIGURES)
REFERENCE = "guidance/reference"
LEG = "guidance/leg"  # the active leg as a two-pose Path (auv_common.wire), a lockstep input of the controller
ESTIMATOR_HEALTH = "estimator/health"  # the estimator's own status, namespaced (auv_common.wire)
WRENCH = "control/wrench"
WRENCH_ACHIEVED = "control/wrench_achieved"
ACTUATOR_COMMAND = "actuators/command"
ACTUATOR_SATURATION = "actuators/saturation"
ACTUATOR_STATE = "actuators/state"

# Sensor key (the step manifest's key, the fault schema's sensor name) -> topic, in fusion order.
SENSOR_TOPICS: dict[str, str] = {"imu": IMU, "dvl": DVL, "dvl_water": DVL_WATER, "pressure": PRESSURE, "usbl": USBL,
                                  "gps": GPS}
SENSOR_KEYS: tuple[str, ...] = tuple(SENSOR_TOPICS)
# Sensors on the wire (a publisher, a manifest entry) only for a vehicle that configures them, so the
# bag of a vehicle without one is the bag it was before the sensor existed.
OPTIONAL_SENSOR_KEYS: tuple[str, ...] = ("dvl_water",)


def flown_sensor_keys(configured: object) -> tuple[str, ...]:
    """The sensor keys a vehicle puts on the wire: every base key, plus the optional ones it configures."""
    names = set(configured) if isinstance(configured, dict | list | tuple | set | frozenset) else set()
    return tuple(k for k in SENSOR_KEYS if k not in OPTIONAL_SENSOR_KEYS or k in names)


def optional_topics(configured: object) -> tuple[str, ...]:
    """The relative topics a vehicle with these sensors adds to the graph: its optional sensors' topics,
    and the estimator's current, which water-track makes observable."""
    keys = [k for k in flown_sensor_keys(configured) if k in OPTIONAL_SENSOR_KEYS]
    return (*(SENSOR_TOPICS[k] for k in keys), *((CURRENT,) if "dvl_water" in keys else ()))

LOCKSTEP_STATUS_SERVICE = "~/lockstep_status"

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def check_namespace(namespace: str) -> str:
    """The namespace without slashes ('auv' or 'fleet/auv1'); ValueError unless every token is a ROS name."""
    text = str(namespace).strip("/")
    tokens = text.split("/") if text else []
    if not tokens or any(not _NAME.fullmatch(t) or "__" in t for t in tokens):
        raise ValueError(f"{namespace!r} is not a valid ROS namespace (tokens of letters, digits and '_', "
                         "not starting with a digit, no '__')")
    return text


def resolve(topic: str, namespace: str = DEFAULT_NAMESPACE) -> str:
    """The absolute name of a topic under a namespace: 'imu/data' -> '/auv/imu/data'; absolute names as they are."""
    if topic.startswith("/"):
        return topic
    ns = namespace.strip("/")
    return f"/{ns}/{topic}" if ns else f"/{topic}"
