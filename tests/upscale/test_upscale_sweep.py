"""The sweep machinery with the synthetic point function: resumption, failures, executors, Ctrl-C."""
from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from upscale.progress import ProgressBar
from upscale.store import SweepStore
from upscale.sweep import run_sweep
from upscale.table import load_table

ROOT = Path(__file__).resolve().parents[2]


def _env(**extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


def test_uninterrupted_sweep_fills_every_point(tmp_path, synthetic_spec):
    spec = synthetic_spec()
    rep = run_sweep(spec, tmp_path / "a", executor="serial", progress=False)
    assert (rep.n_rves, rep.n_done, rep.n_failed, rep.n_skipped) == (24, 24, 0, 0)
    t = load_table(rep.table)
    assert t.n_points == 8
    assert np.all(t.points["n_replicates"] == 3)
    assert np.all(t.points["n_failed"] == 0) and np.all(t.points["n_missing"] == 0)
    # the statistics are the replicate mean and sample std of the raw RVE rows
    p = 5
    rows = t.rves["point"] == p
    np.testing.assert_allclose(t.points["k_mean"][p], t.rves["k"][rows].mean(), rtol=1e-14)
    np.testing.assert_allclose(t.points["k_std"][p], t.rves["k"][rows].std(ddof=1), rtol=1e-12)
    np.testing.assert_allclose(t.points["K_std"][p], t.rves["K"][rows].std(axis=0, ddof=1), rtol=1e-12, atol=1e-300)


def test_forced_failures_then_rerun_gives_the_uninterrupted_table(tmp_path, synthetic_spec, monkeypatch):
    spec = synthetic_spec()
    ref = load_table(run_sweep(spec, tmp_path / "ref", executor="serial", progress=False).table)
    # first run: two ladders raise at rung 2 (their rungs 0-1 are kept), one at rung 0
    monkeypatch.setenv("GRANETC_SYNTHETIC_FAIL", "p0-d0-m0-r0-h0-rep1:2,p1-d0-m0-r0-h0-rep2:2,p1-d0-m0-r0-h0-rep0:0")
    rep = run_sweep(spec, tmp_path / "b", executor="serial", progress=False)
    assert rep.n_failed == 2 + 2 + 4 and rep.n_done == 24 - 8
    fails = {f["ladder"]: f for f in SweepStore(tmp_path / "b").failures()}
    assert set(fails) == {"p0-d0-m0-r0-h0-rep1", "p1-d0-m0-r0-h0-rep2", "p1-d0-m0-r0-h0-rep0"}
    f = fails["p0-d0-m0-r0-h0-rep1"]
    assert f["rung"] == 2 and "RuntimeError: synthetic failure" in f["error"]
    assert "Traceback" in f["traceback"] and "synthetic_ladder" in f["traceback"]
    partial = load_table(rep.table)
    assert partial.points["n_failed"].sum() == 8
    assert partial.points["n_replicates"].sum() == 16
    assert len(partial.provenance["failures"]) == 3
    # second run without the fault: only the missing RVEs are computed
    monkeypatch.delenv("GRANETC_SYNTHETIC_FAIL")
    rep2 = run_sweep(spec, tmp_path / "b", executor="serial", progress=False)
    assert (rep2.n_skipped, rep2.n_done, rep2.n_failed) == (16, 24, 0)
    assert SweepStore(tmp_path / "b").failures() == []
    assert load_table(rep2.table).data_equal(ref)


def test_partial_run_then_resume_gives_the_same_table(tmp_path, synthetic_spec):
    spec = synthetic_spec()
    ref = load_table(run_sweep(spec, tmp_path / "ref", executor="serial", progress=False).table)
    r1 = run_sweep(spec, tmp_path / "c", executor="serial", progress=False, max_ladders=2)
    assert r1.n_done == 8
    r2 = run_sweep(spec, tmp_path / "c", executor="serial", progress=False)
    assert r2.n_skipped == 8 and r2.n_done == 24
    assert load_table(r2.table).data_equal(ref)


def test_a_different_sweep_in_the_same_directory_is_refused(tmp_path, synthetic_spec):
    run_sweep(synthetic_spec(), tmp_path / "d", executor="serial", progress=False, max_ladders=1)
    with pytest.raises(ValueError, match="holds a different sweep"):
        run_sweep(synthetic_spec(replicates=4), tmp_path / "d", executor="serial", progress=False)


def test_process_pool_matches_serial(tmp_path, synthetic_spec):
    spec = synthetic_spec()
    a = load_table(run_sweep(spec, tmp_path / "serial", executor="serial", progress=False).table)
    b = load_table(run_sweep(spec, tmp_path / "pool", executor="local", workers=2, progress=False).table)
    assert a.data_equal(b)


def test_ctrl_c_leaves_a_consistent_store_and_rerun_completes(tmp_path, synthetic_spec):
    """SIGINT to the whole process group (a terminal Ctrl-C) half way, then resume."""
    # the scene lists no effects, so its sweep carries none (the fingerprint includes them)
    # 0.6 s per RVE: the 18 RVEs left after the 6th take ~5 s on 2 workers, so the SIGINT lands first even
    # when a loaded machine is slow to notice the 6th record
    spec = synthetic_spec(synthetic={"noise": 0.02, "sleep": 0.6}, mechanics_effects=(), thermal_effects=())
    scene = tmp_path / "s.toml"
    lines = ['[sweep]', 'name = "synth"', 'point = "synthetic"', 'stress = [1e4, 1e5, 1e6, 1e7]',
             'replicates = 3', 'packing = [{kind = "random", friction = 0.0}, {kind = "random", friction = 0.5}]',
             '[sweep.synthetic]', 'noise = 0.02', 'sleep = 0.6']
    scene.write_text("\n".join(lines) + "\n")
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "granetc", "sweep", str(scene), "--out", str(out), "--workers", "2",
           "--no-progress"]
    # a terminal's Ctrl-C: SIGINT handled by default in the child even when pytest itself runs as a background
    # job, whose children inherit SIGINT ignored (the sweep then ran to the end and exited 0: the old flake)
    proc = subprocess.Popen(cmd, env=_env(), start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    store = SweepStore(out)
    deadline = time.monotonic() + 120
    while store.count_records() < 6 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep finished before the SIGINT: the test needs slower RVEs"
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode(errors="replace")[-2000:]
    n_first = store.count_records()
    assert 6 <= n_first < 24
    for rec in store.records():  # every file on disk is a complete record
        assert np.asarray(rec["K"]).shape == (3, 3)
    rep = run_sweep(spec, out, executor="local", workers=2, progress=False)
    assert rep.n_skipped == n_first and rep.n_done == 24
    assert not list((out / "rves").glob(".*.tmp"))
    # the sleep only slows the synthetic RVEs down; the reference runs without it
    ref = load_table(run_sweep(synthetic_spec(mechanics_effects=(), thermal_effects=()), tmp_path / "ref",
                               executor="serial", progress=False).table)
    assert load_table(rep.table).data_equal(ref)


def test_progress_bar_text():
    buf = io.StringIO()
    bar = ProgressBar(40, initial=10, label="s", stream=buf, log_interval=0.0)
    bar.update(12, 1)
    line = buf.getvalue().splitlines()[-1]
    assert "12/40 RVEs" in line and "1 failed" in line and "ETA" in line
    bar.close()


def test_store_files_are_json_with_provenance(tmp_path, synthetic_spec):
    run_sweep(synthetic_spec(), tmp_path / "e", executor="serial", progress=False, max_ladders=1)
    man = json.loads((tmp_path / "e" / "sweep.json").read_text())
    assert man["format"] == "granetc-sweep-store" and len(man["ladders"]) == 6
    assert "numpy" in man["versions"]
    rec = json.loads((tmp_path / "e" / "rves" / "p0-d0-m0-r0-h0-rep0-s0.json").read_text())
    assert rec["seed"] == man["ladders"][0]["seed"] and rec["target_stress"] == 1e4
