#!/usr/bin/env bash
# Remakes the third check of README.md: mlp-h64 with 64 samples on the four sets.
# BIN_EXP: the release binary of a2c2c08 with exp-samples.patch applied.
#   run3.sh BIN_EXP
set -euo pipefail
cd "$(dirname "$0")"
BIN_EXP=$(realpath "$1")
for set in 19000 20000 21000 22000; do
  EXP_S=64 "$BIN_EXP" sweep --planner-config ../../configs/mcu.toml --planner cfm-mppi-star \
    --dynamics unicycle,double-integrator --env sfm,sfm-noisy --scenarios 300 --seed-offset $set \
    --threads 2 --model h64/mlp-h64.fmb --variant "" --title "cfm-mcu, mlp-h64, 64 samples" \
    --out set-$set/h64-s64
done
