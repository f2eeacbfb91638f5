#!/bin/bash
# Round 10 (kern10): reproduce the figures of docs/dem.md's "Round 10 of issue 12 (the kern10 branch)" part.
# Run from the worktree root. Logs go next to this file; the load is logged with every stage.
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-/tmp/nb_kern10} GRANETC_CACHE_DIR=${GRANETC_CACHE_DIR:-/tmp/gc_kern10} \
  MPLBACKEND=Agg OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 NUMBA_NUM_THREADS=2
PY=/work/main/.venv/bin/python
R=benchmarks/results/r10_kern10
# (1) per-particle rate of both codes against N, one thread, and the beds' shape
uptime > $R/sweep_1t.load
PYTHONPATH=$PWD $PY benchmarks/bench_liggghts.py --sizes 5000 10000 15000 20000 30000 40000 80000 --threads 1 \
  --steps 1000 --max-particle-steps 2e7 --repeats 2 --out $R/sweep_1t.json 2>&1 | tee $R/sweep_1t.log
uptime >> $R/sweep_1t.load
PYTHONPATH=$PWD $PY $R/bed_shape.py 5000 10000 16000 20000 32000 40000 80000 | tee $R/bed_shape.log
# (2) scratch trees: base = main 8288ec2's dem/, A/B/C = base with variant_{A,B,C}.patch
#     A: r_eff, m_eff as r_i/2, m_i/2 (the most per-pair tables could give); B: n = l * (1/|l|) (round-off change);
#     C: the parallel variant stores pfn in a call's last step only (= this branch's dem/kernels.py, less comments)
mkdir -p /tmp/k10 && rm -rf /tmp/k10/base && mkdir /tmp/k10/base && git archive 8288ec2 dem | tar -x -C /tmp/k10/base
for v in A B C; do rm -rf /tmp/k10/$v; cp -r /tmp/k10/base /tmp/k10/$v; patch -d /tmp/k10/$v -p1 < $R/variant_$v.patch; done
for v in A B; do
  uptime > $R/ab_$v.load
  $PY benchmarks/bench_step.py --compare /tmp/k10/base /tmp/k10/$v --sizes 20000 80000 --threads 1 --steps 1000 \
    --repeats 3 --cache-root /tmp/k10/nb_$v 2>&1 | tee $R/ab_$v.log      # (B was stopped after 20k)
  uptime >> $R/ab_$v.load
done
# (3) one-thread proxy of the parallel variant's extra work (round 6's par1_ab.py), base and C alternating
bash $R/par1_run.sh > $R/par1_run.log 2>&1
bash $R/par1_run2.sh > $R/par1_run2.log 2>&1
# (4) bit-for-bit check against main: 300 spheres, friction + gravity, servo walls, 3000 steps, serial and parallel
for t in 1 2; do
  NUMBA_CACHE_DIR=/tmp/k10/nb_base PYTHONPATH=/tmp/k10/base $PY $R/traj_hash.py 300 3000 $t
  PYTHONPATH=$PWD $PY $R/traj_hash.py 300 3000 $t
done | tee $R/traj_hash.log
# (5) the kernel tests, all three effect sets of the serial/parallel identity
PYTHONPATH=$PWD $PY -m pytest -q -m "" -p no:cacheprovider tests/dem/test_kernels.py tests/dem/test_kernel_fma.py \
  tests/dem/test_kernel_cache.py 2>&1 | tee $R/tests_kernels.log
bash $R/par1_run3.sh > $R/par1_run3.log 2>&1   # 200 steps, with the default suite running alongside (load ~3-4)
# (6) the default suite (after git merge main)
PYTHONPATH=$PWD $PY -m pytest -q -m "not slow" -p no:cacheprovider 2>&1 | tee $R/suite.log
