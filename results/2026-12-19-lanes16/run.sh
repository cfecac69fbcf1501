#!/usr/bin/env bash
# The side-by-side of README.md: OLD and NEW release binaries (built with the workspace's
# target-cpu=native on an AVX-512 machine), interleaved, 5 rounds, on an otherwise idle
# machine; then the bit-identity check of the closed loop. Writes bench.txt and bits/.
# Usage: results/2026-12-19-lanes16/run.sh OLD_BIN NEW_BIN [bits]  (bits: the check only)
set -euo pipefail
cd "$(dirname "$0")"
OLD=$(realpath "$1")
NEW=$(realpath "$2")
[ "${3:-}" = bits ] || : > bench.txt
[ "${3:-}" = bits ] || for r in 1 2 3 4 5; do
  for b in old new; do
    bin=$OLD
    [ $b = new ] && bin=$NEW
    for d in unicycle double-integrator; do
      "$bin" bench --planner cfm-mppi-star,mppi --dynamics $d --planner-config reference \
        --set horizon.mode=receding --iters 60 2>&1 | grep '^bench' | sed "s/^/$b r$r /" >> bench.txt
    done
  done
done
mkdir -p bits
for b in old new; do
  bin=$OLD
  [ $b = new ] && bin=$NEW
  for d in unicycle double-integrator; do
    for p in cfm-mppi-star mppi; do
      "$bin" eval --env sfm-noisy --dynamics $d --planner $p --scenarios 16 --threads 2 \
        --out "bits/$b-$d-$p.csv" > /dev/null 2>&1
      # Every column but the step timings (step_ms_*) must be equal.
      grep -v "^summary" "bits/$b-$d-$p.csv" | cut -d, -f1-11,15- > "bits/$b-$d-$p.det"
    done
  done
done
for f in bits/old-*.det; do cmp "$f" "bits/new-${f#bits/old-}" && echo "equal: ${f#bits/old-}"; done
