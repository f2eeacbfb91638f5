"""A sweep store records the resolved compression/thermal settings: a resume after a default changed is refused
with the keys that differ, and caches are keyed by them (the fingerprint hashes the tables as written)."""
import dataclasses

import pytest

import dem
import dem.thermal as thermal
from upscale.spec import SweepSpec
from upscale.store import SweepStore

DEM = {"name": "r", "point": "dem", "stress": [1e5], "replicates": 1, "n_particles": 50}


def _manifest(resolved):
    return {"format": "granetc-sweep-store", "version": 2, "fingerprint": "abc", "spec": {}, "ladders": [],
            "jobs": [], "resolved": resolved}


def test_resolved_settings_fill_every_default():
    r = SweepSpec.from_mapping({**DEM, "compression": {"local_damping": 0.2}}).resolved_settings()
    assert set(r["compression"]) == {f.name for f in dataclasses.fields(dem.CompressionSettings)}
    assert set(r["thermal"]) == {f.name for f in dataclasses.fields(thermal.ThermalSettings)}
    assert r["compression"]["local_damping"] == 0.2
    assert r["compression"]["max_time_step_factor"] == dem.CompressionSettings().max_time_step_factor
    assert r["thermal"]["directions"] == "xyz"  # the sweep's own default
    assert SweepSpec.from_mapping({**DEM, "point": "synthetic"}).resolved_settings() == {}


def test_a_resume_with_other_defaults_is_refused_with_the_keys(tmp_path):
    spec = SweepSpec.from_mapping(DEM)
    was = spec.resolved_settings()
    d = dem.CompressionSettings().max_time_step_factor  # the default; the test changes it to d + 1
    now = {**was, "compression": {**was["compression"], "max_time_step_factor": d + 1.0}}
    SweepStore(tmp_path / "s").open(_manifest(was))
    SweepStore(tmp_path / "s").open(_manifest(was))  # the same settings resume
    with pytest.raises(ValueError, match=rf"compression.max_time_step_factor = {d} \(now {d + 1.0}\)"):
        SweepStore(tmp_path / "s").open(_manifest(now))
    # a store written before the settings were recorded resumes as it is
    old = _manifest(was)
    del old["resolved"]
    SweepStore(tmp_path / "o").open(old)
    SweepStore(tmp_path / "o").open(_manifest(now))


def test_the_cache_key_follows_the_resolved_settings(monkeypatch):
    spec = SweepSpec.from_mapping(DEM)
    key = spec.cache_key()
    assert key.startswith(spec.fingerprint() + "-")
    real = SweepSpec.resolved_settings

    def changed(self):
        r = real(self)
        r["compression"]["max_time_step_factor"] += 1.0
        return r

    monkeypatch.setattr(SweepSpec, "resolved_settings", changed)
    assert spec.cache_key() != key and spec.fingerprint() == key.split("-")[0]
