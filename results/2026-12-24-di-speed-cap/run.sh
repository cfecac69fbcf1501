#!/usr/bin/env bash
# Diagnostic, not a landing: what a 2 m/s speed cap on the double integrator does to the
# planners that ../2026-12-24-sfm-far/ found colliding at speed. `cap.patch` (against 35516c9)
# clamps the double integrator's speed to 2 m/s after every step, in the plant and in the
# planners' rollouts alike; nothing else changes.
#   far:   sfm-far, receding horizon, scenes 0..299 (the uncapped runs are ../2026-12-24-sfm-far/runs/)
#   crowd: sfm and sfm-noisy, the reported protocol, fresh scenes 68000..68299, capped and not
# for CFM-MPPI* as shipped (default) and cfm-mcu (configs/mcu.toml).
# Usage: run.sh BIN_BASE BIN_CAP   (resumable; CSVs under runs/, not committed)
set -euo pipefail
cd "$(dirname "$0")"
BASE=$(realpath "$1"); CAP=$(realpath "$2")
mkdir -p runs
one() { # out bin args...
  local out=$1 bin=$2; shift 2
  [ -f "$out" ] && return
  local resume=(); [ -f "$out.partial" ] && resume=(--resume)
  "$bin" eval --dynamics double-integrator --planner cfm-mppi-star --no-timing --threads 2 \
    --out "$out" "${resume[@]}" "$@" 2>&1 | grep '^summary' | sed "s|^|$(basename "$out" .csv) |" | tee -a summaries.txt
}
for name in mcu default; do
  cfg=(); [ $name = mcu ] && cfg=(--planner-config ../../configs/mcu.toml)
  for k in 0 100 200; do
    one "runs/far-$name-cap-s$k.csv" "$CAP" --env sfm-far --set horizon.mode=receding --scenarios 100 \
      --seed-offset $k "${cfg[@]}"
  done
  for env in sfm sfm-noisy; do
    for v in base cap; do
      bin=$BASE; [ $v = cap ] && bin=$CAP
      one "runs/$env-$name-$v.csv" "$bin" --env $env --scenarios 300 --seed-offset 68000 "${cfg[@]}"
    done
  done
done
