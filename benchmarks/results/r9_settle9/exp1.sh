# round 9 (settle9) experiment 1: the spin-fix candidates on the stored fixed-step seeds of round 7
# (one thread is deterministic; --check re-runs the first seed's fixed step)
R=benchmarks/results; O=$R/r9_settle9
P='{"a_rotlim": {"spin_time_step_limit": "always"}, "b_spin0": {"settle_rotational_local_damping": 0.0}, "b_spin01": {"settle_rotational_local_damping": 0.1}, "c_rotlim_settle": {"spin_time_step_limit": "settle"}}'
run() { /work/main/.venv/bin/python $R/r8_protocol8/run_vs_stored.py $R/r7/$1.json $O/exp1_$2.json "$P" --check > $O/exp1_$2.log 2>&1; }
run exp1_1e4 1e4_s0 &
run exp3_1e4_seeds10-19 1e4_s10 &
run exp2_1e5 1e5 &
run exp4_1e6 1e6 &
run exp6_1e7 1e7 &
wait
