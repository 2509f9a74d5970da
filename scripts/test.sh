#!/usr/bin/env bash
# README test command: set up .venv if needed, lint, check the import contracts, then run pytest once.
# Arguments go to pytest as they are: with no test path among them pytest runs `tests`
# (pyproject.toml testpaths), so `scripts/test.sh -q` runs the whole suite and
# `scripts/test.sh tests/test_x.py -k foo` only what is named (paths from the repository root).
# The suite runs by tier, fastest first (unit, node, validation, graph; tests/conftest.py), on one
# pytest-xdist worker per core;
# `-m unit` (or `-m "not graph"`) selects tiers.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo/scripts/setup_env.sh"
# shellcheck source=ros_env.sh
source "$repo/scripts/ros_env.sh"
cd "$repo"
.venv/bin/ruff check .
# import contracts (.importlinter): quiet when kept, the whole report when one is broken
contracts="$(.venv/bin/lint-imports --no-cache 2>&1)" || { echo "$contracts"; exit 1; }
# one pytest-xdist worker per core (at most 4; AUV_TEST_WORKERS overrides, 0 = no workers) unless the
# arguments choose (-n / --numprocesses / -p no:xdist); files stay whole on a worker (--dist loadfile)
workers=()
case " $* " in
  *" -n"*|*" --numprocesses"*|*"no:xdist"*) ;;
  *) n="${AUV_TEST_WORKERS:-$(nproc)}"; [ "$n" -gt 4 ] && n=4
     [ "$n" -gt 1 ] && workers=(-n "$n" --dist loadfile) ;;
esac
exec .venv/bin/python -m pytest "${workers[@]}" "$@"
