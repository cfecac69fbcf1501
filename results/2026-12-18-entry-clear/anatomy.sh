#!/usr/bin/env bash
# `flowmppi anatomy` of CFM-MPPI*'s collisions on the entry-clear suites: one run per collided
# scene (`--seed-offset K --scenarios 1`, the same episode as the report's row K), the scenes
# read from runs/ (made by run.sh). Writes anatomy/<suite>_<robot>_<K>/ and anatomy/collisions.csv (all of them, with the suite).
# Usage: results/2026-12-18-entry-clear/anatomy.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/flowmppi}")
D=results/2026-12-18-entry-clear
jobs=()
for f in "$D"/runs/*_cfm-mppi-star_*.csv; do
  b=$(basename "$f"); suite=${b%%_*}; rest=${b#*_}; robot=${rest%%_*}
  for k in $(awk -F, 'NR>1 && $6==1 {print $1}' "$f"); do
    jobs+=("$suite $robot $k")
  done
done
run_one() {
  set -- $1
  local env=ucy; [[ $1 == sdd* ]] && env=sdd
  "$BIN" anatomy --env $env --suite "$D/suites/$1.suite" --dynamics "$2" --planner cfm-mppi-star \
    --seed-offset "$3" --scenarios 1 --threads 1 --out "$D/anatomy/$1_$2_$3" > /dev/null
}
export -f run_one; export BIN D
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c 'run_one "{}"'
first=1
for d in "$D"/anatomy/*/; do
  run=$(basename "$d")
  if [ $first = 1 ]; then echo "suite,$(head -1 "$d/collisions.csv")"; first=0; fi
  tail -n +2 "$d/collisions.csv" | sed "s/^/${run%%_*},/"
done > "$D/anatomy/collisions.csv"
