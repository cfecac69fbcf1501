#!/usr/bin/env bash
# Builds the firmware, runs every configuration under QEMU (mps2-an500, Cortex-M7), and checks
# or rewrites what the runs measure.
#
#   firmware/measure.sh            check: each run exits 0, its output equals the committed
#                                  golden firmware/expected/<config>.txt (controls, costs and
#                                  sequence hashes exactly; instruction counts, sizes and stack
#                                  within 1 %, see TOLERANCE_PCT), so does the table in
#                                  memory-budget.md, and the MCU configurations meet their
#                                  targets
#   firmware/measure.sh --write    rewrite the golden files and the table (after a core change)
#
# Fresh outputs go to $FLOWMPPI_FW_OUT (default firmware/target/fw-out), one <config>.txt each;
# tests/tests/firmware_replay.rs compares the host's controls with them when that variable is
# set. Needs qemu-system-arm (`apt-get install -y --no-install-recommends qemu-system-arm`) and
# the thumbv7em-none-eabihf target.
set -euo pipefail
cd "$(dirname "$0")"
FW=$(pwd)
ROOT=$(cd .. && pwd)
MODE=check
case "${1:-}" in
  "") ;;
  --write) MODE=write ;;
  *) echo "usage: $0 [--write]" >&2; exit 2 ;;
esac

# Configuration name (= binary) and kind: "mcu" must meet the MCU targets (CI fails otherwise),
# "paper" is not checked.
CONFIGS=("mppi-mcu mcu" "mppi-mcu-ziggurat mcu" "mppi-paper paper" "cfm-mcu mcu" "cfm-paper paper")
# MCU targets: instructions per plan() (≈100 ms at 480 MHz), RAM (static + stack), flash.
MAX_INSTR=48000000
MAX_RAM=$((256 * 1024))
MAX_FLASH=$((1024 * 1024))

# Where cargo puts the ELF files (CARGO_TARGET_DIR is honoured, relative to this directory).
TARGET_DIR=${CARGO_TARGET_DIR:-target}
OUT=${FLOWMPPI_FW_OUT:-$FW/target/fw-out}
mkdir -p "$OUT"
QEMU=(qemu-system-arm -machine mps2-an500 -cpu cortex-m7 -nographic -monitor none -serial none
  -semihosting-config enable=on,target=native -icount shift=0 -kernel)

command -v qemu-system-arm >/dev/null || { echo "measure.sh: qemu-system-arm not found" >&2; exit 1; }
# Source paths end up in the image (panic locations), so the checkout's folder would change
# flash sizes and, through layout, instruction counts: map them to fixed names
# (cargo merges these with the rustflags of .cargo/config.toml).
export CARGO_TARGET_THUMBV7EM_NONE_EABIHF_RUSTFLAGS="--remap-path-prefix=$ROOT=/flowmppi --remap-path-prefix=${CARGO_HOME:-$HOME/.cargo}=/cargo"
cargo build --release --locked --bins

