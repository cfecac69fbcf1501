#!/usr/bin/env bash
# cfm-mcu (configs/mcu.toml), unicycle: three levers on its reach tail (issue 19). Two sets of
# fresh crowd scenes, sfm and sfm-noisy, 300 each. About 8 min on two cores.
# Usage: results/2026-12-22-mcu-reach/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-22-mcu-reach
P=planner.cfm-mppi-star.robot.unicycle
results/tools/mcu_unicycle_sets.sh "$BIN" "$OUT" "cfm-mcu, unicycle, reach levers" 43000,44000 \
  "" "$P.sampler.warm_schedule=[0.8, 0.87, 0.93, 0.97, 1.0]" \
  "$P.cost.goal_weight=2.4;$P.cost.terminal_weight=2.4" "$P.sampler.goal_weight=0.6"
