#!/bin/bash
# Round 8 (issue 12), side by side under load (other helpers running; 1 thread: steps and CPU-s are the figures):
# the 18k assembly to static at 100 kPa with round 7's default (the ramp at cap 2: ramp_max_time_step_factor None),
# round 8's (the ramp at dt_R) and round 8's with the continuation; the 500-sphere RVE (seeds 0-3) the same three.
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
PY=${PY:-/work/main/.venv/bin/python}
L=benchmarks/results/r8_protocol8
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
R7='{"ramp_max_time_step_factor": null}'
CONT='{"continuation_stress_ratio": 1.4e-4}'
u start
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols dt2-s3 default default-cont --out $L/fire500.json > $L/fire500.log 2>&1
u compress18k; $PY benchmarks/bench_dem.py --only compress --threads 1 --settings "$R7" '{}' "$CONT" --repeats 1 --out $L/compress18k_t1.json > $L/compress18k_t1.log 2>&1
u end
