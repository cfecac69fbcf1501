#!/usr/bin/env bash
# The confirmation of README.md (rule 2): the default against the screen's winner, CFM-MPPI*,
# both robots, on fresh crowd scenes sfm and sfm-noisy 24000-24299 (300 each). Resumable.
# Usage: results/2026-12-20-warm-strength/confirm.sh BIN WINNER   (WINNER: "KEY=VALUE;...")
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
O=results/2026-12-20-warm-strength
"$BIN" sweep --env sfm,sfm-noisy --planner cfm-mppi-star --scenarios 300 --seed-offset 24000 \
  --variant "" --variant "$2" --threads 2 --out "$O/confirm-24000"
