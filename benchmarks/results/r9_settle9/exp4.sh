# round 9 (settle9) experiment 4 (item 2): the continuation (continuation_stress_ratio 1.4e-4) on top of round 9's
# default (the spin limit in the settling), on the stored fixed-step seeds of round 7
R=benchmarks/results; O=$R/r9_settle9
P='{"new-cont": {"continuation_stress_ratio": 1.4e-4}}'
run() { /work/main/.venv/bin/python $O/run_seeds.py $R/r7/$1.json $O/exp4_$2.json "$P" > $O/exp4_$2.log 2>&1; }
run exp1_1e4 1e4_s0 &
run exp3_1e4_seeds10-19 1e4_s10 &
(run exp2_1e5 1e5; run exp4_1e6 1e6; run exp6_1e7 1e7) &
wait
