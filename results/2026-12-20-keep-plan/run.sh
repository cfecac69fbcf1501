#!/usr/bin/env bash
# One set of README.md's plan: CFM-MPPI* (built-in default) and cfm-mcu (configs/mcu.toml),
# both robots, with and without refine.keep_previous_plan, on sfm and sfm-noisy K..K+299
# (and ucy-off0375 for the paper size when K = 28000). Resumable (the sweeps reuse runs/).
# Usage: results/2026-12-20-keep-plan/run.sh BIN K [SIZES]   (SIZES: "paper mcu" by default;
#   the confirmation ran "paper" only, since the screen did not favour the kept plan at mcu)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
K=$2
SIZES=${3:-paper mcu}
O=results/2026-12-20-keep-plan
V=(--variant "" --variant "refine.keep_previous_plan=true")
if [[ " $SIZES " == *" paper "* ]]; then
  "$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --scenarios 300 --seed-offset "$K" \
    "${V[@]}" --threads 2 --out "$O/paper-$K"
fi
if [[ " $SIZES " == *" mcu "* ]]; then
  "$BIN" sweep --planner-config configs/mcu.toml --env sfm,sfm-noisy --planner cfm-mppi-star \
    --scenarios 300 --seed-offset "$K" "${V[@]}" --threads 2 --out "$O/mcu-$K"
fi
if [ "$K" = 28000 ] && [[ " $SIZES " == *" paper "* ]]; then
  mkdir -p "$O/suites"
  [ -f "$O/suites/ucy-off0375.suite" ] ||
    "$BIN" data build-suite --env ucy --pick-offset 0.375 --out "$O/suites/ucy-off0375.suite"
  "$BIN" sweep --env "ucy-off0375=$O/suites/ucy-off0375.suite" --planner cfm-mppi-star \
    --scenarios 300 "${V[@]}" --threads 2 --out "$O/paper-ucy-off0375"
fi
