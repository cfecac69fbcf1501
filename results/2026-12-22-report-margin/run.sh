#!/usr/bin/env bash
# The reported tables after CFM-MPPI*'s default took the prediction margin on the unicycle
# (../2026-12-22-margin/): `flowmppi report` over the same matrix as ../2026-12-20-report-kept/
# (six planners x two robots x sfm, sfm-noisy, UCY, UCY-clear, SDD, SDD-clear x scenarios
# 0..299), then CFM-MPPI* on the entry-clear suites as in ../2026-12-20-report-kept/entry-clear.
# Every run whose key (resolved configuration, scenes, suite, model) is unchanged is taken from
# the earlier points.csv (--reuse); only CFM-MPPI*'s unicycle runs are evaluated again (about
# 20 min on two cores). runs/ and suites/ are not committed.
# Usage: results/2026-12-22-report-margin/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
O=results/2026-12-22-report-margin
"$BIN" report --out "$O" --threads 2 --bench-iters 0 --reuse results/2026-12-20-report-kept/points.csv
mkdir -p "$O/entry-clear/suites"
[ -f "$O/entry-clear/suites/ucy-entry-off05.suite" ] ||
  "$BIN" data build-suite --env ucy --min-path-clearance 0.5 --min-entry-clearance 1 --pick-offset 0.5 \
    --out "$O/entry-clear/suites/ucy-entry-off05.suite"
"$BIN" report --out "$O/entry-clear" --threads 2 --bench-iters 0 --planners cfm-mppi-star \
  --envs "ucy-entry,sdd-entry,ucy-entry-off05=$O/entry-clear/suites/ucy-entry-off05.suite" \
  --reuse results/2026-12-20-report-kept/entry-clear/points.csv
