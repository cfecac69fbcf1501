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
for set in 53000 54000; do
  "$BIN" sweep --planner-config configs/mcu.toml --planner cfm-mppi-star --dynamics unicycle \
    --env sfm,sfm-noisy --scenarios 300 --seed-offset "$set" --threads 2 \
    --variant "" \
    --variant "$P.samples=48" \
    --variant "$P.samples=64" \
    --variant "$P.iterations=2" \
    --title "cfm-mcu, unicycle, MPPI refinement per mode, scenes $set" --out "$OUT/set-$set"
done
python3 results/tools/two_set_rule.py "$OUT" 53000 54000 > "$OUT/rule.txt"
cat "$OUT/rule.txt"
