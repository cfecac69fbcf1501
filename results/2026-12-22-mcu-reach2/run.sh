#!/usr/bin/env bash
# cfm-mcu (configs/mcu.toml, with the pair of ../2026-12-22-mcu-combined/), unicycle: the two
# reach levers that the rule of ../2026-12-22-mcu-reach/ left out, on top of it. Two sets of
# fresh crowd scenes, sfm and sfm-noisy, 300 each. About 5 min on two cores.
# Usage: results/2026-12-22-mcu-reach2/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-22-mcu-reach2
P=planner.cfm-mppi-star.robot.unicycle
results/tools/mcu_unicycle_sets.sh "$BIN" "$OUT" "cfm-mcu, unicycle, reach levers on the pair" 47000,48000 \
  "" "$P.cost.goal_weight=2.4;$P.cost.terminal_weight=2.4" \
  "$P.sampler.warm_schedule=[0.8, 0.87, 0.93, 0.97, 1.0]"
