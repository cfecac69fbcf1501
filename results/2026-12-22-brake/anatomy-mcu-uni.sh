#!/usr/bin/env bash
# Why cfm-mcu's unicycle ends farther from the goal than the paper size on the reported sfm
# scenes 0-299 (issue 19's reach bound, missed by 0.16 m): `flowmppi anatomy`, configs/mcu.toml.
# Usage: results/2026-12-22-brake/anatomy-mcu-uni.sh BIN
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "$1")
O=results/2026-12-22-brake
"$BIN" anatomy --planner-config configs/mcu.toml --env sfm --dynamics unicycle \
  --planner cfm-mppi-star --scenarios 300 --threads 2 --out "$O/anatomy-mcu-uni"
"$BIN" anatomy --env sfm --dynamics unicycle --planner cfm-mppi-star --scenarios 300 \
  --threads 2 --out "$O/anatomy-paper-uni"
