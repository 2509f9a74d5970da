#!/usr/bin/env bash
# README main command: set up .venv if needed, then fly the default mission on the default
# vehicle through the full ROS 2 graph, recorded to runs/<name>/. Extra args go to bringup.py.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo/scripts/setup_env.sh"
# shellcheck source=ros_env.sh
source "$repo/scripts/ros_env.sh"
exec "$repo/.venv/bin/python" "$repo/scripts/bringup.py" "$@"
