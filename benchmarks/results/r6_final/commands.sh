#!/bin/bash
# Round 6 (issues 12, 13), measured after the merges with no helper left: the 18k assembly and the 500-sphere RVE
# with the default protocol and round 6's two opt-ins side by side (one run each, alternating in one process), and
# the reference bed's 3-seed acceptance from the cached beds and laws. The step kernel is round 5's (round 6 kept
# no kernel change), so granetc / LIGGGHTS is r5_final's. The load is logged before each stage.
cd /work/main
export PYTHONPATH=$PWD MPLBACKEND=Agg OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
PY=.venv/bin/python
L=benchmarks/results/r6_final
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
CONT='{"continuation_stress_ratio": 1.4e-4}'
BOTH='{"continuation_stress_ratio": 1.4e-4, "settle_max_time_step_factor": 3.0, "settle_contact_time_step_factor": 0.6}'
u start
u compress18k; $PY benchmarks/bench_dem.py --only compress --settings '{}' "$CONT" "$BOTH" --repeats 1 --out $L/compress18k.json > $L/compress18k.log 2>&1
u rve500; $PY benchmarks/bench_fire.py --n 500 --seeds 4 --protocols dt2 dt2-cont dt2-s3-cont --out $L/fire500.json > $L/fire500.log 2>&1
u compare; rm -rf /tmp/r6_cache && cp -a /tmp/bed_cache /tmp/r6_cache && $PY benchmarks/bench_compare_seeds.py --cache /tmp/r6_cache --out $L/compare_seeds.json > $L/compare_seeds.log 2>&1
u end
