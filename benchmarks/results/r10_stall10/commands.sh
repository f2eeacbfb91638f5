#!/bin/bash
# Round 10 (issue 12, helper stall10): the stall rule "stall-peak" (the lowest restarted at the settling's highest,
# progress = 5 % below it; each continuation stage on its own) against round 9's "stall" and round 8's protocol
# (the spin limit off), paired per seed on the seeds of round 7's stored fixed-step rows, 500 spheres, 1 thread,
# one process at a time; then the 18k assembly at 100 kPa (1 thread). The load is logged before each stage (commands.log).
# Run 05:22-05:46 UTC 2026-12-17 while spin_stall_checks defaulted to 20: the rows "peak" and the 18k run
# {"spin_time_step_limit": "stall-peak"} had 20 checks, as written out below (the default is 30 since then).
cd "$(dirname "$0")/../../.."
export PYTHONPATH=$PWD MPLBACKEND=Agg NUMBA_NUM_THREADS=1
PY=${PY:-/work/main/.venv/bin/python}
R=benchmarks/results; O=$R/r10_stall10
u() { echo "== $1 $(date -u +%H:%M:%S) $(uptime | sed 's/.*load/load/')"; }
# 0. traces of round 8's protocol (every rule's firing check, offline): traces.sh, rules.py -> rules_r8.log
# bash $O/traces.sh; (cd $O && $PY rules.py trace_lattice_r8.json trace_1e4_s0_r8.json trace_1e4_s10_r8.json trace_1e5_r8.json trace_1e6_r8.json trace_1e7_r8.json trace_18k_r8.json > rules_r8.log)
# 1. the lattice ("stall-peak" with the default checks then 20)
u lattice; $PY $R/r9_settle9/lattice.py '{"stall-peak": {"spin_time_step_limit": "stall-peak", "spin_stall_checks": 20}, "stall-peak30": {"spin_time_step_limit": "stall-peak", "spin_stall_checks": 30}, "stall": {"spin_time_step_limit": "stall", "spin_stall_checks": 20}, "stall-peak-d0": {"spin_time_step_limit": "stall-peak", "spin_stall_checks": 20, "spin_stall_progress": 0.0}}' > $O/lattice.log 2>&1
# 2. 500 spheres, paired
P='{"peak": {"spin_time_step_limit": "stall-peak", "spin_stall_checks": 20}, "peak30": {"spin_time_step_limit": "stall-peak", "spin_stall_checks": 30}, "r9": {"spin_time_step_limit": "stall", "spin_stall_checks": 20}, "r8": {"spin_time_step_limit": null}}'
run() { u $2; $PY $R/r9_settle9/run_seeds.py $R/r7/$1.json $O/seeds_$2.json "$P" > $O/seeds_$2.log 2>&1; }
run exp2_1e5 1e5; run exp4_1e6 1e6; run exp6_1e7 1e7; run exp1_1e4 1e4_s0; run exp3_1e4_seeds10-19 1e4_s10
$PY $R/r9_settle9/summary.py $O/seeds > $O/summary.log
u end500
# 3. 18,112 spheres to 100 kPa, 1 thread, one run at a time (round 8's protocol: trace_18k_r8.json, 62,400 steps)
u 18k; $PY benchmarks/bench_dem.py --only compress --threads 1 --settings '{"spin_time_step_limit": "stall-peak", "spin_stall_checks": 30}' '{"spin_time_step_limit": "stall-peak", "spin_stall_checks": 20}' '{"spin_time_step_limit": "stall", "spin_stall_checks": 20}' '{"spin_time_step_limit": "stall-peak", "spin_stall_checks": 30, "continuation_stress_ratio": 1.4e-4}' '{"spin_time_step_limit": "stall", "spin_stall_checks": 20, "continuation_stress_ratio": 1.4e-4}' --repeats 1 --out $O/compress18k.json > $O/compress18k.log 2>&1
u end
# 4. the continuation (opt-in) at 100 kPa, paired: round 10's rule against round 9's
u cont1e5; $PY $R/r9_settle9/run_seeds.py $R/r7/exp2_1e5.json $O/cont_1e5.json '{"peak30-cont": {"spin_time_step_limit": "stall-peak", "spin_stall_checks": 30, "continuation_stress_ratio": 1.4e-4}, "r9-cont": {"spin_time_step_limit": "stall", "spin_stall_checks": 20, "continuation_stress_ratio": 1.4e-4}}' > $O/cont_1e5.log 2>&1
u end
# 5. 40 checks (not the default): lattice, the 500-sphere seeds, 18k
P40='{"peak40": {"spin_time_step_limit": "stall-peak", "spin_stall_checks": 40}}'
u peak40; $PY $R/r9_settle9/lattice.py "$P40" > $O/lattice40.log 2>&1
for f in exp2_1e5:1e5 exp4_1e6:1e6 exp6_1e7:1e7 exp1_1e4:1e4_s0 exp3_1e4_seeds10-19:1e4_s10; do
  $PY $R/r9_settle9/run_seeds.py $R/r7/${f%%:*}.json $O/peak40_${f#*:}.json "$P40" > $O/peak40_${f#*:}.log 2>&1
done
$PY $R/r9_settle9/summary.py $O/peak40 > $O/peak40_summary.log
$PY benchmarks/bench_dem.py --only compress --threads 1 --settings '{"spin_time_step_limit": "stall-peak", "spin_stall_checks": 40}' --repeats 1 --out $O/compress18k_peak40.json > $O/compress18k_peak40.log 2>&1
u end
