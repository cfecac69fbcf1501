#!/usr/bin/env bash
# Where a firmware configuration's instructions go: runs it under QEMU with a TCG plugin that
# counts executed instructions per translation block (tbprof.c, QEMU's plugin API v1), then
# attributes them to functions with the ELF's debug info (prof.py: innermost inlined function,
# and the frame called from the planner's plan). The counts cover the whole run (start-up,
# stack painting and the replayed steps); divide by the steps for a per-step figure.
#
#   firmware/prof/profile.sh cfm-mcu        (after `cd firmware && cargo build --release --bins`)
#
# Needs gcc, qemu-system-arm with plugin support (Debian's has it), llvm-objdump and
# llvm-symbolizer.
set -euo pipefail
cd "$(dirname "$0")"
name=${1:?usage: profile.sh CONFIG}
out=${TMPDIR:-/tmp}/flowmppi-prof
mkdir -p "$out"
gcc -shared -fPIC -O2 -o "$out/libtbprof.so" tbprof.c
elf=../target/thumbv7em-none-eabihf/release/$name
TBPROF_OUT="$out/$name.tb" qemu-system-arm -machine mps2-an500 -cpu cortex-m7 -nographic -monitor none \
  -serial none -semihosting-config enable=on,target=native -icount shift=0 \
  -plugin "$out/libtbprof.so" -kernel "$elf" | grep '^fw config=' || true
python3 prof.py "$elf" "$out/$name.tb"
