#!/bin/sh
# The settings sweep of docs/dem.md "round 8: a lattice that would not come to rest" (main's code unless PYTHONPATH
# says otherwise): each line = diag.py EPS 0 max_steps=200000 SETTING.
# PYTHONPATH=$PWD sh benchmarks/results/r8_fcc8/runs.sh > benchmarks/results/r8_fcc8/runs.log
D=$(dirname "$0")
PY=${PY:-/work/main/.venv/bin/python}
$PY $D/diag.py 0 0 max_steps=200000 2>&1 | grep -v "^compress"
$PY $D/diag.py 1e-6 0 max_steps=200000 2>&1 | grep -v "^compress"
for a in "effects=" "local_damping=0.7" "wall_damping=0.7" "effects=friction,rolling-resistance" \
         "max_time_step_factor=1 settle_max_time_step_factor=None settle_contact_time_step_factor=None ramp_max_time_step_factor=None" \
         "settle_contact_time_step_factor=0.4" "settle_max_time_step_factor=2" "settle_max_time_step_factor=None" \
         "settle_local_damping=0" "settle_local_damping=0.1" "local_damping=0"; do
  $PY $D/diag.py 1e-6 0 max_steps=200000 $a 2>&1 | grep "^eps\|^dt\|^sphere"
done
