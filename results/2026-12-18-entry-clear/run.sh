#!/usr/bin/env bash
# Builds the entry-clear suites of README.md into suites/ (not committed) and runs the
# planners on them with `flowmppi report` into this folder (runs/ not committed; resumable).
# Usage: results/2026-12-18-entry-clear/run.sh [BIN] [--planners LIST] [extra report args]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
shift || true
OUT=results/2026-12-18-entry-clear
mkdir -p "$OUT/suites"
for env in ucy sdd; do
  [ -f "$OUT/suites/$env-entry.suite" ] ||
    "$BIN" data build-suite --env "$env" --min-path-clearance 0.5 --min-entry-clearance 1 --out "$OUT/suites/$env-entry.suite"
done
[ -f "$OUT/suites/ucy-entry-off05.suite" ] ||
  "$BIN" data build-suite --env ucy --min-path-clearance 0.5 --min-entry-clearance 1 --pick-offset 0.5 \
    --out "$OUT/suites/ucy-entry-off05.suite"
"$BIN" report --out "$OUT" --threads 2 --bench-iters 0 \
  --envs "ucy-entry=$OUT/suites/ucy-entry.suite,sdd-entry=$OUT/suites/sdd-entry.suite,ucy-entry-off05=$OUT/suites/ucy-entry-off05.suite" \
  "$@"
