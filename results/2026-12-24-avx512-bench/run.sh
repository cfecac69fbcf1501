#!/usr/bin/env bash
# Issue 19's desktop timings on a 2-vCPU AMD EPYC VM with AVX-512 (Zen 5, cpu family 26),
# one core, nothing else running: `run.sh BASE_BIN NEW_BIN [ROUNDS]` from the repository root.
#   BASE_BIN: release build of eead120 (the issue's "where we stand": no --planner-config, its
#             built-in configuration is the reference's).
#   NEW_BIN:  release build of this commit.
# Interleaved rounds; each line of bench.txt is `round=R build=base|new|new-h80` then the bench
# line. base and new time the same work: the paper configuration at step 1 (H = 79, warm).
# new-h80 is the issue's target measure: the paper configuration with a receding horizon at
# step 1, the longest warm plan (MPPI: H = 80; CFM: 79, the model's 80 steps less one step of
# velocity history). summary.py prints the table of README.md.
set -euo pipefail
base=$1 new=$2 rounds=${3:-5}
out="$(dirname "$0")/bench.txt"
for r in $(seq "$rounds"); do
  for dyn in unicycle double-integrator; do
    RUST_BACKTRACE=0 "$base" bench --planner cfm-mppi-star,mppi --dynamics "$dyn" --at-step 1 --iters 40 |
      grep '^bench' | sed "s/^/round=$r build=base /" >> "$out"
    RUST_BACKTRACE=0 "$new" bench --planner cfm-mppi-star,mppi --dynamics "$dyn" --at-step 1 --iters 40 \
      --planner-config configs/reference.toml | grep '^bench' | sed "s/^/round=$r build=new /" >> "$out"
    RUST_BACKTRACE=0 "$new" bench --planner cfm-mppi-star,mppi --dynamics "$dyn" --at-step 1 --iters 40 \
      --planner-config configs/reference.toml --set horizon.mode=receding |
      grep '^bench' | sed "s/^/round=$r build=new-h80 /" >> "$out"
  done
done
