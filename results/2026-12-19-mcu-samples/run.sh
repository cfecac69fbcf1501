#!/usr/bin/env bash
# Remakes this folder's closed-loop figures (README.md). BIN: the release binary of main
# (a2c2c08); BIN_EXP: the same build with exp-samples.patch applied (EXP_S picks the sample
# count of the "mcu" size; unset, it is the shipped 40).
#   run.sh BIN BIN_EXP
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "$1"); BIN_EXP=$(realpath "$2")
C3='sampler.cold_schedule=[0.0,0.6,0.85,1.0]'
for set in 19000 20000; do
  "$BIN" sweep --planner-config ../../configs/mcu.toml --planner cfm-mppi-star \
    --dynamics unicycle,double-integrator --env sfm,sfm-noisy --scenarios 300 --seed-offset $set \
    --threads 2 --variant "" --variant "$C3" --title "cfm-mcu, 40 samples" --out set-$set/s40
  EXP_S=56 "$BIN_EXP" sweep --planner-config ../../configs/mcu.toml --planner cfm-mppi-star \
    --dynamics unicycle,double-integrator --env sfm,sfm-noisy --scenarios 300 --seed-offset $set \
    --threads 2 --variant "$C3" --title "cfm-mcu, 56 samples" --out set-$set/s56
done
