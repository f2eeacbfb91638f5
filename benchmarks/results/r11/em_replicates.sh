#!/bin/bash
# round 11: the replicate test of the elastic contact limit ("default" of the branch) and of it with the density
# scaling of the small spheres ("ms1"), against the fixed step ("today"), beside round 10's default ("r10").
# A: 10 kPa on 20 seeds; B: 100 kPa, 1 MPa, 10 MPa on 10 seeds (run side by side, one core each)
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD NUMBA_NUM_THREADS=1
PY=${PY:-/work/main/.venv/bin/python}
R=benchmarks/results/r11
if [ "$1" = A ]; then
  $PY benchmarks/bench_fire.py --n 500 --seeds 20 --stress 1e4 --protocols default ms1 --out $R/em_1e4_20seeds.json > $R/em_1e4_20seeds.log 2>&1
else
  for s in 1e5 1e6 1e7; do
    $PY benchmarks/bench_fire.py --n 500 --seeds 10 --stress $s --protocols r10 default ms1 --out $R/em_$s.json > $R/em_$s.log 2>&1
  done
fi
