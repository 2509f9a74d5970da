#!/usr/bin/env bash
# README test command: set up .venv if needed, lint, then run the whole test suite.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo/scripts/setup_env.sh"
# shellcheck source=ros_env.sh
source "$repo/scripts/ros_env.sh"
cd "$repo"
.venv/bin/ruff check .
exec .venv/bin/python -m pytest tests "$@"
