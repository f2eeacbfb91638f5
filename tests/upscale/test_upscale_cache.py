"""upscale.cache.cached_law: a sweep's law is computed once per spec fingerprint, then read back."""
from __future__ import annotations

import numpy as np
import pytest

import upscale
import upscale.sweep as sweep_mod
from upscale import SweepSpec, cached_law
from upscale.synthetic import synthetic_k

SPEC = {"name": "cache", "point": "synthetic", "stress": {"min": 1e4, "max": 1e6, "num": 3}, "replicates": 2,
        "synthetic": {"noise": 0.0}}


@pytest.fixture
def count_rves(monkeypatch):
    """Counts the RVEs the synthetic point function computes (serial executor: in this process)."""
    calls = []
    inner = sweep_mod.POINT_FUNCTIONS["synthetic"]

    def counting(task, on_record, skip):
        def rec(r):
            calls.append((task["key"], r["rung"]))
            on_record(r)
        return inner(task, rec, skip)
    monkeypatch.setitem(sweep_mod.POINT_FUNCTIONS, "synthetic", counting)
    return calls


def test_law_is_computed_once_and_reused(tmp_path, count_rves):
    law, info = cached_law(SPEC, "power", tmp_path, workers=1)
    assert len(count_rves) == 6 and info["n_computed"] == 6 and info["cached"] is False
    assert info["key"] == SweepSpec.from_mapping(SPEC).cache_key() == SweepSpec.from_mapping(SPEC).fingerprint()
    assert (tmp_path / "sweeps" / info["key"] / "law-power.json").is_file()
    assert info["dir"] == str((tmp_path / "sweeps" / info["key"]).resolve())
    # noise-free synthetic power law k = 0.05 sigma^(1/3): the fit is exact
    for s in (1e4, 3e5):
        assert law.k(s, law.validity["porosity"][0]) == pytest.approx(synthetic_k({}, s), rel=1e-9)
    law2, info2 = cached_law(SweepSpec.from_mapping(SPEC), "power", tmp_path, workers=1)
    assert len(count_rves) == 6, "the second call ran RVEs"
    assert info2["cached"] is True and info2["n_computed"] == 0 and info2["key"] == info["key"]
    assert law2.to_dict() == law.to_dict()
    # another form of the same sweep: fitted, but no RVE re-run
    law3, info3 = cached_law(SPEC, "interp", tmp_path, workers=1)
    assert len(count_rves) == 6 and info3["cached"] is False and info3["dir"] == info["dir"]


def test_changed_spec_gets_another_key(tmp_path, count_rves):
    _, a = cached_law(SPEC, "power", tmp_path, workers=1)
    _, b = cached_law({**SPEC, "replicates": 3}, "power", tmp_path, workers=1)
    _, c = cached_law({**SPEC, "name": "renamed"}, "power", tmp_path, workers=1)
    assert a["key"] != b["key"] and b["cached"] is False and len(count_rves) == 6 + 9
    assert c["key"] == a["key"] and c["cached"] is True  # the name is not part of the results


def test_cached_law_bad_input(tmp_path):
    with pytest.raises(ValueError, match="unknown law form"):
        cached_law(SPEC, "spline", tmp_path)
    with pytest.raises(ValueError, match="replicates"):
        cached_law({**SPEC, "replicates": 0}, "power", tmp_path)


def test_failed_rves_are_an_error_and_leave_no_law(tmp_path, monkeypatch):
    monkeypatch.setenv("GRANETC_SYNTHETIC_FAIL", "*:1")
    with pytest.raises(ValueError, match="failed"):
        cached_law(SPEC, "power", tmp_path, workers=1)
    assert not list(tmp_path.glob("sweeps/*/law-*.json"))
    monkeypatch.delenv("GRANETC_SYNTHETIC_FAIL")
    law, info = cached_law(SPEC, "power", tmp_path, workers=1)
    assert info["n_computed"] == 4 and np.isfinite(law.k(1e5, law.validity["porosity"][0]))


def test_exported():
    assert upscale.cached_law is cached_law


def test_cost_of_the_law_is_kept(tmp_path):
    _, a = cached_law({**SPEC, "synthetic": {"sleep": 0.02}}, "power", tmp_path, workers=1)
    _, b = cached_law({**SPEC, "synthetic": {"sleep": 0.02}}, "power", tmp_path, workers=1)
    assert a["compute_time_s"] >= 6 * 0.02 and b["compute_time_s"] == a["compute_time_s"]
    assert b["time_s"] < a["compute_time_s"]
