#!/bin/bash
# traces of round 8's protocol (spin_time_step_limit = None): the firing check of every candidate stall rule
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg NUMBA_NUM_THREADS=1
PY=${PY:-/work/main/.venv/bin/python}
R=benchmarks/results; O=$R/r10_stall10
R8='{"spin_time_step_limit": null}'
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
u lattice; $PY $O/trace.py lattice $O/trace_lattice_r8.json "$R8" > $O/trace_lattice_r8.log 2>&1
for f in exp2_1e5:1e5 exp4_1e6:1e6 exp6_1e7:1e7 exp1_1e4:1e4_s0 exp3_1e4_seeds10-19:1e4_s10; do
  u ${f#*:}; $PY $O/trace.py stored:$R/r7/${f%%:*}.json $O/trace_${f#*:}_r8.json "$R8" > $O/trace_${f#*:}_r8.log 2>&1
done
u 18k; $PY $O/trace.py n18k $O/trace_18k_r8.json "$R8" > $O/trace_18k_r8.log 2>&1
u end
