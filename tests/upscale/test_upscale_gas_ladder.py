"""The (gas pressure, temperature) states of a packing share its compression: one job per packing.

Store version 2 groups the ladders that differ only in the gas axes into one job: the packing is
compressed once per rung and each (p, T) state builds and solves its own heat network. The records
stay per ladder, so the numbers must be those of ladders computed one by one (the layout before,
``share_packings=False``), and a directory written by the code before (tests/upscale/data/
gas_store_v1: main at 00d100b, a 27-sphere sc DEM gas sweep, 2 stresses x 2 pressures x 2
temperatures) must resume as it is.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from upscale.spec import SweepSpec
from upscale.store import SweepStore
from upscale.sweep import run_sweep
from upscale.table import build_table

V1 = Path(__file__).parent / "data" / "gas_store_v1"


def _v1_spec() -> dict:
    return json.loads((V1 / "sweep.json").read_text())["spec"]


def _close(a, b, rtol=1e-12):
    """Every float column of the points and RVE tables equal to ``rtol`` of its largest value (NaN == NaN), others
    equal."""
    for part in ("axes", "points", "rves"):
        x, y = getattr(a, part), getattr(b, part)
        assert set(x) == set(y), part
        for k in x:
            if k in ("time_compress", "time_thermal"):
                continue
            u, v = np.asarray(x[k]), np.asarray(y[k])
            assert u.shape == v.shape, (part, k)
            if u.dtype.kind in "fc":
                # round-off zeros (off-diagonal K ~ 1e-16) are compared on the column's own scale; the asymmetry
                # (|K - K^T| / |K|, dimensionless) is round-off itself, so it is compared absolutely
                fin = np.abs(v[np.isfinite(v)])
                atol = rtol if "asymmetry" in k else (rtol * float(fin.max()) if fin.size else 0.0)
                np.testing.assert_allclose(u, v, rtol=rtol, atol=atol, equal_nan=True, err_msg=f"{part}.{k}")
            else:
                assert np.array_equal(u.astype(str), v.astype(str)), (part, k)


def test_jobs_group_the_gas_states_of_a_packing():
    s = SweepSpec.from_mapping({"point": "synthetic", "replicates": 2, "packing": ["sc", "bcc"],
                                "gas_pressure": [1e2, 1e3, 1e5], "temperature": [300.0, 600.0]})
    lads, jobs = s.ladders(), s.jobs()
    assert len(lads) == 2 * 2 * 3 * 2 and len(jobs) == 2 * 2
    assert sorted(L.key for J in jobs for L in J.ladders) == sorted(L.key for L in lads)
    for J in jobs:
        assert len(J.ladders) == 6 and {L.seed for L in J.ladders} == {J.seed}
        assert {L.index[:5] + (L.replicate,) for L in J.ladders} == {J.ladders[0].index[:5] + (J.replicate,)}
        assert {L.index[5:] for L in J.ladders} == {(g, t) for g in range(3) for t in range(2)}
        assert all(L.key.replace(f"-g{L.index[5]}-t{L.index[6]}", "") == J.key for L in J.ladders)
    assert [J.key for J in s.jobs(share_packings=False)] == [L.key for L in lads]
    task = s.task(jobs[0])
    assert [st["key"] for st in task["states"]] == [L.key for L in jobs[0].ladders]
    assert [(st["gas_pressure"], st["temperature"]) for st in task["states"]] == \
        [(p, t) for p in (1e2, 1e3, 1e5) for t in (300.0, 600.0)]
    plain = SweepSpec.from_mapping({"point": "synthetic", "replicates": 2})  # no gas axes: a job is a ladder
    assert [J.key for J in plain.jobs()] == [L.key for L in plain.ladders()]


def test_synthetic_gas_sweep_same_table_either_layout_and_failure_per_ladder(tmp_path, monkeypatch):
    spec = {"name": "g", "point": "synthetic", "stress": [1e3, 1e4, 1e5], "replicates": 2,
            "gas_pressure": [1e2, 1e5], "temperature": [300.0, 900.0], "synthetic": {"noise": 0.1}}
    a = run_sweep(spec, tmp_path / "a", executor="serial", progress=False)
    b = run_sweep(spec, tmp_path / "b", executor="serial", progress=False, share_packings=False)
    assert a.n_done == b.n_done == 24
    assert build_table(tmp_path / "a").data_equal(build_table(tmp_path / "b"))
    man = json.loads((tmp_path / "a" / "sweep.json").read_text())
    assert man["version"] == 2 and len(man["jobs"]) == 2 and len(man["ladders"]) == 8
    # a failure inside a job: every unfinished ladder of it gets its failure file; a rerun completes it
    monkeypatch.setenv("GRANETC_SYNTHETIC_FAIL", "p0-d0-m0-r0-h0-g1-t0-rep0:1")
    c = run_sweep(spec, tmp_path / "c", executor="serial", progress=False)
    fails = {f["ladder"]: f["rung"] for f in SweepStore(tmp_path / "c").failures()}
    # the states are computed ladder after ladder: g0-t0 and g0-t1 finished, g1-t0 failed at rung 1
    assert fails == {"p0-d0-m0-r0-h0-g1-t0-rep0": 1, "p0-d0-m0-r0-h0-g1-t1-rep0": 0}
    assert c.n_failed == 2 + 3 and c.n_done == 24 - 5
    monkeypatch.delenv("GRANETC_SYNTHETIC_FAIL")
    d = run_sweep(spec, tmp_path / "c", executor="serial", progress=False)
    assert d.n_failed == 0 and d.n_skipped == 19 and not SweepStore(tmp_path / "c").failures()
    assert build_table(tmp_path / "c").data_equal(build_table(tmp_path / "a"))


def _default_of_the_v1_store(mp: pytest.MonkeyPatch) -> None:
    """Make the fixed time step (``max_time_step_factor = 1``, the settling cap off: ``settle_max_time_step_factor``
    and ``settle_contact_time_step_factor`` None) the default again, as when the v1 store was written.

    The v1 store predates the recorded resolved settings, and upscale/store.py resumes such a store with the
    defaults of today. Since issue 12 the default is the adaptive step, so resuming it as it is would mix two
    protocols in one table (the 27-sphere lattice's K differs by ~2e-7 relative between them, within the static
    tolerances 1e-6, but not the same numbers). What this module checks is the layout (v1 records, v2 jobs), so
    it runs with the protocol the store was written with; the protocol mix itself is for upscale/store.py."""
    import dataclasses

    import dem

    init = dem.CompressionSettings.__init__
    names = [f.name for f in dataclasses.fields(dem.CompressionSettings)]
    defaults = list(init.__defaults__)
    assert len(defaults) == len(names)  # every field has a default: they line up
    defaults[names.index("max_time_step_factor")] = 1.0
    defaults[names.index("settle_max_time_step_factor")] = None  # the settling cap (the default since round 7)
    defaults[names.index("settle_contact_time_step_factor")] = None
    defaults[names.index("ramp_max_time_step_factor")] = None  # the ramp's cap (the default since round 8)
    mp.setattr(init, "__defaults__", tuple(defaults))


@pytest.fixture(scope="module")
def dem_runs(tmp_path_factory):
    """The v1 sweep run fresh in both layouts (same numbers expected), and the v1 directory resumed, all with the
    fixed time step the v1 store was written with (``_default_of_the_v1_store``)."""
    with pytest.MonkeyPatch.context() as mp:
        _default_of_the_v1_store(mp)
        return _dem_runs(tmp_path_factory)


def _dem_runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("gasladder")
    spec = _v1_spec()
    new = run_sweep(spec, root / "new", executor="serial", progress=False)
    old = run_sweep(spec, root / "old", executor="serial", progress=False, share_packings=False)
    res = root / "resumed"
    shutil.copytree(V1, res)
    for name in ("p0-d0-m0-r0-h0-g1-t0-rep0-s0", "p0-d0-m0-r0-h0-g1-t0-rep0-s1", "p0-d0-m0-r0-h0-g0-t1-rep0-s1"):
        (res / "rves" / f"{name}.json").unlink()
    resumed = run_sweep(spec, res, executor="serial", progress=False)
    return root, new, old, resumed


def test_dem_gas_states_share_the_compression_with_the_numbers_of_separate_ladders(dem_runs):
    root, new, old, _ = dem_runs
    assert new.n_done == old.n_done == 8 and new.n_failed == old.n_failed == 0
    _close(build_table(root / "new"), build_table(root / "old"))
    recs = SweepStore(root / "new").records()
    assert {r["timings"]["n_states"] for r in recs} == {4}  # one compression per rung for the 4 states
    assert {r["timings"]["n_states"] for r in SweepStore(root / "old").records()} == {1}
    # the gas states differ (the solve saw their p and T), the mechanics do not
    by_rung: dict[int, list] = {}
    for r in recs:
        by_rung.setdefault(r["rung"], []).append(r)
    for rs in by_rung.values():
        assert len({json.dumps(r["stress_tensor"]) for r in rs}) == 1
        assert len({r["K"][0][0] for r in rs}) == 4


def test_a_directory_written_before_resumes_with_its_numbers(dem_runs):
    root, new, _, resumed = dem_runs
    assert resumed.n_skipped == 5 and resumed.n_done == 8 and resumed.n_failed == 0
    man = json.loads((root / "resumed" / "sweep.json").read_text())
    assert man["version"] == 1 and "jobs" not in man  # its manifest is kept as it was
    redone = {(r["ladder"], r["rung"]): r["timings"]["n_states"] for r in SweepStore(root / "resumed").records()
              if "n_states" in r["timings"]}  # the records the new code wrote: only the missing ones
    assert redone == {("p0-d0-m0-r0-h0-g1-t0-rep0", 0): 1, ("p0-d0-m0-r0-h0-g1-t0-rep0", 1): 2,
                      ("p0-d0-m0-r0-h0-g0-t1-rep0", 1): 2}
    # the table of the resumed directory is that of the old code's complete run, and of a fresh run: to 1e-9,
    # not 1e-12, because the kept records are the old code's and a kernel may sum in another order (the sc
    # lattice has no disorder to amplify last-bit differences; 1e-12 pinned the kernel's summation order)
    v1_full = root / "v1_full"
    shutil.copytree(V1, v1_full)
    _close(build_table(root / "resumed"), build_table(v1_full), rtol=1e-9)
    _close(build_table(root / "resumed"), build_table(root / "new"), rtol=1e-9)


def test_resuming_a_store_without_recorded_settings_says_which_defaults_it_uses(tmp_path, caplog):
    """A store written before the resolved settings were recorded cannot be checked: resuming it warns, naming
    the defaults its missing records get (no silent mix of protocols)."""
    import logging

    from upscale.sweep import run_sweep

    res = tmp_path / "v1"
    shutil.copytree(V1, res)
    with caplog.at_level(logging.WARNING, logger="upscale.store"):
        with pytest.MonkeyPatch.context() as mp:
            _default_of_the_v1_store(mp)
            run_sweep(_v1_spec(), res, executor="serial", progress=False)
    msg = " ".join(r.getMessage() for r in caplog.records if r.name == "upscale.store")
    assert "predates the recorded settings" in msg and "max_time_step_factor = 1.0" in msg
