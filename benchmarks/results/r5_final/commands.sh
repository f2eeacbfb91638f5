#!/bin/bash
# Round 5 (issue 12), measured after the merges (main with the error_model=numpy kernel): granetc / LIGGGHTS
# and the 18k assembly with the default protocol and with the opt-in stiffness continuation, side by side.
# Run with no helper sessions left; the load is logged before each stage.
cd /work/main
export PYTHONPATH=$PWD MPLBACKEND=Agg OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
PY=.venv/bin/python
L=benchmarks/results/r5_final
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
u start
u liggghts; $PY benchmarks/bench_liggghts.py --sizes 5000 20000 80000 200000 --threads 1 2 --steps 1000 --repeats 2 --out $L/liggghts.json > $L/liggghts.log 2>&1
u compress18k; $PY benchmarks/bench_dem.py --only compress --settings '{}' '{"soft_modulus_factor": 0.01}' --repeats 1 --out $L/compress18k.json > $L/compress18k.log 2>&1
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols default --custom '{"soft_modulus_factor": 0.01}' --out $L/fire500.json > $L/fire500.log 2>&1
u end
