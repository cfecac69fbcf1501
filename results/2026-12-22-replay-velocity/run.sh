#!/usr/bin/env bash
# How much of the replay suites' collisions is the observed velocity's noise? (issue 15)
# CFM-MPPI* and MPPI, both robots, the four reported replay suites (ucy, ucy-clear, sdd,
# sdd-clear: built here as `flowmppi report` builds them),
# scenes 0-299, built-in default configuration, with the observed velocities differenced over
# 4 steps (0.4 s) instead of 1 (`--replay-velocity-window 4`). The window-1 figures are the
# reported tables of ../2026-12-20-report-kept/ (same default, same suites, same core bits).
# About 25 min on two cores.
# Usage: results/2026-12-22-replay-velocity/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-22-replay-velocity
S=$OUT/suites
mkdir -p "$S"
# The reported suites, built as `flowmppi report` builds them when missing (same rules).
[ -f "$S/ucy.suite" ] || "$BIN" data build-suite --env ucy --out "$S/ucy.suite"
[ -f "$S/sdd.suite" ] || "$BIN" data build-suite --env sdd --out "$S/sdd.suite"
[ -f "$S/ucy-clear.suite" ] || "$BIN" data build-suite --env ucy --min-path-clearance 0.5 --out "$S/ucy-clear.suite"
[ -f "$S/sdd-clear.suite" ] || "$BIN" data build-suite --env sdd --min-path-clearance 0.5 --out "$S/sdd-clear.suite"
"$BIN" sweep --planner cfm-mppi-star,mppi --dynamics unicycle,double-integrator \
  --env "ucy=$S/ucy.suite,ucy-clear=$S/ucy-clear.suite,sdd=$S/sdd.suite,sdd-clear=$S/sdd-clear.suite" \
  --replay-velocity-window 4 --scenarios 300 --seed-offset 0 --variant "" --threads 2 \
  --title "replay, velocity over 0.4 s" --out "$OUT/sweep"
