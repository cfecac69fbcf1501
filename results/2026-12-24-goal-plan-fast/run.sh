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
  local cfg=-
  [ "$1" = mcu ] && cfg=configs/mcu.toml
  results/tools/cfm_star_two_sets.sh "$BIN" "$OUT/$1-$2" "$cfg" "$2" "$3" "$4" \
    "CFM-MPPI* $1, $2, goal plan 2 m/s" "refine.goal_plan_speed=2.0"
}
run mcu unicycle 61000 62000
run mcu double-integrator 61000 62000
run default unicycle 63000 64000
run default double-integrator 63000 64000
