#!/usr/bin/env bash
# Runs the C example with each firmware configuration on firmware/scenario.bin and compares
# its lines with the firmware's golden output firmware/expected/<config>.txt, which
# tests/tests/firmware_replay.rs checks against the Rust host: control bits, cost bits, the
# hash of the whole planned sequence and its length must be the same, bit for bit. (The
# decimal `v=` and the firmware's `instr=` are left out: C and Rust print decimals
# differently, and instruction counts exist only under QEMU.)
set -euo pipefail
cd "$(dirname "$0")"
root=../..
status=0
for config in mppi-mcu mppi-paper cfm-mcu cfm-paper; do
  fields() { grep '^step=' | sed -E 's/ v=[^ ]*//; s/ instr=[0-9]+//'; }
  got=$(./episode "$root/firmware/scenario.bin" "$config" | fields)
  want=$(fields < "$root/firmware/expected/$config.txt")
  if [ "$got" = "$want" ] && [ -n "$got" ]; then
    echo "c example $config: $(echo "$got" | wc -l) steps, controls bit-identical to firmware/expected/$config.txt"
  else
    echo "c example $config: DIFFERS from firmware/expected/$config.txt"
    diff <(echo "$want") <(echo "$got") || true
    status=1
  fi
done
exit $status
