#!/usr/bin/env bash
# cfm-mcu, unicycle: today's two adopted changes together against each alone and neither, on
# fresh crowd scenes (two sets) and on the reported scenes. About 10 min on two cores.
# Usage: results/2026-12-22-mcu-combined/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-22-mcu-combined
P=planner.cfm-mppi-star.robot.unicycle.sampler
for set in 45000 46000 0; do
  "$BIN" sweep --planner-config configs/mcu.toml --planner cfm-mppi-star --dynamics unicycle \
    --env sfm,sfm-noisy --scenarios 300 --seed-offset "$set" --threads 2 \
    --variant "" --variant "$P.goal_weight=0.3" --variant "$P.flow_guided_steps=4" \
    --variant "$P.flow_guided_steps=4;$P.goal_weight=0.3" \
    --title "cfm-mcu, unicycle, guided steps x goal guidance, scenes $set" --out "$OUT/set-$set"
done
