#!/usr/bin/env bash
# One lead check of README.md on the four sets 19000-22000: cfm-mcu with EXP_S samples, into
# set-*/OUT/. BIN_EXP: the release binary of a2c2c08 with exp-samples.patch applied; any
# further arguments go to each sweep (e.g. --model h64/mlp-h64.fmb).
#   lead.sh BIN_EXP EXP_S OUT TITLE [SWEEP ARGS...]
set -euo pipefail
cd "$(dirname "$0")"
BIN_EXP=$(realpath "$1"); S=$2; OUT=$3; TITLE=$4; shift 4
for set in 19000 20000 21000 22000; do
  EXP_S=$S "$BIN_EXP" sweep --planner-config ../../configs/mcu.toml --planner cfm-mppi-star \
    --dynamics unicycle,double-integrator --env sfm,sfm-noisy --scenarios 300 --seed-offset $set \
    --threads 2 --variant "" --title "$TITLE" --out set-$set/$OUT "$@"
done
