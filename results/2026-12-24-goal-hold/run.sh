#!/usr/bin/env bash
# The goal hold (`goal_hold.radius_m`, core `goal_hold::GoalHold`) on and off, side by side.
# One setting, fixed before any run: radius 0.05 m, with the key's other defaults
# (clearance 0.6 m, look-ahead 20 steps = 2 s). Nothing else differs between a pair.
#   far:  `--env sfm-far --set horizon.mode=receding` (40 s, goals 10-20 m away), as
#         ../2026-12-24-sfm-far/: scenes 0-299 with the hold (its runs are the "off" side:
#         the same binary with the hold off gives their rows bit for bit), and fresh scenes
#         69000-69299 both ways for cfm-mcu.
#   8 s:  the paper protocol (shrinking horizon), sfm and sfm-noisy, fresh scenes
#         69300-69599, both ways, cfm-mcu and the default CFM-MPPI*.
# Usage: run.sh [BIN]   (resumable; CSVs under runs/, not committed)
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "${1:-../../target/release/flowmppi}")
HOLD=(--set goal_hold.radius_m=0.05)
mkdir -p runs
run() { # out-name env seed-offset planner extra-args...
  local name=$1 out="runs/$1.csv" env=$2 off=$3 planner=$4; shift 4
  [ -f "$out" ] && return 0
  local resume=(); [ -f "$out.partial" ] && resume=(--resume)
  "$BIN" eval --env "$env" --planner "$planner" --scenarios 300 --seed-offset "$off" --no-timing --threads 2 \
    --out "$out" "${resume[@]}" "$@" 2>&1 | grep '^summary' | sed "s/^/$name /" | tee -a summaries.txt
}
MCU=(--planner-config ../../configs/mcu.toml)
FAR=(--set horizon.mode=receding)
for dyn in unicycle double-integrator; do
  run "far-mcu-hold-$dyn-s0" sfm-far 0 cfm-mppi-star --dynamics $dyn "${MCU[@]}" "${FAR[@]}" "${HOLD[@]}"
  run "far-mcu-off-$dyn-s69000" sfm-far 69000 cfm-mppi-star --dynamics $dyn "${MCU[@]}" "${FAR[@]}"
  run "far-mcu-hold-$dyn-s69000" sfm-far 69000 cfm-mppi-star --dynamics $dyn "${MCU[@]}" "${FAR[@]}" "${HOLD[@]}"
done
for env in sfm sfm-noisy; do for dyn in unicycle double-integrator; do
  run "short-mcu-off-$env-$dyn-s69300" $env 69300 cfm-mppi-star --dynamics $dyn "${MCU[@]}"
  run "short-mcu-hold-$env-$dyn-s69300" $env 69300 cfm-mppi-star --dynamics $dyn "${MCU[@]}" "${HOLD[@]}"
done; done
for dyn in unicycle double-integrator; do
  run "far-default-hold-$dyn-s0" sfm-far 0 cfm-mppi-star --dynamics $dyn "${FAR[@]}" "${HOLD[@]}"
  run "far-mppi-hold-$dyn-s0" sfm-far 0 mppi --dynamics $dyn "${FAR[@]}" "${HOLD[@]}"
done
for env in sfm sfm-noisy; do for dyn in unicycle double-integrator; do
  run "short-default-off-$env-$dyn-s69300" $env 69300 cfm-mppi-star --dynamics $dyn
  run "short-default-hold-$env-$dyn-s69300" $env 69300 cfm-mppi-star --dynamics $dyn "${HOLD[@]}"
done; done
