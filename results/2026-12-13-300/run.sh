#!/usr/bin/env bash
# 300-scenario closed-loop runs of issue 6: every planner x robot x environment, one scenario
# at a time per process (--threads 1), two processes side by side on the 2-vCPU machine.
# Usage: results/2026-12-13-300/run.sh [BIN]   (BIN defaults to target/release/flowmppi)
# Writes <env>_<dynamics>_<planner>.csv and appends the summary line to summaries.txt.
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "${1:-../../target/release/flowmppi}")
here=$PWD
# Suites are built from the repository root so the default data path (../shared/data) is found.
for env in ucy sdd; do
  [ -f "$env.suite" ] || (cd ../.. && "$BIN" data build-suite --max-goal-distance 0 --max-agent-speed 0 --env "$env" --out "$here/$env.suite")
done
jobs=()
for planner in cfm-mppi-star cfm cfm-mppi mppi; do
  for env in sfm sfm-noisy ucy sdd; do
    for dyn in unicycle double-integrator; do
      jobs+=("$planner $env $dyn")
    done
  done
done
one() {
  set -euo pipefail
  read -r planner env dyn <<<"$1"
  out="${env}_${dyn}_${planner}.csv"
  [ -s "$out" ] && return 0
  case $env in
    ucy|sdd) src=(--env "$env" --suite "$env.suite") ;;
    *) src=(--env "$env" --scenarios 300) ;;
  esac
  line=$("$BIN" eval "${src[@]}" --dynamics "$dyn" --planner "$planner" --threads 1 \
    --out "$out.part" 2>"$out.log" | grep '^summary')
  mv "$out.part" "$out"
  echo "$line" >> summaries.txt
}
export -f one
export BIN
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c 'one "$@"' _ {}
