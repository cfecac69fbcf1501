#!/usr/bin/env bash
# Regenerates the figures in this folder with the shipped model (run from the repository root).
#  - guided-samples.svg: CFM-MPPI* in the social-force crowd, scenario 3, the 200 guided samples
#    at step 20 coloured by guidance block (w_safe 0.1 grey … 0.9 violet), as the paper's Fig. 3.
#  - warm-tau-{0,0.5}.svg: the same step with the warm start begun at flow time 0 (pure noise)
#    and 0.5; with 0.8 (the reference) it is guided-samples.svg. Together: the paper's Fig. 4.
set -euo pipefail
cargo build --release -q -p flowmppi-host
bin=target/release/flowmppi
out=docs/figures
$bin plot --env sfm --dynamics unicycle --planner cfm-mppi-star --scenario 3 --steps 20 --out $out/guided-samples.svg
for t in 0 0.5; do
  $bin plot --env sfm --dynamics unicycle --planner cfm-mppi-star --scenario 3 --steps 20 --warm-tau $t --out $out/warm-tau-$t.svg
done
