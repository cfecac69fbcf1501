#!/usr/bin/env bash
# A check on recordings after the fact (not part of the rule): cfm-mcu's double integrator on
# the reported UCY and SDD suites (offset 0), with the braking plan (as shipped now) and
# without it (--set), 300 scenes each.
# Usage: results/2026-12-22-brake/replay-mcu.sh BIN
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
O=results/2026-12-22-brake
mkdir -p "$O/suites"
for E in ucy sdd; do
  [ -f "$O/suites/$E.suite" ] || "$BIN" data build-suite --env "$E" --out "$O/suites/$E.suite"
done
"$BIN" sweep --planner-config configs/mcu.toml --env "ucy=$O/suites/ucy.suite,sdd=$O/suites/sdd.suite" \
  --planner cfm-mppi-star --dynamics double-integrator --scenarios 300 --variant "" \
  --variant "planner.cfm-mppi-star.robot.double-integrator.refine.keep_braking_plan=false" \
  --threads 2 --out "$O/replay-mcu"
