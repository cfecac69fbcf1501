#!/usr/bin/env bash
# Side-by-side desktop timing of two `flowmppi` release binaries (issue 19), one core,
# interleaved rounds: `run.sh OLD_BIN NEW_BIN [ROUNDS]` from the repository root, with nothing
# else running. Appends to bench.txt here; each line is `round=R build=old|new` then the
# bench line. The summary table of README.md is made by summary.py from that file.
set -euo pipefail
old=$1 new=$2 rounds=${3:-6}
out="$(dirname "$0")/bench.txt"
for r in $(seq "$rounds"); do
  for dyn in unicycle double-integrator; do
    for b in old new; do
      bin=$old; [ "$b" = new ] && bin=$new
      RUST_BACKTRACE=0 "$bin" bench --planner cfm-mppi-star,mppi --dynamics "$dyn" \
        --planner-config configs/reference.toml --set horizon.mode=receding --iters 40 |
        grep '^bench' | sed "s/^/round=$r build=$b /" >> "$out"
    done
  done
done
