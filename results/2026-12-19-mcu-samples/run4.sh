#!/usr/bin/env bash
# Remakes the fourth check of README.md: 56 samples, the shipped 4-step cold schedule.
#   run4.sh BIN_EXP   (the release binary of a2c2c08 with exp-samples.patch applied)
exec "$(dirname "$0")/lead.sh" "$1" 56 s56-cold4 "cfm-mcu, 56 samples, 4 cold steps"
