# the final figures at the branch's last code commit: the default (6 replicates) and the law at the bed's ratio
cd /work/wt-bed8
PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed8_cache \
  --out benchmarks/results/r8_bed8/final_default.json > benchmarks/results/r8_bed8/final_default.log 2>&1
PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed8_cache --set 'compare.law_stress_ratio="bed"' \
  --out benchmarks/results/r8_bed8/final_ratio_bed.json > benchmarks/results/r8_bed8/final_ratio_bed.log 2>&1
