#!/usr/bin/env bash
# Speed, side by side, interleaved rounds on one quiet machine: CFM-MPPI*'s default with the
# build before the prediction margin existed (OLD: 81c1a3d, whose bits eb3dbb2 kept) and with
# this one (NEW), and NEW
# with the margin on (configs/prediction-margin.toml's k = 0.15), both robots. Each round:
# the full-horizon step at episode step 1 (`bench --at-step 1`, 30 iterations) and
# `bench --episode` (30 replays of scenario 0's 80 steps).
# Usage: results/2026-12-22-report-margin/bench.sh OLD NEW [ROUNDS]   (about 6 min)
set -euo pipefail
OLD=$(realpath "$1"); NEW=$(realpath "$2"); ROUNDS=${3:-3}
ON=cost.prediction_margin_gain=0.15
for r in $(seq "$ROUNDS"); do
  for d in unicycle double-integrator; do
    for v in old new new-margin; do
      bin=$NEW; set_args=()
      [ "$v" = old ] && bin=$OLD
      [ "$v" = new-margin ] && set_args=(--set "$ON")
      echo "round=$r build=$v $("$bin" bench --planner cfm-mppi-star --dynamics "$d" --at-step 1 --iters 30 "${set_args[@]}" 2>/dev/null | tail -1)"
      echo "round=$r build=$v $("$bin" bench --planner cfm-mppi-star --dynamics "$d" --episode "${set_args[@]}" 2>/dev/null | tail -1)"
    done
  done
done
