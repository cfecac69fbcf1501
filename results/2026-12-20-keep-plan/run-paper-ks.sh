#!/usr/bin/env bash
# The paper-size follow-up of README.md: CFM-MPPI* (built-in default) against KS (the kept
# plan with every w_safe x 1.2), both robots, sfm and sfm-noisy K..K+299, and ucy-off0625
# when K = 32000. Resumable (the sweeps reuse runs/).
# Usage: results/2026-12-20-keep-plan/run-paper-ks.sh BIN K   (K = 32000, 33000)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
K=$2
O=results/2026-12-20-keep-plan
KS="refine.keep_previous_plan=true;sampler.w_safe_scale=3;planner.cfm-mppi-star.robot.double-integrator.sampler.w_safe_scale=4.8"
V=(--variant "" --variant "$KS")
"$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --scenarios 300 --seed-offset "$K" \
  "${V[@]}" --threads 2 --out "$O/paper-ks-$K"
if [ "$K" = 32000 ]; then
  mkdir -p "$O/suites"
  [ -f "$O/suites/ucy-off0625.suite" ] ||
    "$BIN" data build-suite --env ucy --pick-offset 0.625 --out "$O/suites/ucy-off0625.suite"
  "$BIN" sweep --env "ucy-off0625=$O/suites/ucy-off0625.suite" --planner cfm-mppi-star \
    --scenarios 300 "${V[@]}" --threads 2 --out "$O/paper-ks-ucy-off0625"
fi
