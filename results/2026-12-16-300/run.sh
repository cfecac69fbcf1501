#!/usr/bin/env bash
# The 300-scenario tables of the default configuration: 4 planners x 2 robots x sfm,
# sfm-noisy, UCY, UCY-clear, SDD, SDD-clear, scenarios 0..299, as one `flowmppi sweep` with
# no grid axis (one point). Resumable: finished runs in runs/ are kept.
# Usage: results/2026-12-16-300/run.sh [BIN] [extra sweep args, e.g. --planner-config FILE]
# Writes points.csv, summaries.txt, front.svg and runs/*.csv here; suites are rebuilt from
# ../shared/data into suites/ (deterministic, not committed).
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "${1:-../../target/release/flowmppi}")
shift || true
here=$PWD
mkdir -p suites
# Suites are built from the repository root so the default data path (../shared/data) is found.
for env in ucy sdd; do
  [ -f "suites/$env.suite" ] || (cd ../.. && "$BIN" data build-suite --max-goal-distance 0 --max-agent-speed 0 --env "$env" --out "$here/suites/$env.suite")
  [ -f "suites/$env-clear.suite" ] ||
    (cd ../.. && "$BIN" data build-suite --max-goal-distance 0 --max-agent-speed 0 --env "$env" --min-path-clearance 0.5 --out "$here/suites/$env-clear.suite")
done
"$BIN" sweep \
  --env sfm,sfm-noisy,ucy=suites/ucy.suite,ucy-clear=suites/ucy-clear.suite,sdd=suites/sdd.suite,sdd-clear=suites/sdd-clear.suite \
  --planner cfm-mppi-star,mppi,cfm,cfm-mppi --dynamics unicycle,double-integrator \
  --scenarios 300 --seed-offset 0 --threads 2 --title "default configuration, 300 scenarios" --out . "$@"
python3 ../tools/table.py points.csv > table.md
