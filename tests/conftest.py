"""Shared test set-up: DDS stays on loopback and on a domain of this test run only."""

from __future__ import annotations

import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "scripts"))

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(120 + os.getpid() % 80))
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
