#!/bin/bash
# Round 8 (issue 12), measured after the merges with no helper running (2 cores): the 18k assembly to static at
# 100 kPa with round 8's default and with the continuation (2 threads); the 500-sphere RVE with round 7's default
# (dt2-s3), round 8's and the continuation. The step kernel is round 7's bit for bit, so its LIGGGHTS ratios are
# round 7's (benchmarks/results/r7_idle/). The load is logged before each stage.
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
PY=${PY:-/work/main/.venv/bin/python}
L=benchmarks/results/r8_idle
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
CONT='{"continuation_stress_ratio": 1.4e-4}'
u start
u compress18k; $PY benchmarks/bench_dem.py --only compress --settings '{}' "$CONT" --repeats 1 --out $L/compress18k.json > $L/compress18k.log 2>&1
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols dt2-s3 default default-cont --out $L/fire500.json > $L/fire500.log 2>&1
u end
