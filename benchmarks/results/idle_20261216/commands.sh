#!/bin/bash
# idle-machine measurements of issue 12's targets (run with no other jobs), 2026-12-16 10:14-10:35 UTC at 4113199.
# Inputs made beforehand:
#   mkdir -p /tmp/old_f9 /tmp/new_tree && git archive f9d076d dem | tar -x -C /tmp/old_f9 \
#     && git archive HEAD dem | tar -x -C /tmp/new_tree
#   granetc pack --random 18112 --diameter 6e-3 --stress 1e5 --seed 1 --threads 1 --out /tmp/solve/p18k.npz
cd /work/main
export PYTHONPATH=$PWD MPLBACKEND=Agg
PY=.venv/bin/python
L=/work/quiet/idle
mkdir -p $L
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
u start
u step_ab; $PY benchmarks/bench_step.py --compare /tmp/old_f9 /tmp/new_tree --sizes 5000 20000 80000 --threads 1 2 --steps 400 --repeats 3 --cache-root /tmp/idle_cache > $L/step_ab.log 2>&1
u liggghts; $PY benchmarks/bench_liggghts.py --sizes 5000 20000 80000 200000 --threads 1 2 --steps 1000 --repeats 2 --out $L/liggghts.json > $L/liggghts.log 2>&1
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols dt2 --out $L/fire500.json > $L/fire500.log 2>&1
u thermal18k; $PY benchmarks/bench_thermal.py --packing /tmp/solve/p18k.npz --no-convergence --out $L/thermal18k.json > $L/thermal18k.log 2>&1
u sweep_dt2; $PY benchmarks/bench_upscale.py --n 1000 --replicates 10 --workers 2 --skip-sizes --quiet --stress 1e5,1.292e5,1.668e5,2.154e5,2.783e5,3.594e5,4.642e5,5.995e5,7.743e5,1e6 --compression '{"max_time_step_factor": 2.0}' --out $L/sweep_dt2.json > $L/sweep_dt2.log 2>&1
u compress18k_dt2; $PY benchmarks/bench_dem.py --only compress --settings '{"max_time_step_factor": 2.0}' --out $L/compress18k_dt2.json > $L/compress18k_dt2.log 2>&1
u compress18k; $PY benchmarks/bench_dem.py --only compress --out $L/compress18k.json > $L/compress18k.log 2>&1
u sweep_fixed; $PY benchmarks/bench_upscale.py --n 1000 --replicates 10 --workers 2 --skip-sizes --quiet --stress 1e5,1.292e5,1.668e5,2.154e5,2.783e5,3.594e5,4.642e5,5.995e5,7.743e5,1e6 --out $L/sweep_fixed.json > $L/sweep_fixed.log 2>&1
u end
