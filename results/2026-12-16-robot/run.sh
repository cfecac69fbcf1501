#!/usr/bin/env bash
# The robot-facing runs: SDD on the suites a robot can finish (CFM-MPPI* and MPPI), the safety
# filter on every environment (CFM-MPPI*), and 20 long receding-horizon episodes per robot.
# Usage: results/2026-12-16-robot/run.sh [BIN] [OUT]; then python3 tables.py OUT > tables.md.
# Per-scenario CSVs go to OUT (default ./runs, not committed: they are deterministic and
# this script remakes them, about an hour on 2 cores). Resumable: finished CSVs are kept.
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "${1:-../../target/release/flowmppi}")
O=$(realpath -m "${2:-runs}")
mkdir -p "$O" suites
here=$PWD
# The new suites (the current rule), and the committed UCY suites (the old rule; identical for
# UCY, which has no unreachable goal or fast agent).
(cd ../.. && for e in ucy sdd; do
  [ -f "$here/suites/$e.suite" ] || "$BIN" data build-suite --env $e --out "$here/suites/$e.suite"
  [ -f "$here/suites/$e-clear.suite" ] || "$BIN" data build-suite --env $e --min-path-clearance 0.5 --out "$here/suites/$e-clear.suite"
done)
S=$here/suites
ev() {
  local out=$1; shift
  [ -f "$O/$out.csv" ] || "$BIN" eval "$@" --scenarios 300 --threads 2 --no-timing --out "$O/$out.csv" > "$O/$out.log" 2>&1
}
for d in unicycle double-integrator; do
  for p in cfm-mppi-star mppi; do
    ev sdd-$d-$p --env sdd --suite $S/sdd.suite --dynamics $d --planner $p
    ev sddc-$d-$p --env sdd --suite $S/sdd-clear.suite --dynamics $d --planner $p
  done
done
on="--set safety.enabled=true"
for d in unicycle double-integrator; do
  ev safe-sfm-$d --env sfm --dynamics $d --planner cfm-mppi-star $on
  ev safe-sfmn-$d --env sfm-noisy --dynamics $d --planner cfm-mppi-star $on
  ev safe-ucy-$d --env ucy --suite $S/ucy.suite --dynamics $d --planner cfm-mppi-star $on
  ev safe-ucyc-$d --env ucy --suite $S/ucy-clear.suite --dynamics $d --planner cfm-mppi-star $on
  ev safe-sdd-$d --env sdd --suite $S/sdd.suite --dynamics $d --planner cfm-mppi-star $on
  ev safe-sddc-$d --env sdd --suite $S/sdd-clear.suite --dynamics $d --planner cfm-mppi-star $on
done
for d in unicycle double-integrator; do
  for f in off on; do
    n=far-$d; extra=()
    if [ $f = on ]; then n=$n-safe; extra=(--set safety.enabled=true); fi
    [ -f "$O/$n.csv" ] || "$BIN" eval --env sfm-far --dynamics $d --planner cfm-mppi-star --scenarios 20 --threads 2 \
      --no-timing --set horizon.mode=receding "${extra[@]}" --out "$O/$n.csv" > "$O/$n.log" 2>&1
  done
done
python3 tables.py "$O" > tables.md
