#!/usr/bin/env bash
# Issue 15's speed check, side by side: CFM-MPPI*'s default before (OLD, without the
# warm-start restart) and after (NEW), both robots, interleaved rounds on one quiet machine.
# Each round: `bench --episode` (30 replays of scenario 0's 80 steps; the restart fires on
# some of them) and the single-step `bench` at step 1 (20 iterations).
# Usage: results/2026-12-20-report/bench.sh OLD_BIN NEW_BIN [ROUNDS]   (about 6 min)
set -euo pipefail
OLD=$(realpath "$1"); NEW=$(realpath "$2"); ROUNDS=${3:-3}
for r in $(seq "$ROUNDS"); do
  for d in unicycle double-integrator; do
    for b in OLD NEW; do
      bin=${!b}
      echo "round=$r bin=$b $("$bin" bench --planner cfm-mppi-star --dynamics "$d" --episode 2>/dev/null | tail -1)"
      echo "round=$r bin=$b $("$bin" bench --planner cfm-mppi-star --dynamics "$d" --at-step 1 --iters 20 2>/dev/null | tail -1)"
    done
  done
done
