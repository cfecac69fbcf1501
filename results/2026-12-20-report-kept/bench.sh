#!/usr/bin/env bash
# Issue 15's speed check, side by side: CFM-MPPI*'s default on the unicycle without the kept
# plan (--set refine.keep_previous_plan=false: the default before) and with it (the default
# now), one binary, interleaved rounds on one quiet machine. Each round: `bench --episode`
# (30 replays of scenario 0's 80 steps) and the single-step `bench` at step 1 (20 iterations;
# step 1 is the first that has a plan to keep).
# Usage: results/2026-12-20-report-kept/bench.sh BIN [ROUNDS]   (about 4 min)
set -euo pipefail
BIN=$(realpath "$1"); ROUNDS=${2:-3}
for r in $(seq "$ROUNDS"); do
  for v in before after; do
    set_args=()
    [ "$v" = before ] && set_args=(--set refine.keep_previous_plan=false)
    echo "round=$r config=$v $("$BIN" bench --planner cfm-mppi-star --dynamics unicycle --episode "${set_args[@]}" 2>/dev/null | tail -1)"
    echo "round=$r config=$v $("$BIN" bench --planner cfm-mppi-star --dynamics unicycle --at-step 1 --iters 20 "${set_args[@]}" 2>/dev/null | tail -1)"
  done
done
