#!/usr/bin/env bash
# cfm-mcu (configs/mcu.toml) with the paper size's warm-start restart
# (warm.restart_clearance_m = 0.5, as configs/default.toml) against without, per robot: two
# sets of fresh crowd scenes, sfm and sfm-noisy, 300 per cell. About 25 min on two cores.
# Resumable (the sweeps reuse their runs/).
# Usage: results/2026-12-24-mcu-restart/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-24-mcu-restart
for robot in unicycle double-integrator; do
  for set in 65000 66000; do
    "$BIN" sweep --planner-config configs/mcu.toml --planner cfm-mppi-star --dynamics "$robot" \
      --env sfm,sfm-noisy --scenarios 300 --seed-offset "$set" --threads 2 \
      --variant "" --variant "planner.cfm-mppi-star.robot.$robot.warm.restart_clearance_m=0.5" \
      --title "cfm-mcu, $robot, warm-start restart, scenes $set" --out "$OUT/$robot/set-$set"
  done
  python3 results/tools/two_set_rule.py "$OUT/$robot" 65000 66000 > "$OUT/$robot/rule.txt"
  cat "$OUT/$robot/rule.txt"
done
