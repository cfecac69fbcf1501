#!/usr/bin/env bash
# cfm-mcu's reported crowd cells of the double integrator (sfm, sfm-noisy 0-299) after it took
# the braking plan: configs/mcu.toml as now ("") and as before ("before": the braking plan
# undone by --set), in one sweep.
# Usage: results/2026-12-22-brake/reported-mcu.sh BIN [THREADS]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
T=${2:-2}
"$BIN" sweep --planner-config configs/mcu.toml --env sfm,sfm-noisy --planner cfm-mppi-star \
  --dynamics double-integrator --scenarios 300 --variant "" \
  --variant "planner.cfm-mppi-star.robot.double-integrator.refine.keep_braking_plan=false" \
  --threads "$T" --out results/2026-12-22-brake/reported-mcu
