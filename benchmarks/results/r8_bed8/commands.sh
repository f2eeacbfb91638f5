# round 8 (bed8): the 3-seed tables without and with the law at the bed's stress ratio, from the cached beds
# (/tmp/bed8_cache = a copy of round 7's cache: beds of seeds 1-3, the isotropic laws)
cd /work/wt-bed8
PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed8_cache \
  --out benchmarks/results/r8_bed8/compare_seeds.json > benchmarks/results/r8_bed8/compare_seeds.log 2>&1
PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed8_cache --set 'compare.law_stress_ratio="bed"' \
  --out benchmarks/results/r8_bed8/compare_seeds_ratio_bed.json > benchmarks/results/r8_bed8/compare_seeds_ratio_bed.log 2>&1
# the same two with 6 replicates per branch (the law's realisation noise: 48 RVEs instead of 24)
PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed8_cache --set compare.sweep.replicates=6 \
  --out benchmarks/results/r8_bed8/compare_seeds_rep6.json > benchmarks/results/r8_bed8/compare_seeds_rep6.log 2>&1
PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed8_cache --set compare.sweep.replicates=6 \
  --set 'compare.law_stress_ratio="bed"' \
  --out benchmarks/results/r8_bed8/compare_seeds_rep6_ratio_bed.json > benchmarks/results/r8_bed8/compare_seeds_rep6_ratio_bed.log 2>&1
# (compare_seeds_ratio_bed.log was overwritten by a shell slip and re-rendered from its JSON with
#  bench_compare_seeds.table; surface_window.py and law_branches.py: the diagnostics of docs/scenes.md round 8)
