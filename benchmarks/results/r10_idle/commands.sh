#!/bin/bash
# Round 10 (issue 12), measured after the merges with no helper running (2 cores): granetc / LIGGGHTS 3.8 (kern10's
# kernel: pfn stored lazily in the parallel variant too, bit-identical); the 18k assembly to static at 100 kPa with
# round 8's protocol (no spin limit), round 9's ("stall", 20 checks), round 10's default ("stall-peak", 30 checks) and
# the continuation on it (2 threads); the 500-sphere RVE (1 thread); the 10 x 10 sweep of 1000-sphere RVEs (2 workers).
# The load is logged before each stage.
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
PY=${PY:-/work/main/.venv/bin/python}
L=benchmarks/results/r10_idle
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
R8='{"spin_time_step_limit": null}'
R9='{"spin_time_step_limit": "stall", "spin_stall_checks": 20}'
CONT='{"continuation_stress_ratio": 1.4e-4}'
u start
u liggghts; $PY benchmarks/bench_liggghts.py --sizes 5000 20000 80000 200000 --threads 1 2 --steps 1000 --repeats 3 --max-particle-steps 4e7 --out $L/liggghts.json > $L/liggghts.log 2>&1
u compress18k; $PY benchmarks/bench_dem.py --only compress --settings "$R8" "$R9" '{}' "$CONT" --repeats 1 --out $L/compress18k.json > $L/compress18k.log 2>&1
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols r8 r9 default default-cont --out $L/fire500.json > $L/fire500.log 2>&1
u sweep; $PY benchmarks/bench_upscale.py --n 1000 --replicates 10 --workers 2 --skip-sizes --quiet --stress 1e5,1.292e5,1.668e5,2.154e5,2.783e5,3.594e5,4.642e5,5.995e5,7.743e5,1e6 --out $L/sweep.json > $L/sweep.log 2>&1
u end
