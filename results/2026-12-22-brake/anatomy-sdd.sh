#!/usr/bin/env bash
# Why CFM-MPPI*'s double integrator (paper size, built-in default) collides on the fresh SDD
# suite sdd-off025 (10 of 300 with and without the braking plan): `flowmppi anatomy`.
# Usage: results/2026-12-22-brake/anatomy-sdd.sh BIN
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
O=results/2026-12-22-brake
"$BIN" anatomy --env sdd --suite "$O/suites/sdd-off025.suite" --dynamics double-integrator \
  --planner cfm-mppi-star --scenarios 300 --threads 2 --out "$O/anatomy-sdd-di"
