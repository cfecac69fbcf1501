#!/usr/bin/env bash
# Issue 15's speed check, side by side: CFM-MPPI*'s default on the unicycle without the
# prediction margin (the default before) and with it (the default now), one binary,
# interleaved rounds on one quiet machine. Each round: `bench --episode` (30 replays of
# scenario 0's 80 steps) and the full-horizon single step at step 1 (30 iterations).
# Usage: results/2026-12-22-report-margin/bench.sh BIN [ROUNDS]   (about 4 min)
set -euo pipefail
BIN=$(realpath "$1"); ROUNDS=${2:-3}
OFF=planner.cfm-mppi-star.robot.unicycle.cost.prediction_margin_gain=0
for r in $(seq "$ROUNDS"); do
  for v in before after; do
    set_args=()
    [ "$v" = before ] && set_args=(--set "$OFF")
    echo "round=$r config=$v $("$BIN" bench --planner cfm-mppi-star --dynamics unicycle --episode "${set_args[@]}" 2>/dev/null | tail -1)"
    echo "round=$r config=$v $("$BIN" bench --planner cfm-mppi-star --dynamics unicycle --at-step 1 --iters 30 "${set_args[@]}" 2>/dev/null | tail -1)"
  done
done
