#!/usr/bin/env bash
# Remakes the fourth check of README.md: 56 samples, the shipped 4-step cold schedule.
# BIN_EXP: the release binary of a2c2c08 with exp-samples.patch applied.
#   run4.sh BIN_EXP
set -euo pipefail
cd "$(dirname "$0")"
BIN_EXP=$(realpath "$1")
for set in 19000 20000 21000 22000; do
  EXP_S=56 "$BIN_EXP" sweep --planner-config ../../configs/mcu.toml --planner cfm-mppi-star \
    --dynamics unicycle,double-integrator --env sfm,sfm-noisy --scenarios 300 --seed-offset $set \
    --threads 2 --variant "" --title "cfm-mcu, 56 samples, 4 cold steps" --out set-$set/s56-cold4
done
