#!/usr/bin/env bash
# Anatomy of CFM-MPPI*'s collisions on the reported clear replay suites (UCY-clear and
# SDD-clear, scenes 0-299, both robots, built-in default). Rebuilds the two suites as the
# report does (`data build-suite --min-path-clearance 0.5`) into suites/ (not committed),
# then runs `flowmppi anatomy` on each. About 12 min on two cores.
# Usage: results/2026-12-23-clear-anatomy/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-23-clear-anatomy
mkdir -p "$OUT/suites"
for env in ucy sdd; do
  "$BIN" data build-suite --env "$env" --min-path-clearance 0.5 --out "$OUT/suites/$env-clear.suite"
done
for env in ucy sdd; do
  "$BIN" anatomy --env "$env" --suite "$OUT/suites/$env-clear.suite" --dynamics unicycle,double-integrator \
    --planner cfm-mppi-star --scenarios 300 --threads 1 --out "$OUT/$env" &
done
wait
