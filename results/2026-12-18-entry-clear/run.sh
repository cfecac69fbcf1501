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
# ucy-entry and sdd-entry: the report builds them by name into suites/ (the same bytes as
# `data build-suite --env ucy|sdd --min-path-clearance 0.5 --min-entry-clearance 1`).
[ -f "$OUT/suites/ucy-entry-off05.suite" ] ||
  "$BIN" data build-suite --env ucy --min-path-clearance 0.5 --min-entry-clearance 1 --pick-offset 0.5 \
    --out "$OUT/suites/ucy-entry-off05.suite"
"$BIN" report --out "$OUT" --threads 2 --bench-iters 0 \
  --envs "ucy-entry,sdd-entry,ucy-entry-off05=$OUT/suites/ucy-entry-off05.suite" \
  "$@"
