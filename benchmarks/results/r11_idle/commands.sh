#!/bin/bash
# Round 11 (issue 12), measured on the branch with nothing else running (2 cores): the 18k assembly to static at
# 100 kPa with round 10's default (dem.compress.ROUND10), the elastic contact limit alone, the new default (elastic
# limit and the small spheres' density scaled), and the continuation on it (2 threads); the 500-sphere RVE (1 thread);
# the 10 x 10 sweep of 1000-sphere RVEs (2 workers). The load is logged before each stage. (The kernel did not change:
# the LIGGGHTS ratio of round 10 stands, benchmarks/results/r10_idle/liggghts.log.)
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
PY=${PY:-/work/main/.venv/bin/python}
L=benchmarks/results/r11_idle
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
R10='{"mass_scaling_radius_factor": null, "contact_limit_stiffness": null}'
EL='{"mass_scaling_radius_factor": null}'
CONT='{"continuation_stress_ratio": 1.4e-4}'
u start
u compress18k; $PY benchmarks/bench_dem.py --only compress --settings '{}' "$R10" "$EL" "$CONT" --repeats 1 --out $L/compress18k.json > $L/compress18k.log 2>&1
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols r10 default default-cont --out $L/fire500.json > $L/fire500.log 2>&1
u sweep; $PY benchmarks/bench_upscale.py --n 1000 --replicates 10 --workers 2 --skip-sizes --quiet --stress 1e5,1.292e5,1.668e5,2.154e5,2.783e5,3.594e5,4.642e5,5.995e5,7.743e5,1e6 --out $L/sweep.json > $L/sweep.log 2>&1
u end
