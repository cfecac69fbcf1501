#!/usr/bin/env bash
# Three rounds, the two builds in turn: fixed-step bench and whole-episode bench, both robots.
set -e
# The two binaries, built from 023a6fc:
#   RUSTFLAGS="-C target-cpu=x86-64" cargo build --release -p flowmppi-host --target-dir /tmp/tsse
#   cp /tmp/tsse/release/flowmppi /tmp/fm-sse2
#   cargo build --release -p flowmppi-host && cp target/release/flowmppi /tmp/fm-native
# Output: bench-023a6fc.txt (stdout) and /tmp/benchout/episode-*.csv (copied to episode/).
mkdir -p /tmp/benchout
for r in 1 2 3; do
  for b in sse2 native; do
    for d in unicycle double-integrator; do
      /tmp/fm-$b bench --dynamics $d --iters 30 | sed "s/^/$b r$r /"
      /tmp/fm-$b bench --episode --dynamics $d --iters 5 --out /tmp/benchout/episode-$b-$d-r$r.csv | sed "s/^/$b r$r /"
    done
  done
done
