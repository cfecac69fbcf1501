#!/usr/bin/env bash
# cfm-mcu (configs/mcu.toml), unicycle: more MPPI refinement per mode (samples or iterations),
# spending instructions the step has left. Two sets of fresh crowd scenes, sfm and sfm-noisy,
# 300 each. About 10 min on two cores.
# Usage: results/2026-12-23-mcu-refine/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-23-mcu-refine
P=planner.cfm-mppi-star.robot.unicycle.refine
results/tools/mcu_unicycle_sets.sh "$BIN" "$OUT" "cfm-mcu, unicycle, MPPI refinement per mode" 53000,54000 \
  "" "$P.samples=48" "$P.samples=64" "$P.iterations=2"
python3 results/tools/two_set_rule.py "$OUT" 53000 54000 > "$OUT/rule.txt"
cat "$OUT/rule.txt"
