# round 9 (settle9) item 2: the 500-sphere RVE at 100 kPa, seeds 0-3, 1 thread, side by side: round 7's default
# (dt2-s3), round 8's (r8, r8-cont) and round 9's (default, default-cont); "today" = the fixed step
echo "== start $(date -u +%T) load $(cut -d' ' -f1-3 /proc/loadavg)"
NUMBA_NUM_THREADS=1 /work/main/.venv/bin/python benchmarks/bench_fire.py --n 500 --seeds 4 --stress 1e5 \
    --protocols dt2-s3 r8 r8-cont default default-cont --out benchmarks/results/r9_settle9/rve500_1e5.json
echo "== end $(date -u +%T) load $(cut -d' ' -f1-3 /proc/loadavg)"
