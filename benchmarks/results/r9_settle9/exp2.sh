# round 9 (settle9) experiment 2: exp1 without b_spin0 at 10 kPa and 100 kPa (exp1's runs there were killed:
# b_spin0 (no torque damping in the settling) ran far past its other seeds' steps on seed 10 at 10 kPa and seed 2 at
# 100 kPa, see exp1_*_killed.log; it is already out at 1 MPa)
R=benchmarks/results; O=$R/r9_settle9
P='{"a_rotlim": {"spin_time_step_limit": "always"}, "b_spin01": {"settle_rotational_local_damping": 0.1}, "c_rotlim_settle": {"spin_time_step_limit": "settle"}}'
run() { /work/main/.venv/bin/python $R/r8_protocol8/run_vs_stored.py $R/r7/$1.json $O/exp2_$2.json "$P" > $O/exp2_$2.log 2>&1; }
run exp1_1e4 1e4_s0 &
run exp3_1e4_seeds10-19 1e4_s10 &
run exp2_1e5 1e5 &
wait
