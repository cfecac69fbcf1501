#!/usr/bin/env bash
# The follow-up of README.md at the microcontroller's size: cfm-mcu (configs/mcu.toml) per
# robot, sfm and sfm-noisy K..K+299, shipped against the kept plan (and, for the double
# integrator, the kept plan with every flow step guided). Resumable (the sweeps reuse runs/).
# Usage: results/2026-12-20-keep-plan/run-mcu.sh BIN K   (K = 30000, 31000)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
K=$2
O=results/2026-12-20-keep-plan
KEEP="refine.keep_previous_plan=true"
"$BIN" sweep --planner-config configs/mcu.toml --env sfm,sfm-noisy --planner cfm-mppi-star \
  --dynamics unicycle --scenarios 300 --seed-offset "$K" --variant "" --variant "$KEEP" \
  --threads 2 --out "$O/mcu-uni-$K"
"$BIN" sweep --planner-config configs/mcu.toml --env sfm,sfm-noisy --planner cfm-mppi-star \
  --dynamics double-integrator --scenarios 300 --seed-offset "$K" --variant "" --variant "$KEEP" \
  --variant "$KEEP;sampler.flow_reward=predicted;sampler.flow_guided_steps=15" \
  --threads 2 --out "$O/mcu-di-$K"
