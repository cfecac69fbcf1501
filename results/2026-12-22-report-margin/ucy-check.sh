#!/usr/bin/env bash
# A check, not a choice (decided before it ran: whatever it shows, the default stays as the
# rule of ../2026-12-22-margin/ left it): the reported UCY cell got worse with the margin
# (5 -> 8 collisions of 300) and no UCY scene was in the rule's sets. So CFM-MPPI* on the
# unicycle, with and without the margin, on a UCY suite at pick offset 0.125 (2,073 candidates
# for 300 picks, so about a quarter of its scenes are also in the reported suite at offset 0 or
# in the offset-0.25 one used before; the rest have not been run). About 5 min.
# Usage: results/2026-12-22-report-margin/ucy-check.sh BIN
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
O=results/2026-12-22-report-margin/ucy-check
mkdir -p "$O/suites"
[ -f "$O/suites/ucy-off0125.suite" ] || "$BIN" data build-suite --env ucy --pick-offset 0.125 --out "$O/suites/ucy-off0125.suite"
"$BIN" sweep --env "ucy-off0125=$O/suites/ucy-off0125.suite" --planner cfm-mppi-star --dynamics unicycle \
  --scenarios 300 --variant "" --variant "planner.cfm-mppi-star.robot.unicycle.cost.prediction_margin_gain=0" \
  --threads 2 --out "$O"
