#!/usr/bin/env bash
# The screen of README.md: CFM-MPPI*, both robots, on fresh crowd scenes (sfm, sfm-noisy
# 23000-23149) and the held-out UCY suite ucy-off025, for the variants given (round 1 by
# default). Resumable: the sweeps reuse what their runs/ already hold.
# Usage: results/2026-12-20-warm-strength/run.sh BIN [VARIANT ...]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
shift || true
O=results/2026-12-20-warm-strength
if [ $# -eq 0 ]; then set -- "" "warm.tau=0.6" "warm.tau=0.9"; fi
V=()
for v in "$@"; do V+=(--variant "$v"); done
mkdir -p "$O/suites"
[ -f "$O/suites/ucy-off025.suite" ] ||
  "$BIN" data build-suite --env ucy --pick-offset 0.25 --out "$O/suites/ucy-off025.suite"
"$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --scenarios 150 --seed-offset 23000 \
  "${V[@]}" --threads 2 --out "$O/crowd-23000"
"$BIN" sweep --env "ucy-off025=$O/suites/ucy-off025.suite" --planner cfm-mppi-star --scenarios 300 \
  "${V[@]}" --threads 2 --out "$O/ucy-off025"
