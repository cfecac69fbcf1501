#!/usr/bin/env bash
# Why cfm-mcu's double integrator collides on the reported sfm scenes 0-299 (the one cell of
# issue 19's closed-loop bound it misses after the kept plan): `flowmppi anatomy`, configs/mcu.toml.
# Usage: results/2026-12-20-keep-plan/anatomy-mcu-di.sh BIN
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
"$BIN" anatomy --planner-config configs/mcu.toml --env sfm --dynamics double-integrator \
  --planner cfm-mppi-star --scenarios 300 --threads 2 --out results/2026-12-20-keep-plan/anatomy-mcu-di
