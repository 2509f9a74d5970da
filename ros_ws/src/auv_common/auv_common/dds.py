"""The DDS environment of every process the project starts (no rclpy: bringup sets it before ROS starts).

Traffic stays on loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, always), and Fast DDS gets the
project's participant profile (config/dds/fast_discovery.xml: discovery announcements for the
graph's first seconds) unless the user names a profile of their own.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, MutableMapping
from pathlib import Path

PROFILE = Path(__file__).resolve().parent.parent / "config" / "dds" / "fast_discovery.xml"
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")  # Fast DDS 2.x, 3.x


def apply_dds_environment(env: MutableMapping[str, str] | None = None) -> MutableMapping[str, str]:
    """Loopback-only discovery and the project's Fast DDS profile in `env` (default: this process's)."""
    env = os.environ if env is None else env
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if not any(env.get(name) for name in PROFILE_VARIABLES) and PROFILE.is_file():
        for name in PROFILE_VARIABLES:
            env[name] = str(PROFILE)
    return env


def dds_environment(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """A copy of `base` (default: this process's environment) with apply_dds_environment applied."""
    return dict(apply_dds_environment(dict(os.environ if base is None else base)))
