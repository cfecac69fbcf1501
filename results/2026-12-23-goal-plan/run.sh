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
  local cfg=-
  [ "$1" = mcu ] && cfg=configs/mcu.toml
  results/tools/cfm_star_two_sets.sh "$BIN" "$OUT/$1-$2" "$cfg" "$2" "$3" "$4" \
    "CFM-MPPI* $1, $2, goal plan" "refine.goal_plan_speed=1.2"
}
run mcu unicycle 57000 58000
run mcu double-integrator 57000 58000
run default unicycle 59000 60000
run default double-integrator 59000 60000
