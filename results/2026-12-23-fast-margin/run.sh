#!/usr/bin/env bash
# README.md's plan: CFM-MPPI* (built-in default), both robots. Set 1 runs shipped, F1 and F2 on
# sfm, sfm-noisy 49000-49299 and sdd-off0125; set 2 runs shipped and the variant that set 1
# chose per robot on sfm, sfm-noisy 50000-50299, sdd-entry-off0375 and ucy-off00625.
# Resumable (the sweeps reuse runs/).
# Usage: results/2026-12-23-fast-margin/run.sh BIN SET   (SET = 1 or 2)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
SET=$2
O=results/2026-12-23-fast-margin
F1="cost.prediction_margin_gain=0.15;cost.prediction_margin_min_speed_mps=2"
F2="cost.prediction_margin_gain=0.3;cost.prediction_margin_min_speed_mps=2"
mkdir -p "$O/suites"
suite() { [ -f "$O/suites/$1.suite" ] || "$BIN" data build-suite "${@:2}" --out "$O/suites/$1.suite"; }
suite sdd-off0125 --env sdd --pick-offset 0.125
suite sdd-entry-off0375 --env sdd --min-path-clearance 0.5 --min-entry-clearance 1 --pick-offset 0.375
suite ucy-off00625 --env ucy --pick-offset 0.0625
results/tools/two_set_check.sh "$BIN" "$O" "$SET" double-integrator,unicycle \
  49000 sdd-off0125 50000 sdd-entry-off0375,ucy-off00625 "$F1" "$F2"
