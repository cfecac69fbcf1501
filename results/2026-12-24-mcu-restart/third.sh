#!/usr/bin/env bash
# A third set of fresh crowd scenes for the double integrator's restart at the microcontroller
# size (reported only; README.md): sfm, sfm-noisy 67000-67299, adopted ("") against the old
# value. About 2 min on two cores. Usage: results/2026-12-24-mcu-restart/third.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
"$BIN" sweep --planner-config configs/mcu.toml --planner cfm-mppi-star --dynamics double-integrator \
  --env sfm,sfm-noisy --scenarios 300 --seed-offset 67000 --threads 2 \
  --variant "" --variant "planner.cfm-mppi-star.robot.double-integrator.warm.restart_clearance_m=0" \
  --title "cfm-mcu, double integrator, restart, scenes 67000" --out results/2026-12-24-mcu-restart/third
