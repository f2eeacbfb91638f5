# round 9 (settle9) experiment 3: the rotation limit (always / settling only) at 10 kPa (20 seeds) and 100 kPa; exp2
# was killed: b_spin01 (torque damping 0.1 in the settling) ran > 4 min (far past the others' steps) on seed 10 at
# 10 kPa and seed 2 at 100 kPa (exp2_*_killed.log, as b_spin0 in exp1_*_killed.log)
R=benchmarks/results; O=$R/r9_settle9
P='{"a_rotlim": {"spin_time_step_limit": "always"}, "c_rotlim_settle": {"spin_time_step_limit": "settle"}}'
run() { /work/main/.venv/bin/python $O/run_seeds.py $R/r7/$1.json $O/exp3_$2.json "$P" > $O/exp3_$2.log 2>&1; }
run exp1_1e4 1e4_s0 &
run exp3_1e4_seeds10-19 1e4_s10 &
run exp2_1e5 1e5 &
wait
