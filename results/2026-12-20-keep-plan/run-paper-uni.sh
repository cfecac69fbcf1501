#!/usr/bin/env bash
# The second paper-size follow-up of README.md: CFM-MPPI* (built-in default) on the unicycle
# with and without the kept plan, sfm and sfm-noisy K..K+299, and ucy-off0875 when K = 34000.
# Resumable (the sweeps reuse runs/).
# Usage: results/2026-12-20-keep-plan/run-paper-uni.sh BIN K   (K = 34000, 35000)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
K=$2
O=results/2026-12-20-keep-plan
V=(--variant "" --variant "refine.keep_previous_plan=true")
"$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --dynamics unicycle --scenarios 300 \
  --seed-offset "$K" "${V[@]}" --threads 2 --out "$O/paper-uni-$K"
if [ "$K" = 34000 ]; then
  mkdir -p "$O/suites"
  [ -f "$O/suites/ucy-off0875.suite" ] ||
    "$BIN" data build-suite --env ucy --pick-offset 0.875 --out "$O/suites/ucy-off0875.suite"
  "$BIN" sweep --env "ucy-off0875=$O/suites/ucy-off0875.suite" --planner cfm-mppi-star \
    --dynamics unicycle --scenarios 300 "${V[@]}" --threads 2 --out "$O/paper-uni-ucy-off0875"
fi
