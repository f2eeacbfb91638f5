#!/bin/bash
# Round 12 (issue 12): the screens and measurements behind docs/dem.md "Static packings sooner, round 12".
# Run from the repository root with the venv's python (PY=.venv/bin/python); ROOT is the tree the scripts import.
# 2026-12-17 11:35-12:55 UTC, nothing else running but this session (two screens side by side where noted).
cd "$(dirname "$0")/../../.."
export PY=${PY:-.venv/bin/python} ROOT=${ROOT:-$PWD}
R=benchmarks/results/r12
# --- on main (no patch) ---
$PY $R/make_packings.py                         # static_500/2000.pkl, tiled_16000.pkl (the timing scripts' packings)
$PY $R/trace.py 0                                # seed 0, 100 kPa: phi, Z, criteria per check (trace_0_100000.json)
$PY $R/kedist.py 0 > $R/kedist_seed0.log         # where the kinetic energy sits during the settling
$PY $R/ten.py '{}' default > $R/ten_default.log  # seeds 0-9, the default
$PY $R/ten.py '{"skin_factor": 0.15}' skin015 > $R/ten_skin015.log  # the control: same forces, other lists
$PY $R/skin.py                                   # seeds 0-3, skin 0.1-0.3 (skin_0to3.log, transcribed)
$PY $R/rb.py > $R/overheads_500.log              # rebuild / check / kernel costs on a static 500-sphere packing
for i in 1 2 3; do for m in s p; do $PY $R/paronly.py 500 $m; done; done > $R/serial_vs_parallel_500_interleaved.log
$PY $R/serpar.py 60 120 > $R/serpar_60_120.log; $PY $R/serpar.py 250 1000 > $R/serpar_250_1000.log
for i in 1 2 3; do for m in s p; do $PY $R/ab500.py $m; done; done > $R/ab500.log
# --- with the screen hooks (git apply $R/screen_hack.patch; git checkout dem/ afterwards) ---
#   RDAMP=x: Cundall damping of the torques in every phase; RDAMP_SETTLE=x: in the settling phase only;
#   MS_ALL=1: every sphere's density scaled to the mean radius's Rayleigh time (the big ones lighter too)
bash $R/screen.sh 0.5 0.7 > $R/screen_rdamp_0.5_0.7_1e5.log; bash $R/screen.sh 0.15 0.0 > $R/screen_rdamp_0.15_0_1e5.log
bash $R/screen2.sh 1e6 0.3 0.15 0.0 > $R/screen_rdamp_1e6.log; bash $R/screen2.sh 1e7 0.3 0.15 0.0 > $R/screen_rdamp_1e7.log
bash $R/screen3.sh 1e5 "0 1 2 3" 0.0 0.15 > $R/screen_rdamp_settle_1e5.log
bash $R/screen3.sh 1e7 "0 1 2 3" 0.0 0.15 > $R/screen_rdamp_settle_1e7.log
bash $R/screen4.sh 1e5 "0 1 2 3" MS_ALL=1 > $R/screen_ms_all_1e5.log; bash $R/screen4.sh 1e7 "0 1 2 3" MS_ALL=1 > $R/screen_ms_all_1e7.log
bash $R/screen4.sh 1e4 "0 1 2 3" RDAMP_SETTLE=0.15 > $R/screen_rdamp_settle0.15_1e4.log
bash $R/screen4.sh 1e4 "0 1 2 3" X=1 RDAMP_SETTLE=0.0 > $R/screen_rdamp_settle0_1e4.log  # X=1: the default first
RDAMP_SETTLE=0.15 $PY $R/ten.py '{}' rdamp_settle015 > $R/ten_rdamp_settle015.log
MS_ALL=1 $PY $R/ten.py '{}' ms_all > $R/ten_ms_all.log
# --- with the sub-check hook ($PY $R/subcheck_hack.py; git checkout dem/ afterwards) ---
SUBCHECK=10 $PY $R/sub.py 0 1 2 3                # subcheck_0to3.log (transcribed)
# --- the one-pass build_pairs (round 12's commit) against the two-pass one: alternate OLD and NEW trees ---
# $PY $R/bp_check.py NEW  (one pass = two-pass on real packings); for t in OLD NEW; do $PY $R/bp_time.py $t 1; $PY $R/e2e_ab.py $t; $PY $R/ident.py $t; done
# for t in OLD NEW; do PYTHONPATH=$t $PY $t/benchmarks/bench_dem.py --only compress --threads 2 --settings '{}' --repeats 1 --out $R/c18k_X.json; done
# $PY $R/kern_ab.py TREE   (with r_eff / m_eff per pair in TREE: tried and dropped, kern_ab_reff.log)
$PY benchmarks/bench_liggghts.py --sizes 20000 --threads 1 2 --steps 1000 --repeats 2 --out $R/liggghts_20k.json > $R/liggghts_20k.log
