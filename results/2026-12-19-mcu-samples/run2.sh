#!/usr/bin/env bash
# Remakes the second check of README.md (48 samples). BIN: the release binary of main
# (a2c2c08); BIN_EXP: the same build with exp-samples.patch applied (EXP_S picks the sample
# count of the "mcu" size; unset, it is the shipped 40).
#   run.sh BIN BIN_EXP
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "$1"); BIN_EXP=$(realpath "$2")
for set in 21000 22000; do
  "$BIN" sweep --planner-config ../../configs/mcu.toml --planner cfm-mppi-star \
    --dynamics unicycle,double-integrator --env sfm,sfm-noisy --scenarios 300 --seed-offset $set \
    --threads 2 --variant "" --title "cfm-mcu, 40 samples" --out set-$set/s40
  EXP_S=48 "$BIN_EXP" sweep --planner-config ../../configs/mcu.toml --planner cfm-mppi-star \
    --dynamics unicycle,double-integrator --env sfm,sfm-noisy --scenarios 300 --seed-offset $set \
    --threads 2 --variant "" --title "cfm-mcu, 48 samples" --out set-$set/s48
done
