#!/usr/bin/env bash
# README.md's rule on the sweeps here (../tools/pooled_rule.py with this study's cells and
# variants, as pre-registered: without the crowd bounds of the amendment). Extra arguments
# (e.g. `--chosen ROBOT`) go to pooled_rule.py.
set -euo pipefail
cd "$(dirname "$0")/../.."
exec python3 results/tools/pooled_rule.py results/2026-12-22-margin --set1 38000,sdd-off075 \
  --set2 39000,sdd-entry-off025 --no-crowd-bounds \
  --variants "cost.prediction_margin_gain=0.15" "cost.prediction_margin_gain=0.3" "$@"
