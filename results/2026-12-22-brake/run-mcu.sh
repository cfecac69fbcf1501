#!/usr/bin/env bash
# README.md's plan at the microcontroller's size: cfm-mcu (configs/mcu.toml), both robots,
# sfm and sfm-noisy K..K+299, shipped against the braking plan. Resumable (sweeps reuse runs/).
# Usage: results/2026-12-22-brake/run-mcu.sh BIN K   (K = 36000, 37000)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
K=$2
O=results/2026-12-22-brake
for D in unicycle double-integrator; do
  "$BIN" sweep --planner-config configs/mcu.toml --env sfm,sfm-noisy --planner cfm-mppi-star \
    --dynamics "$D" --scenarios 300 --seed-offset "$K" --variant "" \
    --variant "refine.keep_braking_plan=true" --threads 2 --out "$O/mcu-$D-$K"
done
