#!/usr/bin/env bash
# One set of a two-set check with the pooled rule (e.g. ../2026-12-23-di-alpha/): CFM-MPPI* on
# the built-in default, for each robot of ROBOTS (comma-separated). Set 1 runs shipped and every
# VARIANT on sfm and sfm-noisy from seed K1 and on the replay suites SUITES1; set 2 runs shipped
# and the variant set 1 chose for that robot (none: the robot is skipped) from seed K2 on
# SUITES2. Suites are OUT/suites/NAME.suite, built by the caller. Writes the rule's verdicts
# (../tools/pooled_rule.py) to OUT/rule.txt. Resumable: the sweeps reuse their runs/.
# Usage: results/tools/two_set_check.sh BIN OUT SET ROBOTS K1 SUITES1 K2 SUITES2 VARIANT...
set -euo pipefail
BIN=$1 O=$2 SET=$3 K1=$5 S1=$6 K2=$7 S2=$8
IFS=, read -ra ROBOTS <<< "$4"
shift 8
RULE=(python3 results/tools/pooled_rule.py "$O" --robots "$(IFS=,; echo "${ROBOTS[*]}")"
  --set1 "$K1,$S1" --set2 "$K2,$S2" --variants "$@")
for D in "${ROBOTS[@]}"; do
  if [ "$SET" = 1 ]; then
    results/tools/sweep_set.sh "$BIN" "$O" "$D" "$K1" "$S1" "" "$@"
  else
    C=$("${RULE[@]}" --chosen "$D")
    [ -n "$C" ] || { echo "$D: nothing chosen on set 1, set 2 not run"; continue; }
    results/tools/sweep_set.sh "$BIN" "$O" "$D" "$K2" "$S2" "" "$C"
  fi
done
"${RULE[@]}" | tee "$O/rule.txt"
