#!/usr/bin/env bash
# Remakes the third check of README.md: mlp-h64 with 64 samples on the four sets.
#   run3.sh BIN_EXP   (the release binary of a2c2c08 with exp-samples.patch applied)
exec "$(dirname "$0")/lead.sh" "$1" 64 h64-s64 "cfm-mcu, mlp-h64, 64 samples" --model h64/mlp-h64.fmb
