#!/usr/bin/env bash
# One cell of a two-set check (e.g. ../2026-12-24-goal-plan-fast/): CFM-MPPI* on ROBOT, sfm and
# sfm-noisy, 300 scenes per cell, shipped (the `""` variant) against one SETTING (a key under
# `planner.cfm-mppi-star.robot.ROBOT.`, e.g. `refine.goal_plan_speed=2.0`), from seed offsets
# SET1 and SET2 into CELL/set-SET, titled "TITLE, scenes SET"; then ../tools/two_set_rule.py's
# verdict into CELL/rule.txt. CONFIG is a planner configuration file, or `-` for the built-in
# default. Resumable: the sweeps reuse their runs/.
# Usage: results/tools/cfm_star_two_sets.sh BIN CELL CONFIG ROBOT SET1 SET2 TITLE SETTING
set -euo pipefail
BIN=$1 CELL=$2 CONFIG=$3 ROBOT=$4 SET1=$5 SET2=$6 TITLE=$7 SETTING=$8
cfg=()
[ "$CONFIG" = - ] || cfg=(--planner-config "$CONFIG")
for set in "$SET1" "$SET2"; do
  "$BIN" sweep "${cfg[@]}" --planner cfm-mppi-star --dynamics "$ROBOT" \
    --env sfm,sfm-noisy --scenarios 300 --seed-offset "$set" --threads 2 \
    --variant "" --variant "planner.cfm-mppi-star.robot.$ROBOT.$SETTING" \
    --title "$TITLE, scenes $set" --out "$CELL/set-$set"
done
python3 "$(dirname "$0")/two_set_rule.py" "$CELL" "$SET1" "$SET2" > "$CELL/rule.txt"
cat "$CELL/rule.txt"
