#!/usr/bin/env bash
# Held-out recording check: the shipped planners on UCY crowds_zara03, a recording that is not
# in ../shared/data (Trajectron-plus-plus, experiments/pedestrians/raw/raw/all_data/
# crowds_zara03.txt at commit 1031c7bd, Social-GAN format, 0.4 s rows; sha256 below).
# Builds the replay suites by the committed rule (all candidates: 271; with
# --min-path-clearance 0.5: 238) and evaluates, both robots:
#   cfm-mppi-star  built-in default          (config_sha256 824e903b88b4c3cb)
#   cfm-mppi-star  configs/reference.toml    (the reference's weights)
#   cfm-mppi-star  configs/mcu.toml          (cfm-mcu, the microcontroller planner)
#   mppi           built-in default
# Usage: run.sh ZARA03_FILE [BIN]   (resumable; CSVs under runs/, not committed)
set -euo pipefail
DATA=$(realpath "$1")
cd "$(dirname "$0")"
BIN=$(realpath "${2:-../../target/release/flowmppi}")
[ "$(sha256sum "$DATA" | cut -d' ' -f1)" = "$(cat zara03.sha256)" ] \
  || { echo "crowds_zara03.txt: sha256 differs from zara03.sha256" >&2; exit 1; }
mkdir -p runs
[ -f runs/zara03.suite ] || "$BIN" data build-suite --env replay --data "$DATA" --out runs/zara03.suite
[ -f runs/zara03-clear.suite ] || "$BIN" data build-suite --env replay --data "$DATA" \
  --min-path-clearance 0.5 --out runs/zara03-clear.suite
declare -A N=([zara03]=271 [zara03-clear]=238)
run() { # name planner config-args...
  local name=$1 planner=$2; shift 2
  for suite in zara03 zara03-clear; do
    for dyn in unicycle double-integrator; do
      local out="runs/$suite-$name-$dyn.csv"
      [ -f "$out" ] && continue
      local resume=(); [ -f "$out.partial" ] && resume=(--resume)
      "$BIN" eval --env replay --suite "runs/$suite.suite" --dynamics "$dyn" --planner "$planner" \
        --scenarios "${N[$suite]}" --no-timing --threads 2 --out "$out" "${resume[@]}" "$@" \
        2>&1 | grep '^summary' | sed "s/^/$suite $name $dyn /" | tee -a summaries.txt
    done
  done
}
run default cfm-mppi-star
run reference cfm-mppi-star --planner-config ../../configs/reference.toml
run mcu cfm-mppi-star --planner-config ../../configs/mcu.toml
run mppi mppi
# Why the default collides and ends short on the full suite (flowmppi anatomy: who moved into
# whom, how long the human had been seen, whether any candidate stayed clear).
[ -d anatomy ] || "$BIN" anatomy --env replay --suite runs/zara03.suite --dynamics unicycle,double-integrator \
  --planner cfm-mppi-star --scenarios 271 --threads 2 --out anatomy
python3 ../tools/csv_cells.py runs/*.csv > cells.md
