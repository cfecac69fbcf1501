#!/usr/bin/env bash
# CFM-MPPI* with a goal plan among its candidates (refine.goal_plan_speed = 2.0 m/s, the
# unicycle's speed limit) against without, per robot, at the microcontroller size
# (configs/mcu.toml) and at the paper size (the built-in default): two sets of fresh crowd
# scenes each, sfm and sfm-noisy, 300 per cell.
# About 45 min on two cores. Resumable (the sweeps reuse their runs/).
# Usage: results/2026-12-24-goal-plan-fast/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-24-goal-plan-fast
run() { # SIZE (mcu or default) ROBOT SET1 SET2
  local size=$1 robot=$2 s1=$3 s2=$4 cfg=()
  [ "$size" = mcu ] && cfg=(--planner-config configs/mcu.toml)
  for set in "$s1" "$s2"; do
    "$BIN" sweep "${cfg[@]}" --planner cfm-mppi-star --dynamics "$robot" \
      --env sfm,sfm-noisy --scenarios 300 --seed-offset "$set" --threads 2 \
      --variant "" --variant "planner.cfm-mppi-star.robot.$robot.refine.goal_plan_speed=2.0" \
      --title "CFM-MPPI* $size, $robot, goal plan 2 m/s, scenes $set" --out "$OUT/$size-$robot/set-$set"
  done
  python3 results/tools/two_set_rule.py "$OUT/$size-$robot" "$s1" "$s2" > "$OUT/$size-$robot/rule.txt"
  cat "$OUT/$size-$robot/rule.txt"
}
run mcu unicycle 61000 62000
run mcu double-integrator 61000 62000
run default unicycle 63000 64000
run default double-integrator 63000 64000
