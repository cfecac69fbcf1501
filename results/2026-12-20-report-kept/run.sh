#!/usr/bin/env bash
# The reported tables after CFM-MPPI*'s default took the kept plan on the unicycle
# (../2026-12-20-keep-plan/): `flowmppi report` over the same matrix as ../2026-12-20-report/
# (six planners x two robots x sfm, sfm-noisy, UCY, UCY-clear, SDD, SDD-clear x scenarios
# 0..299). Every run whose key (resolved configuration, scenes, suite, model) is unchanged is
# taken from that folder's points.csv (--reuse); only CFM-MPPI*'s six unicycle runs are
# evaluated again (about 15 min on two cores). Extra arguments go to `report` (default
# `--bench-iters 0`: no timing pass).
# Usage: results/2026-12-20-report-kept/run.sh [BIN] [extra report args]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
shift || true
[ $# -gt 0 ] || set -- --bench-iters 0
"$BIN" report --out results/2026-12-20-report-kept --threads 2 \
  --reuse results/2026-12-20-report/points.csv "$@"
