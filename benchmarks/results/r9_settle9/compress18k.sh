# round 9 (settle9): 18,112 spheres to 100 kPa with round 9's default, 1 thread (round 8's default: 63,800 steps,
# 118.9 CPU-s at load 3-4.5, benchmarks/results/r8_protocol8/compress18k_t1.log; one thread is deterministic)
echo "== start $(date -u +%T) load $(cut -d' ' -f1-3 /proc/loadavg)"
/work/main/.venv/bin/python benchmarks/bench_dem.py --only compress --threads 1 --settings '{}' --repeats 1 \
    --out benchmarks/results/r9_settle9/compress18k_t1.json
echo "== end $(date -u +%T) load $(cut -d' ' -f1-3 /proc/loadavg)"
