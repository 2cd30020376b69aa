#!/usr/bin/env bash
# `make test`: the whole pytest suite in the project venv (after tools/setup.sh).
# DDS stays on this host; each ROS test also picks its own ROS_DOMAIN_ID.
set -euo pipefail
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
echo "[test] running pytest (test/)"
# -n auto: one worker per core; loadscope keeps a module (its fixtures) on one worker;
# --no-loadscope-reorder hands the modules out in test/conftest.py's order (the long ones
# first) instead of xdist's default (most tests first, which leaves the few long tests last).
exec .venv/bin/python -m pytest -n auto --dist loadscope --no-loadscope-reorder "$@"
