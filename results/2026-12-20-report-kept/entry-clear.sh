#!/usr/bin/env bash
# A measurement, not a choice: CFM-MPPI*'s default with the unicycle's kept plan on the
# entry-clear suites of ../2026-12-20-entry-clear/ (same suites, same command). The double
# integrator's runs are unchanged and come from that folder by --reuse; the three unicycle
# runs are evaluated (about 8 min). runs/ and suites/ are not committed.
# Usage: results/2026-12-20-report-kept/entry-clear.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-20-report-kept/entry-clear
mkdir -p "$OUT/suites"
[ -f "$OUT/suites/ucy-entry-off05.suite" ] ||
  "$BIN" data build-suite --env ucy --min-path-clearance 0.5 --min-entry-clearance 1 --pick-offset 0.5 \
    --out "$OUT/suites/ucy-entry-off05.suite"
"$BIN" report --out "$OUT" --threads 2 --bench-iters 0 --planners cfm-mppi-star \
  --envs "ucy-entry,sdd-entry,ucy-entry-off05=$OUT/suites/ucy-entry-off05.suite" \
  --reuse results/2026-12-20-entry-clear/points.csv
