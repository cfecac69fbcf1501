#!/usr/bin/env bash
# cfm-mcu's reported crowd cells (sfm, sfm-noisy, scenes 0-299, double integrator) with the
# restart ("", the adopted configs/mcu.toml) and without it (the old value set back), as the
# rule asks. About 2 min on two cores. Usage: results/2026-12-24-mcu-restart/reported.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
"$BIN" sweep --planner-config configs/mcu.toml --planner cfm-mppi-star --dynamics double-integrator \
  --env sfm,sfm-noisy --scenarios 300 --seed-offset 0 --threads 2 \
  --variant "" --variant "planner.cfm-mppi-star.robot.double-integrator.warm.restart_clearance_m=0" \
  --title "cfm-mcu, double integrator, reported scenes" --out results/2026-12-24-mcu-restart/reported
