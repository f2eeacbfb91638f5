#!/bin/bash
# Round 7 (issue 12): the 18k assembly to static at 100 kPa and the 500-sphere RVE, round 6's default (the settling
# cap off), round 7's default (the settling cap on) and that with the continuation, side by side in one process each
# (alternating). Measured while other helpers ran (2 cores shared): 1 thread, the steps and the CPU-s are the figures.
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg
PY=${PY:-/work/main/.venv/bin/python}
L=benchmarks/results/r7_final
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
OLD='{"settle_max_time_step_factor": null, "settle_contact_time_step_factor": null}'
CONT='{"continuation_stress_ratio": 1.4e-4}'
u compress18k; $PY benchmarks/bench_dem.py --only compress --threads 1 --settings "$OLD" '{}' "$CONT" --repeats 1 --out $L/compress18k_t1.json > $L/compress18k_t1.log 2>&1
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols dt2 default default-cont --out $L/fire500.json > $L/fire500.log 2>&1
u end
