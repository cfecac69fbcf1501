#!/usr/bin/env bash
# README.md's plan: CFM-MPPI* (built-in default), both robots. Set 1 runs shipped, A and B on
# sfm, sfm-noisy 38000-38299 and sdd-off075; set 2 runs shipped and the variant that set 1
# chose per robot (rule.sh --chosen ROBOT) on sfm, sfm-noisy 39000-39299 and sdd-entry-off025.
# Resumable (the sweeps reuse runs/).
# Usage: results/2026-12-22-margin/run.sh BIN SET   (SET = 1 or 2)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
SET=$2
O=results/2026-12-22-margin
mkdir -p "$O/suites"
[ -f "$O/suites/sdd-off075.suite" ] || "$BIN" data build-suite --env sdd --pick-offset 0.75 --out "$O/suites/sdd-off075.suite"
[ -f "$O/suites/sdd-entry-off025.suite" ] ||
  "$BIN" data build-suite --env sdd --min-path-clearance 0.5 --min-entry-clearance 1 --pick-offset 0.25 \
    --out "$O/suites/sdd-entry-off025.suite"
for D in double-integrator unicycle; do
  if [ "$SET" = 1 ]; then
    K=38000 S=sdd-off075
    V=(--variant "" --variant "cost.prediction_margin_gain=0.15" --variant "cost.prediction_margin_gain=0.3")
  else
    K=39000 S=sdd-entry-off025
    C=$(bash "$O/rule.sh" --chosen "$D")
    [ -n "$C" ] || { echo "$D: nothing chosen on set 1, set 2 not run"; continue; }
    V=(--variant "" --variant "$C")
  fi
  "$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --dynamics "$D" --scenarios 300 \
    --seed-offset "$K" "${V[@]}" --threads 2 --out "$O/$D-$K"
  "$BIN" sweep --env "$S=$O/suites/$S.suite" --planner cfm-mppi-star --dynamics "$D" \
    --scenarios 300 "${V[@]}" --threads 2 --out "$O/$D-$S"
done
