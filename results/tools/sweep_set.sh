#!/usr/bin/env bash
# One set of a two-set check (e.g. ../2026-12-23-fast-margin/): CFM-MPPI* on the built-in
# default, robot ROBOT, 300 scenes per cell, every VARIANT (a `--set` list; "" is shipped) on
# sfm and sfm-noisy from seed OFFSET, into OUT/ROBOT-OFFSET, and on each replay suite
# OUT/suites/NAME.suite, into OUT/ROBOT-NAME. Resumable: the sweeps reuse their runs/.
# Usage: results/tools/sweep_set.sh BIN OUT ROBOT OFFSET NAME[,NAME...] VARIANT...
set -euo pipefail
BIN=$1 O=$2 D=$3 K=$4
IFS=, read -ra S <<< "$5"
shift 5
V=()
for v in "$@"; do V+=(--variant "$v"); done
"$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --dynamics "$D" --scenarios 300 \
  --seed-offset "$K" "${V[@]}" --threads 2 --out "$O/$D-$K"
for s in "${S[@]}"; do
  "$BIN" sweep --env "$s=$O/suites/$s.suite" --planner cfm-mppi-star --dynamics "$D" \
    --scenarios 300 "${V[@]}" --threads 2 --out "$O/$D-$s"
done
