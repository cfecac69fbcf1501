#!/usr/bin/env bash
# cfm-mcu (configs/mcu.toml), unicycle: how many of its few flow steps the guidance bends
# (issue 19). Two sets of fresh crowd scenes, sfm and sfm-noisy, 300 each; four variants.
# About 6 min on two cores. Usage: results/2026-12-22-mcu-guided-steps/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-22-mcu-guided-steps
results/tools/mcu_unicycle_sets.sh "$BIN" "$OUT" "cfm-mcu, unicycle, guided flow steps" 41000,42000 \
  "" "sampler.flow_guided_steps=3" "sampler.flow_guided_steps=2" "sampler.flow_guided_steps=1"
