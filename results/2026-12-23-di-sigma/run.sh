#!/usr/bin/env bash
# README.md's plan: CFM-MPPI* (built-in default), double integrator, the refinement's
# perturbation sigma. Set 1 runs shipped, A and B on sfm, sfm-noisy 55000-55299 and
# sdd-off0875; set 2 runs shipped and the variant set 1 chose on sfm, sfm-noisy 56000-56299,
# sdd-entry-off0875 and ucy-off01875. Resumable.
# Usage: results/2026-12-23-di-sigma/run.sh BIN SET   (SET = 1 or 2)
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
SET=$2
O=results/2026-12-23-di-sigma
P=planner.cfm-mppi-star.robot.double-integrator.refine.sigma
mkdir -p "$O/suites"
suite() { [ -f "$O/suites/$1.suite" ] || "$BIN" data build-suite "${@:2}" --out "$O/suites/$1.suite"; }
if [ "$SET" = 1 ]; then
  suite sdd-off0875 --env sdd --pick-offset 0.875
else
  suite sdd-entry-off0875 --env sdd --min-path-clearance 0.5 --min-entry-clearance 1 --pick-offset 0.875
  suite ucy-off01875 --env ucy --pick-offset 0.1875
fi
results/tools/two_set_check.sh "$BIN" "$O" "$SET" double-integrator \
  55000 sdd-off0875 56000 sdd-entry-off0875,ucy-off01875 "$P=[0.8, 0.8]" "$P=[1.2, 1.2]"
