#!/usr/bin/env bash
# The check of README.md: cfm-mcu as shipped against cfm-mcu with the warm-start restart, both
# robots, sfm and sfm-noisy 25000-25299 (about 6 min on two cores). Resumable.
# Usage: results/2026-12-20-mcu-restart/run.sh BIN
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "$1")
"$BIN" sweep --planner-config ../../configs/mcu.toml --planner cfm-mppi-star \
  --dynamics unicycle,double-integrator --env sfm,sfm-noisy --scenarios 300 --seed-offset 25000 \
  --threads 2 --variant "" --variant "warm.restart_clearance_m=0.5" --out sweep
