#!/usr/bin/env bash
# The check of README.md: builds the two held-out suites into suites/ (not committed) and runs
# both variants with `flowmppi sweep` into sweep/ (runs/ not committed; resumable).
# Usage: results/2026-12-19-di-replay-guidance/run.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
OUT=results/2026-12-19-di-replay-guidance
mkdir -p "$OUT/suites"
for env in ucy sdd; do
  [ -f "$OUT/suites/$env-off05.suite" ] ||
    "$BIN" data build-suite --env "$env" --pick-offset 0.5 --out "$OUT/suites/$env-off05.suite"
done
"$BIN" sweep --env "ucy-off05=$OUT/suites/ucy-off05.suite,sdd-off05=$OUT/suites/sdd-off05.suite" \
  --planner cfm-mppi-star --dynamics double-integrator --scenarios 300 \
  --variant "" \
  --variant "sampler.flow_reward=predicted;sampler.flow_guided_steps=15;sampler.w_safe_scale=2.5" \
  --threads 2 --out "$OUT/sweep"
