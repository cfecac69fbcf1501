#!/usr/bin/env bash
# cfm-mcu's reported crowd cells (sfm, sfm-noisy 0-299, both robots) after it took the kept
# plan (and, on the double integrator, CFM-MPPI's guidance): configs/mcu.toml as now ("") and
# as it was before ("before": the same file with both changes undone by --set), in one sweep.
# Usage: results/2026-12-20-keep-plan/reported-mcu.sh BIN [THREADS]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
T=${2:-2}
D=planner.cfm-mppi-star.robot.double-integrator.sampler
BEFORE="refine.keep_previous_plan=false;$D.flow_reward=noisy;$D.flow_guided_steps=5"
"$BIN" sweep --planner-config configs/mcu.toml --env sfm,sfm-noisy --planner cfm-mppi-star \
  --scenarios 300 --variant "" --variant "$BEFORE" --threads "$T" --out results/2026-12-20-keep-plan/reported-mcu
