#!/bin/bash
# Round 9 (issue 12, integrator): the spin limit once the settling stalls (spin_time_step_limit = "stall") against
# round 8's protocol (spin_time_step_limit = None), paired per seed, on the seeds of round 7's stored fixed-step rows
# (the "today" column), 500 spheres, 1 thread; 2026-12-17 03:06-03:12 UTC, load 5-7 (two helpers running).
# Measured first on a scratch copy of settle9's c72e81a with the same stall rule behind an environment switch; the
# committed rule reproduces its steps (verify_1e5.log: the default on the 100 kPa seeds, step for step).
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg
R=benchmarks/results; O=$R/r9_stall9
P='{"stall": {"spin_time_step_limit": "stall"}, "r8": {"spin_time_step_limit": null}}'
run() { python $R/r9_settle9/run_seeds.py $R/r7/$1.json $O/stall_$2.json "$P" > $O/stall_$2.log 2>&1; }
run exp2_1e5 1e5 & run exp1_1e4 1e4_s0 & run exp3_1e4_seeds10-19 1e4_s10 & wait
run exp4_1e6 1e6 & run exp6_1e7 1e7 & wait
python $R/r9_settle9/summary.py $O/stall > $O/summary.log
python $R/r9_settle9/run_seeds.py $R/r7/exp2_1e5.json $O/verify_1e5.json '{"default": {}}' > $O/verify_1e5.log
# the lattice: python $R/r9_settle9/lattice.py '{"default": {}}'
