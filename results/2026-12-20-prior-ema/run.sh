#!/usr/bin/env bash
# The closed-loop screen of README.md for one model blob: CFM-MPPI* (built-in default) on
# sfm, sfm-noisy 27000-27149 and ucy-off075, and cfm-mcu (configs/mcu.toml) on sfm,
# sfm-noisy 27000-27149, both robots. Resumable (the sweeps reuse their runs/).
# The paper size plans with a model's f32 blob, cfm-mcu with its int8 blob (as shipped).
# Usage: results/2026-12-20-prior-ema/run.sh BIN MODEL.f32.fmb MODEL.fmb LABEL [SEED_OFFSET N]
#   (SEED_OFFSET N: the confirmation's crowd scenes instead, e.g. 28000 300; then no UCY)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
F32=$(realpath "$2")
INT8=$(realpath "$3")
L=$4
K=${5:-27000}
N=${6:-150}
O=results/2026-12-20-prior-ema
mkdir -p "$O/suites"
[ -f "$O/suites/ucy-off075.suite" ] ||
  "$BIN" data build-suite --env ucy --pick-offset 0.75 --out "$O/suites/ucy-off075.suite"
"$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --scenarios "$N" --seed-offset "$K" \
  --model "$F32" --variant "" --threads 2 --out "$O/crowd-$K/$L"
if [ "$K" = 27000 ]; then
  "$BIN" sweep --env "ucy-off075=$O/suites/ucy-off075.suite" --planner cfm-mppi-star --scenarios 300 \
    --model "$F32" --variant "" --threads 2 --out "$O/ucy-off075/$L"
fi
"$BIN" sweep --planner-config configs/mcu.toml --env sfm,sfm-noisy --planner cfm-mppi-star --scenarios "$N" \
  --seed-offset "$K" --model "$INT8" --variant "" --threads 2 --out "$O/mcu-$K/$L"
