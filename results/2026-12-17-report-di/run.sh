#!/usr/bin/env bash
# The reproduction report of the built-in default after CFM-MPPI*'s double-integrator guidance
# change (../2026-12-17-di-guidance-1200/): `flowmppi report` over the four shipped planners
# (CFM, CFM-MPPI, CFM-MPPI*, MPPI) x unicycle, double integrator x sfm, sfm-noisy, UCY,
# UCY-clear, SDD, SDD-clear x scenarios 0..299 (48 runs, about 1.5 h on two cores), then the
# README's generated section. Resumable: finished runs in runs/ are kept (not committed;
# deterministic, this script remakes them). The UCY and SDD suites are built from
# ../shared/data into suites/ (not committed).
# Only 6 runs differ from ../2026-12-17-report/: add `--reuse results/2026-12-17-report/points.csv`
# to take the other 42 from there (README.md says how this folder was made).
# Usage: results/2026-12-17-report-di/run.sh [BIN] [extra report args, e.g. --shard 0/4]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
shift || true
"$BIN" report --planners cfm-mppi-star,cfm-mppi,cfm,mppi --out results/2026-12-17-report-di --threads 2 --readme README.md "$@"
