#!/usr/bin/env bash
# Create (if missing) and refresh the project's virtual environment in .venv.
# Idempotent: re-installs only when requirements.txt or a package's setup.py changed.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${AUV_VENV:-$repo/.venv}"
python_bin="${PYTHON:-python3.11}"
command -v "$python_bin" >/dev/null 2>&1 || python_bin=python3

if [ ! -x "$venv/bin/python" ]; then
  echo "[setup] creating virtual environment in $venv"
  "$python_bin" -m venv "$venv"
fi

stamp="$venv/.auv_install_stamp"
want="$(cat "$repo/requirements.txt" "$repo"/ros_ws/src/*/setup.py "$repo"/ros_ws/src/*/package.xml | sha256sum | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "[setup] installing pinned dependencies and the six ament_python packages"
  log="$venv/pip-install.log"
  {
    "$venv/bin/python" -m pip install --upgrade pip &&
    "$venv/bin/python" -m pip install -r "$repo/requirements.txt" &&
    for pkg in auv_common auv_dynamics auv_control auv_estimation auv_guidance auv_bringup; do
      "$venv/bin/python" -m pip install --no-deps -e "$repo/ros_ws/src/$pkg" || exit 1
    done
  } >"$log" 2>&1 || { tail -40 "$log"; echo "[setup] pip install failed, full log: $log" >&2; exit 1; }
  echo "$want" > "$stamp"
fi

# The physics' numba kernels (auv_dynamics/compiled_*.py): compile them once into the cache every process
# shares (ros_env.sh exports the same NUMBA_CACHE_DIR), so a simulator's start-up loads machine code instead
# of compiling. Inside .venv, so it works when the source tree is read-only; cheap when already warm, and
# it recompiles what changed after a pull (numba checks each kernel file's time stamp).
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$venv/numba_cache}"
"$venv/bin/python" -c "from auv_dynamics.physics_backend import warm_up; warm_up()" ||
  { echo "[setup] warming the numba cache ($NUMBA_CACHE_DIR) failed" >&2; exit 1; }
