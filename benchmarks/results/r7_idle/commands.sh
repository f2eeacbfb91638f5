#!/bin/bash
# Round 7 (issue 12), measured after the merges with no helper running (2 cores): the blocked step kernel against
# round 6's (b0d05f6, a worktree at /tmp/old_b0d) side by side; granetc / LIGGGHTS 3.8; the 18k assembly to static at
# 100 kPa with round 6's default, round 7's default (the settling cap) and that with the continuation (2 threads);
# the 500-sphere RVE. The load is logged before each stage.
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
PY=${PY:-/work/main/.venv/bin/python}
L=benchmarks/results/r7_idle
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
OLD='{"settle_max_time_step_factor": null, "settle_contact_time_step_factor": null}'
CONT='{"continuation_stress_ratio": 1.4e-4}'
u start
# (the step A/B ran first, 22:28-22:33, with the blocked kernel: benchmarks/results/kernel_r7/step_ab_idle.log; the kernel was then reverted)
u liggghts; $PY benchmarks/bench_liggghts.py --sizes 5000 20000 80000 200000 --threads 1 2 --steps 500 --repeats 2 --out $L/liggghts.json > $L/liggghts.log 2>&1
u compress18k; $PY benchmarks/bench_dem.py --only compress --settings "$OLD" '{}' "$CONT" --repeats 1 --out $L/compress18k.json > $L/compress18k.log 2>&1
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols dt2 default default-cont --out $L/fire500.json > $L/fire500.log 2>&1
u end
