#!/usr/bin/env bash
# The sweep of README.md: CFM-MPPI* on the double integrator, the default and two speed-term
# variants, on a UCY clear suite disjoint from the reported one and on fresh crowd scenes.
# Then round 2 (C, D) on the same scenes, and the confirmation of D on fresh ones.
# Usage: results/2026-12-18-di-speed/run.sh [BIN]   (about 45 min on two cores)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
O=results/2026-12-18-di-speed
A="cost.speed_weight=1;cost.speed_limit_mps=1.0;cost.speed_zone_m=1.5"
B="cost.speed_weight=5;cost.speed_limit_mps=1.5;cost.speed_zone_m=1.0"
mkdir -p "$O/suites"
[ -f "$O/suites/ucy-clear-off05.suite" ] ||
  "$BIN" data build-suite --env ucy --out "$O/suites/ucy-clear-off05.suite" --min-path-clearance 0.5 --pick-offset 0.5
"$BIN" sweep --env "ucy-clear-off05=$O/suites/ucy-clear-off05.suite" --dynamics double-integrator \
  --planner cfm-mppi-star --scenarios 300 --variant "" --variant "$A" --variant "$B" --threads 2 --out "$O/ucy-clear-off05"
"$BIN" sweep --env sfm,sfm-noisy --dynamics double-integrator --planner cfm-mppi-star --scenarios 150 \
  --seed-offset 12000 --variant "" --variant "$A" --variant "$B" --threads 2 --out "$O/crowd-12000"
C="cost.speed_weight=1;cost.speed_limit_mps=1.0;cost.speed_zone_m=1.5;cost.speed_towards_humans=true"
D="cost.speed_weight=5;cost.speed_limit_mps=0.5;cost.speed_zone_m=1.5;cost.speed_towards_humans=true"
"$BIN" sweep --env "ucy-clear-off05=$O/suites/ucy-clear-off05.suite" --dynamics double-integrator \
  --planner cfm-mppi-star --scenarios 300 --variant "$C" --variant "$D" --threads 2 --out "$O/ucy-clear-off05-r2"
"$BIN" sweep --env sfm,sfm-noisy --dynamics double-integrator --planner cfm-mppi-star --scenarios 150 \
  --seed-offset 12000 --variant "$C" --variant "$D" --threads 2 --out "$O/crowd-12000-r2"
# The confirmation: the default against D on fresh scenes.
"$BIN" sweep --env sfm,sfm-noisy --dynamics double-integrator --planner cfm-mppi-star --scenarios 300 \
  --seed-offset 13000 --variant "" --variant "$D" --threads 2 --out "$O/confirm-13000"
