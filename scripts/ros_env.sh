#!/usr/bin/env bash
# Source me: keeps DDS traffic on loopback and on a domain of our own, and points numba at the shared cache.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( ( $$ % 100 ) + 101 ))}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export PYTHONUNBUFFERED=1
# The project's Fast DDS participant profile (discovery announcements; auv_common/dds.py), unless one is set
_auv_profile="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/ros_ws/src/auv_common/config/dds/fast_discovery.xml"
if [ -z "${FASTRTPS_DEFAULT_PROFILES_FILE:-}${FASTDDS_DEFAULT_PROFILES_FILE:-}" ]; then
  export FASTRTPS_DEFAULT_PROFILES_FILE="$_auv_profile" FASTDDS_DEFAULT_PROFILES_FILE="$_auv_profile"
fi
unset _auv_profile
# One numba cache for every process (setup_env.sh warms it): compiled physics loads instead of compiling.
_auv_repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-${AUV_VENV:-$_auv_repo/.venv}/numba_cache}"
unset _auv_repo
