#!/usr/bin/env bash
# Five rounds, two builds in turn (c482d27 and 39aa80c, both native): CFM-MPPI* episode and
# fixed-step bench, both robots. Output: bench-39aa80c.txt (lines prefixed "head" for c482d27).
#   git worktree add /tmp/wt c482d27 && (cd /tmp/wt && cargo build --release -p flowmppi-host) && cp /tmp/wt/target/release/flowmppi /tmp/fm-head
#   cargo build --release -p flowmppi-host && cp target/release/flowmppi /tmp/fm-39aa80c
for r in 1 2 3 4 5; do for b in head 39aa80c; do for d in unicycle double-integrator; do
/tmp/fm-$b bench --episode --planner cfm-mppi-star --dynamics $d --iters 5 | sed "s/^/$b r$r /"
/tmp/fm-$b bench --planner cfm-mppi-star --dynamics $d --iters 30 | sed "s/^/$b r$r /"
done; done; done
