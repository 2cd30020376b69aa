#!/usr/bin/env bash
# One idempotent set-up step for `make demo` and `make test`.
#  1. creates .venv/ (Python 3.11: the ros-jazzy-* wheels are built for it);
#  2. installs the pinned requirements (requirements/constraints.txt);
#  3. builds the interface package msg_defs/ (sampex_att_msgs) with cmake into .venv;
#  4. installs sampex_att_ros into .venv (console scripts, lib/sampex_att_ros/<node>,
#     ament index marker), so `ros2 run sampex_att_ros <node>` works where ros2cli exists,
#     and compiles the attitude kit's numba loops into their caches (tools/warm_kit.py).
# Each step is skipped when what it depends on has not changed since its last run.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
VENV=$ROOT/.venv
STAMPS=$VENV/.stamps
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null 2>&1 || PY=python3

say() { printf '[setup] %s\n' "$*"; }
digest() { cat "$@" 2>/dev/null | sha256sum | cut -c1-16; }

if [ ! -x "$VENV/bin/python" ]; then
  ver=$("$PY" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
  if [ "$ver" != "3.11" ]; then
    echo "[setup] error: the ROS 2 Jazzy wheels need Python 3.11; '$PY' is Python $ver" >&2
    exit 2
  fi
  say "creating $VENV with $PY"
  "$PY" -m venv "$VENV"
fi
mkdir -p "$STAMPS"

req_sum=$(digest requirements/*.txt)
if [ "$(cat "$STAMPS/requirements" 2>/dev/null)" != "$req_sum" ]; then
  say "installing pinned requirements (requirements/constraints.txt)"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check \
    -c requirements/constraints.txt \
    -r requirements/base.txt -r requirements/build.txt -r requirements/test.txt
  "$VENV/bin/python" tools/fix_wheel_cmake.py
  echo "$req_sum" > "$STAMPS/requirements"
  rm -f "$STAMPS/msgs" "$STAMPS/package"
else
  say "requirements up to date"
fi

msg_sum=$(digest msg_defs/package.xml msg_defs/CMakeLists.txt msg_defs/msg/*.msg)
if [ "$(cat "$STAMPS/msgs" 2>/dev/null)" != "$msg_sum" ]; then
  say "building msg_defs/ (sampex_att_msgs) with cmake into .venv"
  build=$ROOT/build/sampex_att_msgs
  rm -rf "$build"; mkdir -p "$ROOT/build"
  cmake -S msg_defs -B "$build" -DCMAKE_PREFIX_PATH="$VENV" -DCMAKE_INSTALL_PREFIX="$VENV" \
    -DPython3_EXECUTABLE="$VENV/bin/python" -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release \
    > "$ROOT/build/sampex_att_msgs.configure.log" 2>&1 \
    || { tail -30 "$ROOT/build/sampex_att_msgs.configure.log" >&2; exit 1; }
  cmake --build "$build" -j "$(nproc)" > "$ROOT/build/sampex_att_msgs.build.log" 2>&1 \
    || { tail -30 "$ROOT/build/sampex_att_msgs.build.log" >&2; exit 1; }
  cmake --install "$build" > /dev/null
  "$VENV/bin/python" -c "from sampex_att_msgs.msg import SunSensor" \
    || { echo "[setup] error: sampex_att_msgs built but does not import" >&2; exit 1; }
  echo "$msg_sum" > "$STAMPS/msgs"
  rm -f "$STAMPS/package"
else
  say "sampex_att_msgs up to date"
fi

pkg_sum=$(digest setup.py setup.cfg package.xml $(find sampex_att_ros config resource launch -type f \( -name "*.py" -o -name "*.yaml" -o -name "*.xml" -o -path "resource/*" \) 2>/dev/null | sort))
if [ "$(cat "$STAMPS/package" 2>/dev/null)" != "$pkg_sum" ]; then
  say "installing sampex_att_ros into .venv"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps \
    --no-build-isolation --force-reinstall . > /dev/null
  rm -rf build/lib build/bdist* ./*.egg-info
  # the attitude kit's numba loops compiled once here and cached beside the code (core/kit/jit.py):
  # for the installed package and for the source tree the tests import (pytest.ini pythonpath)
  # (the two at once: each is one core's work)
  say "compiling the attitude kit's loops (numba, cached)"
  "$VENV/bin/python" tools/warm_kit.py > /dev/null &
  warm_installed=$!
  PYTHONPATH=$ROOT "$VENV/bin/python" tools/warm_kit.py > /dev/null
  wait "$warm_installed"
  echo "$pkg_sum" > "$STAMPS/package"
else
  say "sampex_att_ros up to date"
fi
# SpacePy writes its configuration file (in the user's home) on its first import; first
# imports in concurrent processes (the PS-set export's workers, two replays) race on it.
"$VENV/bin/python" -c "import spacepy.irbempy" > /dev/null 2>&1 \
  || { echo "[setup] error: spacepy.irbempy does not import" >&2; exit 1; }
# The environment ros2cli and launch need for this install (a venv is a ROS prefix):
# `source .venv/setup.bash`, then `ros2 run/launch/topic/param ...` find the package.
cat > "$VENV/setup.bash" <<'SETUP'
# Source this file (bash) to use the sampex_att_ros install in this venv with ros2cli and
# launch: `source .venv/setup.bash`, then `ros2 run sampex_att_ros player --ros-args ...`.
_sampex_prefix=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
export AMENT_PREFIX_PATH="$_sampex_prefix${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export PATH="$_sampex_prefix/bin${PATH:+:$PATH}"
export LD_LIBRARY_PATH="$_sampex_prefix/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
_sampex_site=$("$_sampex_prefix/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
export PYTHONPATH="$_sampex_site${PYTHONPATH:+:$PYTHONPATH}"
# The ROS wheels' vendored shared libraries (site-packages/ros_*.libs) reach the loader only
# through a .pth hook of this venv's own python; ros2cli or launch run by another interpreter
# need them on the library path to import rclpy.
for _sampex_libs in "$_sampex_site"/ros_*.libs; do
  [ -d "$_sampex_libs" ] && LD_LIBRARY_PATH="$LD_LIBRARY_PATH:$_sampex_libs"
done
export LD_LIBRARY_PATH
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
unset _sampex_prefix _sampex_site _sampex_libs
SETUP
say "ready: $VENV (environment for ros2cli and launch: source $VENV/setup.bash)"
