#!/usr/bin/env bash
# The closed-loop figures of results/2026-12-16-speed (README.md there says what each is).
# Usage: results/2026-12-16-speed/run.sh [BIN]   (default: target/release/flowmppi)
# Resumable: every sweep keeps its finished runs. Suites are the ones of
# results/2026-12-16-300 (rebuilt there by its run.sh when missing), so the rows compare with
# that table scenario by scenario.
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "${1:-../../target/release/flowmppi}")
S300=../2026-12-16-300/suites
for env in ucy sdd; do
  [ -f "$S300/$env.suite" ] || (cd ../.. && "$BIN" data build-suite --max-goal-distance 0 --max-agent-speed 0 --env "$env" --out "results/2026-12-16-300/suites/$env.suite")
  [ -f "$S300/$env-clear.suite" ] ||
    (cd ../.. && "$BIN" data build-suite --max-goal-distance 0 --max-agent-speed 0 --env "$env" --min-path-clearance 0.5 --out "results/2026-12-16-300/suites/$env-clear.suite")
done
ENVS="sfm,sfm-noisy,ucy=$S300/ucy.suite,ucy-clear=$S300/ucy-clear.suite,sdd=$S300/sdd.suite,sdd-clear=$S300/sdd-clear.suite"

# 1. The unicycle's cells of the default tables again: its sine and cosine changed
#    (lanes::sincos), so every unicycle result moved by rounding. The double integrator's
#    cells do not use them; one of them is rerun to show that its rows are unchanged.
"$BIN" sweep --env "$ENVS" --planner cfm-mppi-star,mppi,cfm,cfm-mppi --dynamics unicycle \
  --scenarios 300 --seed-offset 0 --threads 2 --title "default configuration, unicycle, after the speed work" --out tables
"$BIN" sweep --env sfm --planner cfm-mppi-star --dynamics double-integrator \
  --scenarios 300 --seed-offset 0 --threads 2 --out tables-di-check

# 2. The microcontroller configuration (configs/mcu.toml) in closed loop on the reported
#    crowd scenes, both robots, beside the paper configuration of tables 1 and
#    results/2026-12-16-300.
"$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star,mppi --dynamics unicycle,double-integrator \
  --scenarios 300 --seed-offset 0 --threads 2 --planner-config ../../configs/mcu.toml \
  --title "microcontroller configuration" --out mcu

# 3. How configs/mcu.toml was chosen: held-out crowd scenes (sfm 4000-4299 and 4300-4599,
#    never reported elsewhere), flow schedules, rollouts per mode, and the safety weight.
C5='sampler.cold_schedule=[0.0,0.5,0.8,0.9,1.0]'
"$BIN" sweep --env sfm --dynamics unicycle,double-integrator --scenarios 300 --seed-offset 4000 \
  --planner-config ../../configs/mcu.toml --threads 2 --out choose/schedules \
  --variant "sampler.cold_schedule=[0.0,0.5,0.8,0.85,0.9,0.92,0.94,0.96,0.98,1.0];sampler.warm_schedule=[0.8,0.85,0.9,0.92,0.94,0.96,0.98,1.0]" \
  --variant "" \
  --variant "sampler.warm_schedule=[0.8,0.85,0.9,0.95,1.0]" \
  --variant "sampler.cold_schedule=[0.0,0.6,0.85,1.0];sampler.warm_schedule=[0.8,0.9,1.0]" \
  --variant "refine.samples=32" --variant "refine.samples=64" \
  --variant "refine.diversity_m=0" --variant "sampler.w_safe_scale=1.5" --variant "sampler.arrival_speed=0"
"$BIN" sweep --env sfm,sfm-noisy --dynamics unicycle --scenarios 300 --seed-offset 4300 \
  --planner-config ../../configs/mcu.toml --threads 2 --out choose/safety \
  --variant "" --variant "sampler.w_safe_scale=2.0" --variant "sampler.w_safe_scale=1.5" --variant "sampler.w_safe_scale=1.0"
# The paper configuration on the same held-out scenes, f32 and int8 model.
"$BIN" sweep --env sfm --dynamics unicycle,double-integrator --scenarios 300 --seed-offset 4000 \
  --threads 2 --out choose/paper-f32 --model ../../models/mlp-h128.f32.fmb
"$BIN" sweep --env sfm --dynamics unicycle,double-integrator --scenarios 300 --seed-offset 4000 \
  --threads 2 --out choose/paper-int8 --model ../../models/mlp-h128.fmb
