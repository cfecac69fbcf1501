#!/usr/bin/env bash
# CFM-MPPI* with a goal plan among its candidates (refine.goal_plan_speed = 1.2 m/s) against
# without, per robot, at the microcontroller size (configs/mcu.toml) and at the paper size
# (the built-in default): two sets of fresh crowd scenes each, sfm and sfm-noisy, 300 per cell.
# About 45 min on two cores. Resumable (the sweeps reuse their runs/).
# Usage: results/2026-12-23-goal-plan/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-23-goal-plan
run() { # SIZE (mcu or default) ROBOT SET1 SET2
  local size=$1 robot=$2 s1=$3 s2=$4 cfg=()
  [ "$size" = mcu ] && cfg=(--planner-config configs/mcu.toml)
  for set in "$s1" "$s2"; do
    "$BIN" sweep "${cfg[@]}" --planner cfm-mppi-star --dynamics "$robot" \
      --env sfm,sfm-noisy --scenarios 300 --seed-offset "$set" --threads 2 \
      --variant "" --variant "planner.cfm-mppi-star.robot.$robot.refine.goal_plan_speed=1.2" \
      --title "CFM-MPPI* $size, $robot, goal plan, scenes $set" --out "$OUT/$size-$robot/set-$set"
  done
  python3 results/tools/two_set_rule.py "$OUT/$size-$robot" "$s1" "$s2" > "$OUT/$size-$robot/rule.txt"
  cat "$OUT/$size-$robot/rule.txt"
}
run mcu unicycle 57000 58000
run mcu double-integrator 57000 58000
run default unicycle 59000 60000
run default double-integrator 59000 60000
