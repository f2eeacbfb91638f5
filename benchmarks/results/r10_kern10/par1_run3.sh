#!/bin/bash
# the 200k proxy a third time, 200 steps, base and C alternating twice
R=benchmarks/results/r10_kern10
PY=/work/main/.venv/bin/python
export NUMBA_NUM_THREADS=2 MPLBACKEND=Agg
for rep in 1 2; do for t in base C; do
  echo "== $t 200000 $(date -u +%T) $(uptime | sed 's/.*load/load/')"
  NUMBA_CACHE_DIR=/tmp/k10/nb_$t PYTHONPATH=/tmp/k10/$t $PY $R/par1_ab.py 200000 200 3 2>&1 | grep -v '"kernel"'
done; done
echo "== end $(date -u +%T) $(uptime | sed 's/.*load/load/')"
