#!/usr/bin/env bash
# Source me: keeps DDS traffic on loopback and on a domain of our own, and points numba at the shared cache.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( ( $$ % 100 ) + 101 ))}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export PYTHONUNBUFFERED=1
# One numba cache for every process (setup_env.sh warms it): compiled physics loads instead of compiling.
_auv_repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-${AUV_VENV:-$_auv_repo/.venv}/numba_cache}"
unset _auv_repo