# Controls, costs and sequence hashes must equal the goldens bit for bit. Instruction counts,
# sizes and stack depths are exact for one binary, but the binary itself depends a little on
# the checkout's path (cargo derives symbol hashes from it, and LLVM's inlining order follows
# them: about 0.1 % of instructions and a few bytes between two clones), so in check mode
# they are compared within TOLERANCE_PCT.
TOLERANCE_PCT=1
MEASURED='instr|instr_median|instr_max|text|rodata|data|bss|uninit|stack_build|stack_plan|stack_other|stack_bytes|static_ram|flash|measured_instr'
results_only() { sed -E "s/ ($MEASURED)=[0-9]+//g" "$1"; }
# Every measured key=value of $2 within TOLERANCE_PCT of the same one of $1, line by line.
close_counts() {
  paste -d '\n' "$1" "$2" | awk -v tol="$TOLERANCE_PCT" -v keys="^($MEASURED)=" '
    NR % 2 == 1 { n = split($0, a, " "); next }
    {
      m = split($0, b, " ")
      for (i = 1; i <= m && i <= n; i++) {
        if (b[i] !~ keys) continue
        split(a[i], x, "="); split(b[i], y, "=")
        d = y[2] - x[2]; if (d < 0) d = -d
        if (d > tol / 100 * (x[2] > 0 ? x[2] : 1)) { print "  " a[i] " -> " b[i] > "/dev/stderr"; bad = 1 }
      }
    }
    END { exit bad }'
}
# The table of memory-budget.md compared the same way: exact but for the measured columns.
close_tables() {
  paste -d '\n' <(echo "$1") <(echo "$2") | awk -v tol="$TOLERANCE_PCT" -F'|' '
    NR % 2 == 1 { n = split($0, a, "|"); line = $0; next }
    {
      m = split($0, b, "|")
      if (m != n) { bad = 1; next }
      for (i = 1; i <= m; i++) {
        x = a[i]; y = b[i]; sub(/ \(.*/, "", x); sub(/ \(.*/, "", y)
        if (i >= 4 && i <= 9 && x ~ /^ *[0-9]+ *$/ && y ~ /^ *[0-9]+ *$/) {
          x += 0; y += 0; d = y - x; if (d < 0) d = -d
          if (d > tol / 100 * (x > 0 ? x : 1)) bad = 1
        } else if (a[i] != b[i]) bad = 1
      }
    }
    END { exit bad }'
}

fail=0
rows=()
for entry in "${CONFIGS[@]}"; do
  read -r name kind <<<"$entry"
  elf=$TARGET_DIR/thumbv7em-none-eabihf/release/$name
  rc=0
  timeout 600 "${QEMU[@]}" "$elf" >"$OUT/$name.txt" || rc=$?
  cat "$OUT/$name.txt"
  if [ "$rc" != 0 ]; then
    echo "measure.sh: $name exited with status $rc" >&2
    fail=1
    continue
  fi
  line=$(grep "^fw config=$name steps=" "$OUT/$name.txt") || { echo "measure.sh: $name printed no summary" >&2; fail=1; continue; }
  get() { sed -n "s/.* $1=\([0-9]*\).*/\1/p" <<<"$line"; }
  steps=$(get steps); med=$(get instr_median); max=$(get instr_max)
  stack=$(get stack_bytes); sram=$(get static_ram); flash=$(get flash)
  ram=$((sram + stack))
  verdict="-"
  if [ "$kind" != paper ]; then
    missed=()
    [ "$max" -le "$MAX_INSTR" ] || missed+=("instr")
    [ "$ram" -le "$MAX_RAM" ] || missed+=("RAM")
    [ "$flash" -le "$MAX_FLASH" ] || missed+=("flash")
    if [ ${#missed[@]} = 0 ]; then verdict="yes"; else verdict="no (${missed[*]})"; fi
    if [ "$kind" = mcu ] && [ ${#missed[@]} != 0 ]; then
      echo "measure.sh: $name misses the MCU targets (${missed[*]}): instr_max $max (<= $MAX_INSTR)," \
        "RAM $ram (<= $MAX_RAM), flash $flash (<= $MAX_FLASH)" >&2
      fail=1
    fi
  fi
  kib() { awk -v b="$1" 'BEGIN { printf "%.1f", b / 1024 }'; }
  rows+=("| $name | $steps | $med | $max | $stack | $sram | $ram ($(kib "$ram") KiB) | $flash ($(kib "$flash") KiB) | $verdict |")
  golden=expected/$name.txt
  if [ "$MODE" = write ]; then
    cp "$OUT/$name.txt" "$golden"
  elif ! diff -u <(results_only "$golden") <(results_only "$OUT/$name.txt"); then
    echo "measure.sh: $name output differs from $golden (run firmware/measure.sh --write after an intended core change)" >&2
    fail=1
  elif ! close_counts "$golden" "$OUT/$name.txt"; then
    echo "measure.sh: $name measurements moved more than $TOLERANCE_PCT % from $golden" >&2
    fail=1
  fi
done

table=$(
  echo "| config | steps | instr median | instr max | stack bytes | static RAM bytes | RAM total | flash | meets MCU targets |"
  echo "|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
)
BEGIN='<!-- BEGIN measured by firmware/measure.sh; do not edit by hand -->'
END='<!-- END measured -->'
budget=$ROOT/memory-budget.md
committed=$(awk -v begin="$BEGIN" -v end="$END" '$0 == end { inside = 0 } inside { print } $0 == begin { inside = 1 }' "$budget")
if [ "$MODE" = write ]; then
  tmp=$(mktemp)
  awk -v begin="$BEGIN" -v end="$END" -v table="$table" '
    $0 == begin { print; print table; skip = 1; next }
    $0 == end { skip = 0 }
    !skip { print }' "$budget" >"$tmp"
  mv "$tmp" "$budget"
  echo "measure.sh: wrote firmware/expected/*.txt and the table in memory-budget.md"
elif [ "$(wc -l <<<"$committed")" != "$(wc -l <<<"$table")" ] || ! close_tables "$committed" "$table"; then
  echo "measure.sh: memory-budget.md does not match the measurement:" >&2
  diff <(echo "$committed") <(echo "$table") >&2 || true
  fail=1
fi
[ "$fail" = 0 ] && echo "measure.sh: ok ($MODE)"
exit "$fail"
