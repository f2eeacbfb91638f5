"""A sweep store records the resolved compression/thermal settings: a resume after a default changed is refused
with the keys that differ, and caches are keyed by them (the fingerprint hashes the tables as written)."""
import dataclasses

import pytest

import dem
import dem.thermal as thermal
from dem.compress import OPT_IN_SETTINGS
from upscale.spec import SweepSpec
from upscale.store import SweepStore

DEM = {"name": "r", "point": "dem", "stress": [1e5], "replicates": 1, "n_particles": 50}


def _manifest(resolved):
    return {"format": "granetc-sweep-store", "version": 2, "fingerprint": "abc", "spec": {}, "ladders": [],
            "jobs": [], "resolved": resolved}


def test_resolved_settings_fill_every_default():
    r = SweepSpec.from_mapping({**DEM, "compression": {"local_damping": 0.2}}).resolved_settings()
    # every field, but the opt-in ones while off (dem.compress.OPT_IN_SETTINGS: they change no result then)
    off = {k for key, dep in OPT_IN_SETTINGS.items() for k in (key, *dep)}
    assert set(r["compression"]) == {f.name for f in dataclasses.fields(dem.CompressionSettings)} - off
    on = SweepSpec.from_mapping({**DEM, "compression": {"continuation_stress_ratio": 1e-4}}).resolved_settings()
    assert on["compression"]["continuation_stress_ratio"] == 1e-4
    assert on["compression"]["continuation_min_factor"] == dem.CompressionSettings().continuation_min_factor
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


def test_an_opt_in_setting_left_off_keeps_the_keys_of_before_it_existed(tmp_path):
    """Round 6 added opt-in compression fields (off at None). A sweep spec that does not use them keeps the cache key
    it had at b473533 (pinned: 4ea2016804ec8b58-c0332b0c; a conscious default change moves it), so laws cached
    then are found; a store recorded then (without the fields) resumes; turning one on changes the key."""
    spec = SweepSpec.from_mapping(DEM)
    assert spec.cache_key() == "4ea2016804ec8b58-c0332b0c"
    was = {**spec.resolved_settings()}
    assert not set(OPT_IN_SETTINGS) & set(was["compression"])
    SweepStore(tmp_path / "s").open(_manifest(was))
    SweepStore(tmp_path / "s").open(_manifest(spec.resolved_settings()))
    on = SweepSpec.from_mapping({**DEM, "compression": {"settle_max_time_step_factor": 3.0}})
    assert on.cache_key() != spec.cache_key()
    with pytest.raises(ValueError, match=r"compression.settle_max_time_step_factor = None \(now 3.0\)"):
        SweepStore(tmp_path / "s").open(_manifest(on.resolved_settings()))
