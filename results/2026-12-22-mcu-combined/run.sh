#!/usr/bin/env bash
# cfm-mcu, unicycle: today's two adopted changes together against each alone and neither, on
# fresh crowd scenes (two sets) and on the reported scenes. About 10 min on two cores.
# Usage: results/2026-12-22-mcu-combined/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-22-mcu-combined
P=planner.cfm-mppi-star.robot.unicycle.sampler
results/tools/mcu_unicycle_sets.sh "$BIN" "$OUT" "cfm-mcu, unicycle, guided steps x goal guidance" 45000,46000,0 \
  "" "$P.goal_weight=0.3" "$P.flow_guided_steps=4" "$P.flow_guided_steps=4;$P.goal_weight=0.3"
