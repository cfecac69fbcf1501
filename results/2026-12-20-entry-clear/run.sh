#!/usr/bin/env bash
# CFM-MPPI* with the current default (the warm-start restart, ../2026-12-20-warm-strength/) on
# the entry-clear suites of ../2026-12-18-entry-clear/ (ucy-entry, sdd-entry, ucy-entry-off05),
# both robots: a measurement of the adopted default against issue 15's clear-suite target;
# nothing is chosen here. runs/ and suites/ are not committed (resumable; about 15 min).
# Usage: results/2026-12-20-entry-clear/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-20-entry-clear
mkdir -p "$OUT/suites"
[ -f "$OUT/suites/ucy-entry-off05.suite" ] ||
  "$BIN" data build-suite --env ucy --min-path-clearance 0.5 --min-entry-clearance 1 --pick-offset 0.5 \
    --out "$OUT/suites/ucy-entry-off05.suite"
"$BIN" report --out "$OUT" --threads 2 --bench-iters 0 --planners cfm-mppi-star \
  --envs "ucy-entry,sdd-entry,ucy-entry-off05=$OUT/suites/ucy-entry-off05.suite"
