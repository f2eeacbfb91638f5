"""The sweep packing kind "deposit": deposited RVEs measured on their interior slab (dem.deposit)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from upscale.laws import fit_law
from upscale.spec import PackingProtocol, SweepSpec
from upscale.store import SweepStore
from upscale.sweep import run_sweep
from upscale.table import load_table

MAT = {"preset": "zhang2011", "youngs_modulus": 5.0e6}
#: 200 spheres 5 d wide: ~7 d tall, a 2 d slab 2 d below the surface, >= 2 d above the floor
SPEC = {"name": "dep", "stress": [150.0, 400.0, 1200.0], "packing": [{"kind": "deposit", "width": 5.0, "slab": 2.0}],
        "material": [MAT], "n_particles": 200, "replicates": 1, "seed": 3}
KEYS = {"ladder", "rung", "target_stress", "stress_tensor", "mean_stress", "solid_fraction", "porosity",
        "coordination_number", "n_rattlers", "n_particles", "n_floating", "n_total", "K", "k_e", "asymmetry",
        "lid_stress", "lid_measured", "weight_stress", "sigma_v", "sigma_h", "slab", "surface_height",
        "lid_corrections", "converged", "n_steps", "timings", "index", "replicate", "seed", "date"}


def test_protocol_fields_and_old_seeds():
    p = PackingProtocol.from_mapping({"kind": "deposit", "width": 5, "slab": 2.5})
    assert (p.width, p.slab, p.label) == (5.0, 2.5, "deposit-w5-slab2.5")
    with pytest.raises(ValueError, match="deposit"):
        PackingProtocol(kind="random", width=5.0)
    with pytest.raises(ValueError, match="random packings only"):
        PackingProtocol(kind="deposit", solid_fraction=0.3)
    with pytest.raises(ValueError, match="slab must be a number > 0"):
        PackingProtocol(kind="deposit", slab=0.0)
    # the seeds of sweeps made before the deposit fields existed (values from that code)
    s = SweepSpec(packing=({"kind": "random"}, {"kind": "random", "friction": 2.0}), seed=5)
    assert [L.seed for L in s.ladders()][:4] == [423796437218767476, 391818430106006986, 213845256670388918,
                                                  1121588491882860946]
    # and a deposit's seed depends on its geometry
    a = SweepSpec(packing=({"kind": "deposit"},)).ladders()[0].seed
    b = SweepSpec(packing=({"kind": "deposit", "width": 8.0},)).ladders()[0].seed
    assert a != b
    assert SweepSpec(packing=({"kind": "deposit"},)).task(SweepSpec(packing=({"kind": "deposit"},)).ladders()[0])[
        "cells"] is None


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    root = tmp_path_factory.mktemp("dep") / "store"
    rep = run_sweep(SPEC, root, executor="serial", progress=False)
    assert rep.n_failed == 0, rep.failures
    return root, rep


def test_records_are_the_slab_measured_state(swept):
    root, _ = swept
    recs = SweepStore(root).records()
    assert [r["rung"] for r in recs] == [0, 1, 2]
    for r in recs:
        assert KEYS <= set(r), KEYS - set(r)
        st = np.asarray(r["stress_tensor"])
        assert r["mean_stress"] == pytest.approx(np.trace(st) / 3.0, rel=1e-12)
        assert (r["sigma_v"], r["sigma_h"]) == pytest.approx((st[2, 2], 0.5 * (st[0, 0] + st[1, 1])), rel=1e-12)
        # the slab: 2 mean diameters thick, its top 2 below the surface
        lo, hi = r["slab"]
        assert hi - lo == pytest.approx(2 * 6e-3, rel=0.05)
        assert r["surface_height"] - hi == pytest.approx(2 * 6e-3, rel=0.05)
        assert r["n_floating"] == 0 and r["coordination_number"] > 4.0 and r["converged"]
        assert 30 < r["n_particles"] < r["n_total"] == 200
        assert 0.3 < r["porosity"] < 0.5
        K = np.asarray(r["K"])
        assert np.all(np.isfinite(K)) and np.all(np.diag(K) > 0) and r["asymmetry"] < 0.1
        # the force balance with the normal forces only (what the records hold, as compare's windows do): the
        # tangential forces carry the rest, chaotically (up to 8.4 % measured across seeds and kernel round-offs);
        # the exact balance with the full forces (to 5e-3) is tests/dem/test_column_deposit.py's
        assert r["sigma_v"] == pytest.approx(r["weight_stress"], rel=0.15)
    # the first rung is the free surface (its overburden already exceeds 150 Pa); the lid rungs meet the target
    assert recs[0]["lid_stress"] == 0.0 and recs[0]["mean_stress"] > 150.0
    for r in recs[1:]:
        assert r["lid_stress"] > 0 and r["mean_stress"] == pytest.approx(r["target_stress"], rel=0.05)
    k = [np.trace(np.asarray(r["K"])) / 3 for r in recs]
    assert k[0] < k[1] < k[2]


def test_law_fits_on_the_measured_stress(swept):
    root, rep = swept
    t = load_table(rep.table)
    np.testing.assert_allclose(t.points["mean_stress_mean"], [r["mean_stress"] for r in SweepStore(root).records()],
                               rtol=1e-12)
    law = fit_law(t, "power", stress_variable="measured")
    p = law.to_dict()["params"][0]
    assert p["label"] == "deposit-w5-slab2" and 0.2 < p["m"] < 0.6
    assert p["stress_range"][0] == pytest.approx(t.points["mean_stress_mean"].min())


def test_resume_recomputes_only_the_missing_rung(swept, tmp_path):
    import shutil

    root, _ = swept
    copy = tmp_path / "copy"
    shutil.copytree(root, copy)
    (copy / "sweep.lock").unlink(missing_ok=True)
    store = SweepStore(copy)
    key = store.records()[0]["ladder"]
    before = json.loads(store.record_path(key, 1).read_text())
    store.record_path(key, 1).unlink()
    keep = {k: store.record_path(key, k).stat().st_mtime_ns for k in (0, 2)}
    rep = run_sweep(SPEC, copy, executor="serial", progress=False)
    assert rep.n_failed == 0 and rep.n_done - rep.n_skipped == 1
    after = json.loads(store.record_path(key, 1).read_text())
    assert {k: store.record_path(key, k).stat().st_mtime_ns for k in (0, 2)} == keep
    # the deposit is deterministic: the same rung again
    np.testing.assert_allclose(after["K"], before["K"], rtol=1e-9)
    assert after["mean_stress"] == pytest.approx(before["mean_stress"], rel=1e-9)
