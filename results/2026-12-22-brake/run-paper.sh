#!/usr/bin/env bash
# README.md's plan at the paper size: CFM-MPPI* (built-in default), both robots, sfm and
# sfm-noisy K..K+299 and a new SDD suite (sdd-off025 with K = 36000, sdd-off075 with 37000),
# shipped against the braking plan. Resumable (the sweeps reuse runs/).
# Usage: results/2026-12-22-brake/run-paper.sh BIN K   (K = 36000, 37000)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
K=$2
O=results/2026-12-22-brake
case $K in 36000) S=sdd-off025 P=0.25 ;; 37000) S=sdd-off075 P=0.75 ;; *) echo "K: 36000 or 37000" >&2; exit 2 ;; esac
mkdir -p "$O/suites"
[ -f "$O/suites/$S.suite" ] || "$BIN" data build-suite --env sdd --pick-offset "$P" --out "$O/suites/$S.suite"
V=(--variant "" --variant "refine.keep_braking_plan=true")
for D in unicycle double-integrator; do
  "$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --dynamics "$D" --scenarios 300 \
    --seed-offset "$K" "${V[@]}" --threads 2 --out "$O/paper-$D-$K"
  "$BIN" sweep --env "$S=$O/suites/$S.suite" --planner cfm-mppi-star --dynamics "$D" \
    --scenarios 300 "${V[@]}" --threads 2 --out "$O/paper-$D-$S"
done
