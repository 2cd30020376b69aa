#!/usr/bin/env bash
# `make demo`: replays the shipped bag bags/default.mcap through the node graph
# (player -> acs_triad, rtsf, ground_correction -> recorder, each its own process, over
# DDS on this host) into out/demo/, writes the Data Center PS-set file of the span from
# the recorded ground correction (out/demo/psset/), then reports what was recorded
# (counts, attitude error vs truth per estimator and per flag; files in out/demo/report/).
# out/demo/ is this command's own output and is replaced.
set -euo pipefail
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
BAG=${DEMO_BAG:-bags/default.mcap}
OUT=out/demo
echo "[demo] replaying $BAG through the node graph into $OUT/ (then the PS-set export and the report)"
rm -rf "$OUT"
.venv/bin/sampex-att replay "$BAG" --out "$OUT"
echo "[demo] done: $OUT/bag, $OUT/counts.yaml, $OUT/psset/ and $OUT/report/report.html"
