#!/usr/bin/env bash
# The full reproduction matrix of issue 16: `flowmppi report` over the paper's six planners
# (CFM-MPPI*, CFM-MPPI, CFM, Diff-MPPI*, Diff-MPPI, MPPI) x unicycle, double integrator x sfm,
# sfm-noisy, UCY, UCY-clear, SDD, SDD-clear x scenarios 0..299 (72 runs), on the built-in
# default configuration (diffusion planners: DDIM 50, last 10 steps guided, the reference).
# Resumable: finished runs in runs/ are kept (not committed; deterministic, this script remakes
# them). The UCY and SDD suites are built from ../shared/data into suites/ (not committed).
# 56 of the 72 runs have the same run key (resolved configuration, scenes, suite) as committed
# runs: pass `--reuse` for the points.csv files below to take them from there instead of
# evaluating them again (README.md says which were evaluated for this folder). Without
# `--reuse` the whole matrix takes about 6 h on two cores.
# Usage: results/2026-12-18-report-full/run.sh [BIN] [extra report args, e.g. --bench-iters 0]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
shift || true
"$BIN" report --out results/2026-12-18-report-full --threads 2 "$@"
