#!/usr/bin/env bash
# 300-scenario ablations of CFM-MPPI* in the crowd (sfm): the reference's world-axes model
# frame (--frame world) and the paper's warm start from the refined plan (--warm-from refined),
# each against the defaults (heading frame, warm start from the CFM sample; run.sh).
# Usage: results/2026-12-13-300/ablations.sh [BIN]. Writes ablations/<name>.csv and
# appends to ablations/summaries.txt.
set -euo pipefail
cd "$(dirname "$0")"
BIN=$(realpath "${1:-../../target/release/flowmppi}")
mkdir -p ablations
one() {
  set -euo pipefail
  read -r dyn opt val <<<"$1"
  name="sfm_${dyn}_cfm-mppi-star_${opt}-${val}"
  out="ablations/$name.csv"
  [ -s "$out" ] && return 0
  line=$("$BIN" eval --env sfm --scenarios 300 --dynamics "$dyn" --planner cfm-mppi-star --threads 1 \
    "--$opt" "$val" --out "$out.part" 2>"$out.log" | grep '^summary')
  mv "$out.part" "$out"
  echo "$line $opt=$val" >> ablations/summaries.txt
}
export -f one
export BIN
printf '%s\n' "double-integrator frame world" "unicycle frame world" \
  "double-integrator warm-from refined" "unicycle warm-from refined" | xargs -P 2 -I{} bash -c 'one "$@"' _ {}
