#!/bin/bash
# one-thread proxy of the parallel variant's extra work (round 6): parallel/serial CPU on ONE thread, base and C trees
R=benchmarks/results/r10_kern10
PY=/work/main/.venv/bin/python
export NUMBA_NUM_THREADS=2 MPLBACKEND=Agg
NUMBA_CACHE_DIR=/tmp/k10/nb_C PYTHONPATH=/tmp/k10/C $PY $R/par1_ab.py 5000 1 1 > /dev/null 2>&1  # compile
for n in 200000 20000; do
  st=$((20000000 / n * 100 / 100)); [ $n -eq 20000 ] && st=1000; [ $n -eq 200000 ] && st=100
  for t in base C; do
    echo "== $t $n $(date -u +%T) $(uptime | sed 's/.*load/load/')"
    NUMBA_CACHE_DIR=/tmp/k10/nb_$t PYTHONPATH=/tmp/k10/$t $PY $R/par1_ab.py $n $st 3 2>&1 | grep -v '"kernel"'
  done
done
echo "== end $(date -u +%T) $(uptime | sed 's/.*load/load/')"
