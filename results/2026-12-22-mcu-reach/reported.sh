#!/usr/bin/env bash
# cfm-mcu's reported crowd cells (sfm, sfm-noisy, scenes 0-299, unicycle) with the adopted goal
# guidance ("") and without it (0.3, as before), as the rule asks. About 2 min on two cores.
# Usage: results/2026-12-22-mcu-reach/reported.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
"$BIN" sweep --planner-config configs/mcu.toml --planner cfm-mppi-star --dynamics unicycle \
  --env sfm,sfm-noisy --scenarios 300 --seed-offset 0 --threads 2 \
  --variant "" --variant "planner.cfm-mppi-star.robot.unicycle.sampler.goal_weight=0.3" \
  --title "cfm-mcu, unicycle, reported scenes" --out results/2026-12-22-mcu-reach/reported
