#!/usr/bin/env bash
# The anatomy of CFM-MPPI*'s collisions and short episodes on the clear replay suites, with the
# built-in default (config_sha256 b683e3a5d990cb5d), both robots, scenarios 0..299: the episodes
# of ../2026-12-17-report-di/ (the collision counts equal its report.md). About 25 min on 2 cores.
# The suites are ../2026-12-17-report-di/suites/ (made by its run.sh; not committed).
# Usage: results/2026-12-17-clear-anatomy/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
S=results/2026-12-17-report-di/suites
for e in ucy sdd; do
  "$BIN" anatomy --env $e --suite $S/$e-clear.suite --planner cfm-mppi-star --scenarios 300 --threads 2 \
    --out results/2026-12-17-clear-anatomy/$e-clear
done
