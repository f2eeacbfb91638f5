# round 9 (helper bed9): the 3-seed table without and with the deposit blend; cache /tmp/bed9_cache (round 8's beds)
cd /work/wt-bed9
export PYTHONPATH=$PWD OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 MPLBACKEND=Agg
R=benchmarks/results/r9_bed9
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/seeds_default.json > $R/seeds_default.log 2>&1
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/seeds_blend.json \
  --set 'compare.law_blend="deposit"' > $R/seeds_blend.log 2>&1
# the near-wall bins (item 3): the wall-zone layer at 1.5 and 2 d (= wall_margin), with the leave-one-out
for L in 1.5 2.0; do
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/seeds_layer$L.json \
  --set compare.wall_layer=$L > $R/seeds_layer$L.log 2>&1
done
# the blend with the 1.5 d layer
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/seeds_layer1.5_blend.json \
  --set compare.wall_layer=1.5 --set 'compare.law_blend="deposit"' > $R/seeds_layer1.5_blend.log 2>&1
# final: THE command at the branch's last code commit (examples/compare.toml: wall_layer = 1.5), without and with the blend
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/final_default.json > $R/final_default.log 2>&1
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/final_blend.json \
  --set 'compare.law_blend="deposit"' > $R/final_blend.log 2>&1
# after merging main 752497e (settle9: the settling spin limit; the laws are re-made): the same two commands
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/merged_default.json > $R/merged_default.log 2>&1
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/merged_blend.json \
  --set 'compare.law_blend="deposit"' > $R/merged_blend.log 2>&1
# the last: THE command with examples/compare.toml as it is (law_blend = "deposit", wall_layer = 1.5)
/work/main/.venv/bin/python benchmarks/bench_compare_seeds.py --cache /tmp/bed9_cache --out $R/final_merged.json > $R/final_merged.log 2>&1
