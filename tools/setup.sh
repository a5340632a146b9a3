#!/usr/bin/env bash
# Set up the panto_ros workspace: .venv with the pinned wheels, the CMake include-path
# fix for those wheels, and a colcon build of panto_msgs and panto_ros into
# build/ install/ log/. Idempotent and incremental: a second run skips pip when the pins
# are already installed and lets colcon rebuild only what changed.
#
# Environment knobs:
#   PANTO_PYTHON   interpreter for the venv (default: python3; must be CPython 3.11)
#   PANTO_FORCE_PIP=1   re-run pip even when the stamp says the pins are installed
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
PY_SRC="${PANTO_PYTHON:-python3}"
STAMP="$VENV/.panto-requirements.sha256"
BUILD_STAMP="$ROOT/build/.panto-venv.sha256"
REQS=(requirements/base.txt requirements/constraints.txt)

say() { printf '[setup] %s\n' "$*"; }
# The machine's pip config lists extra local indexes that miss many project folders;
# pip warns once per such folder. Those warnings are noise, everything else is shown.
pip_filter() { grep -v -E "is ignored: it is neither a file nor a directory" || true; }
colcon_filter() {
  grep -v -F "in the environment variable AMENT_PREFIX_PATH doesn't contain any 'local_setup." \
    || true
}

t0=$(date +%s)

# --- 1. virtual environment -------------------------------------------------------------
# A venv is usable when its python runs with pip, and its scripts name this location
# (a copied or moved checkout keeps scripts pointing at the old one).
venv_ok() {
  [[ -x "$VENV/bin/python" ]] && "$VENV/bin/python" -c 'import sys, pip' >/dev/null 2>&1 \
    && [[ "$(head -n1 "$VENV/bin/pip" 2>/dev/null)" == "#!$VENV/bin/python"* ]]
}
if ! venv_ok; then
  if [[ -e "$VENV" ]]; then
    say "removing broken, half-created or moved $VENV"
    rm -rf "$VENV"
  fi
  ver="$("$PY_SRC" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
  if [[ "$ver" != 3.11 ]]; then
    echo "[setup] error: $PY_SRC is Python $ver; the ROS wheels need CPython 3.11" >&2
    exit 1
  fi
  say "creating $VENV with $("$PY_SRC" -c 'import sys; print(sys.executable)') ($ver)"
  "$PY_SRC" -m venv "$VENV"
fi
PY="$VENV/bin/python"

# --- 2. pinned wheels (skipped when the stamp matches) ------------------------------------
req_hash="$( { cat "${REQS[@]}"; "$PY" -c 'import sys; print(sys.version)'; } \
            | sha256sum | cut -d' ' -f1)"
if [[ "${PANTO_FORCE_PIP:-0}" == 1 || ! -f "$STAMP" || "$(cat "$STAMP")" != "$req_hash" ]]; then
  say "installing pinned requirements (requirements/base.txt + constraints.txt)"
  rm -f "$STAMP"
  "$PY" -m pip install --disable-pip-version-check -q \
    -r requirements/base.txt -c requirements/constraints.txt 2> >(pip_filter >&2)
  echo "$req_hash" > "$STAMP"
else
  say "pinned requirements already installed (stamp $(cut -c1-12 "$STAMP"))"
fi

# --- 3. CMake include-path quirk of the message wheels (DESIGN.md section 2, quirk 2) ----
"$PY" tools/fix_cmake_paths.py | sed 's/^/[setup] /'

# --- 4. colcon build ---------------------------------------------------------------------
# A build tree configured against another venv (pins changed, venv recreated) or another
# checkout location holds stale absolute paths: start it afresh in that case.
if [[ -d build || -d install ]]; then
  stale=""
  if [[ ! -f "$BUILD_STAMP" || "$(cat "$BUILD_STAMP")" != "$req_hash" ]]; then
    stale="built against another venv"
  elif [[ -f build/panto_msgs/CMakeCache.txt ]] && \
       ! grep -qxF "CMAKE_HOME_DIRECTORY:INTERNAL=$ROOT/msg_defs" build/panto_msgs/CMakeCache.txt
  then
    stale="configured for another checkout"
  fi
  if [[ -n "$stale" ]]; then
    say "removing build/ install/ ($stale)"
    rm -rf build install
  fi
fi
mkdir -p build
echo "$req_hash" > "$BUILD_STAMP"

# colcon and the rosidl generators run from the venv; the wheels' prefix is the venv.
export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"
# rosidl finds its type supports through the ament index, so the venv prefix must be on
# AMENT_PREFIX_PATH (quirk 3). colcon then warns that the venv has no local_setup.* files,
# which is expected for a pip prefix; that one warning is filtered below.
export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$VENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export PYTHONDONTWRITEBYTECODE=1
unset COLCON_PREFIX_PATH || true

say "colcon build (panto_msgs in msg_defs/, panto_ros at the root)"
# --base-paths names msg_defs explicitly: colcon does not descend into a package folder,
# so the root package would hide the nested interface package.
colcon --log-base log build \
  --base-paths . msg_defs \
  --build-base build --install-base install \
  --symlink-install \
  --event-handlers console_cohesion- summary+ status- \
  --cmake-args -DPython3_EXECUTABLE="$PY" -DBUILD_TESTING=OFF \
  -Wno-dev \
  2>&1 | colcon_filter

say "done in $(( $(date +%s) - t0 )) s; source tools/env.sh for a shell with the environment"
