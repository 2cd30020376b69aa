#!/usr/bin/env bash
# Regenerates the shipped default bag bags/default.mcap (a single mcap file):
# the first HOURS hours of scenario SCENARIO with the scenario's own seed, so the
# result is reproducible. Usage: bash tools/make_default_bag.sh  (after tools/setup.sh)
#   SCENARIO=eclipse HOURS=2 bash tools/make_default_bag.sh
set -euo pipefail
cd "$(dirname "$0")/.."
SCENARIO=${SCENARIO:-eclipse}
HOURS=${HOURS:-2}
OUT=bags/default.mcap
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
.venv/bin/python -m sampex_att_ros simulate --scenario "$SCENARIO" --hours "$HOURS" --out "$tmp/default"
mkdir -p bags
mv -f "$tmp/default/default.mcap" "$OUT"
echo "[make_default_bag] wrote $OUT ($(du -h "$OUT" | cut -f1)) from scenario $SCENARIO, $HOURS h"
