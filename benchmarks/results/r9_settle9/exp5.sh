# round 9 (settle9) experiment 5: the spin term at 1.2x the settling contact factor (spin_factor.py: a scratch
# scaling, not a setting), the replicate runs on the stored fixed-step seeds of round 7
R=benchmarks/results; O=$R/r9_settle9
P='{"spin1.2": {}}'
run() { /work/main/.venv/bin/python $O/spin_factor.py 1.2 seeds $R/r7/$1.json $O/exp5_$2.json "$P" > $O/exp5_$2.log 2>&1; }
run exp1_1e4 1e4_s0 &
run exp3_1e4_seeds10-19 1e4_s10 &
(run exp2_1e5 1e5; run exp4_1e6 1e6; run exp6_1e7 1e7) &
wait
