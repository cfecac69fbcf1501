#!/usr/bin/env bash
# Why the margin collides more on UCY: `flowmppi anatomy` of CFM-MPPI* on the unicycle over the
# UCY check's suite (ucy-check/suites/ucy-off0125.suite, built by ucy-check.sh), the default
# and configs/prediction-margin.toml. About 6 min.
# Usage: results/2026-12-22-report-margin/anatomy-ucy.sh BIN
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
O=results/2026-12-22-report-margin
S=$O/ucy-check/suites/ucy-off0125.suite
"$BIN" anatomy --env ucy --suite "$S" --dynamics unicycle --planner cfm-mppi-star --scenarios 300 \
  --threads 2 --out "$O/anatomy-ucy-default"
"$BIN" anatomy --env ucy --suite "$S" --dynamics unicycle --planner cfm-mppi-star --scenarios 300 \
  --threads 2 --planner-config configs/prediction-margin.toml --out "$O/anatomy-ucy-margin"
