#!/usr/bin/env bash
# README main command: set up .venv if needed, then fly the default mission on the default
# vehicle through the full ROS 2 graph, recorded to runs/<name>/. Extra args go to `auv run`.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo/scripts/setup_env.sh"
# shellcheck source=ros_env.sh
source "$repo/scripts/ros_env.sh"
export AUV_RUNS_DIR="${AUV_RUNS_DIR:-$repo/runs}"  # run folders land in the checkout, wherever this is called from
exec "$repo/.venv/bin/auv" run "$@"
