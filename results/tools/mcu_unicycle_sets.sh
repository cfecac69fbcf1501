#!/usr/bin/env bash
# The microcontroller checks' sweeps (e.g. ../2026-12-22-mcu-reach/): cfm-mcu
# (configs/mcu.toml), CFM-MPPI*, unicycle, sfm and sfm-noisy, 300 scenes per cell, every
# VARIANT (a `--set` list; "" is shipped) from each seed OFFSET, into OUT/set-OFFSET, titled
# "TITLE, scenes OFFSET". Resumable: the sweeps reuse their runs/.
# Usage: results/tools/mcu_unicycle_sets.sh BIN OUT TITLE OFFSET[,OFFSET...] VARIANT...
set -euo pipefail
BIN=$1 OUT=$2 TITLE=$3
IFS=, read -ra SETS <<< "$4"
shift 4
V=()
for v in "$@"; do V+=(--variant "$v"); done
for set in "${SETS[@]}"; do
  "$BIN" sweep --planner-config configs/mcu.toml --planner cfm-mppi-star --dynamics unicycle \
    --env sfm,sfm-noisy --scenarios 300 --seed-offset "$set" --threads 2 \
    "${V[@]}" --title "$TITLE, scenes $set" --out "$OUT/set-$set"
done
