#!/bin/bash
# round 11: the replicate test of mass_scaling_radius_factor = 1 ("ms1") against the fixed step, beside the default
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD
PY=${PY:-/work/main/.venv/bin/python}
$PY benchmarks/bench_fire.py --n 500 --seeds 20 --stress 1e4 --protocols default ms1 --out benchmarks/results/r11/ms_1e4_20seeds.json > benchmarks/results/r11/ms_1e4_20seeds.log 2>&1
$PY benchmarks/bench_fire.py --n 500 --seeds 10 --stress 1e6 --protocols default ms1 --out benchmarks/results/r11/ms_1e6.json > benchmarks/results/r11/ms_1e6.log 2>&1
$PY benchmarks/bench_fire.py --n 500 --seeds 10 --stress 1e7 --protocols default ms1 --out benchmarks/results/r11/ms_1e7.json > benchmarks/results/r11/ms_1e7.log 2>&1
