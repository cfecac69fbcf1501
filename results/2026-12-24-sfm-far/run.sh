#!/usr/bin/env bash
# Long crowd episodes as a robot would run them: `--env sfm-far` (400 steps = 40 s, goals
# 10-20 m away, up to 80 humans at the reference density) with a receding horizon (the full
# 80 steps at every step, `--set horizon.mode=receding`), scenes 0..N-1, both robots:
#   cfm-mppi-star  built-in default          (config_sha256 824e903b88b4c3cb before the --set)
#   cfm-mppi-star  configs/mcu.toml          (cfm-mcu, the microcontroller planner)
#   mppi           built-in default
# Scenes run in chunks of 100 (runs/far-NAME-ROBOT-sK.csv holds scenes K..K+99), so that a run
# can grow without redoing what it has.
# Usage: run.sh [N] [BIN]   (N a multiple of 100; resumable; CSVs under runs/, not committed)
set -euo pipefail
cd "$(dirname "$0")"
N=${1:-300}
BIN=$(realpath "${2:-../../target/release/flowmppi}")
mkdir -p runs
run() { # name planner config-args...
  local name=$1 planner=$2; shift 2
  for dyn in unicycle double-integrator; do
    for ((k = 0; k < N; k += 100)); do
      local out="runs/far-$name-$dyn-s$k.csv"
      [ -f "$out" ] && continue
      local resume=(); [ -f "$out.partial" ] && resume=(--resume)
      "$BIN" eval --env sfm-far --dynamics "$dyn" --planner "$planner" --scenarios 100 --seed-offset "$k" \
        --no-timing --threads 2 --set horizon.mode=receding --out "$out" "${resume[@]}" "$@" \
        2>&1 | grep '^summary' | sed "s/^/far $name $dyn s$k /" | tee -a summaries.txt
    done
  done
}
run default cfm-mppi-star
run mppi mppi
run mcu cfm-mppi-star --planner-config ../../configs/mcu.toml
# Why cfm-mcu's double integrator collides (the same episodes, rerun with the anatomy's records).
[ -d anatomy-mcu-di ] || "$BIN" anatomy --env sfm-far --dynamics double-integrator --planner cfm-mppi-star \
  --planner-config ../../configs/mcu.toml --set horizon.mode=receding --scenarios "$N" --threads 2 --out anatomy-mcu-di
python3 summary.py > table.md
