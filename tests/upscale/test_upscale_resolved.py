"""A sweep store records the resolved compression/thermal settings: a resume after a default changed is refused
with the keys that differ, and caches are keyed by them (the fingerprint hashes the tables as written)."""
import dataclasses

import pytest

import dem
import dem.thermal as thermal
from dem.compress import OPT_IN_SETTINGS, ROUND10
from upscale.spec import SweepSpec
from upscale.store import SweepStore

DEM = {"name": "r", "point": "dem", "stress": [1e5], "replicates": 1, "n_particles": 50}


def _manifest(resolved):
    return {"format": "granetc-sweep-store", "version": 2, "fingerprint": "abc", "spec": {}, "ladders": [],
            "jobs": [], "resolved": resolved}


def test_resolved_settings_fill_every_default():
    r = SweepSpec.from_mapping({**DEM, "compression": {"local_damping": 0.2}}).resolved_settings()
    # every field, but the opt-in ones while off (dem.compress.OPT_IN_SETTINGS at None: they change no result then;
    # the continuation is off by default, the settling cap on since round 7)
    base = dem.CompressionSettings()
    off = {k for key, dep in OPT_IN_SETTINGS.items() if getattr(base, key) is None for k in (key, *dep)}
    assert off == {"continuation_stress_ratio", "continuation_min_factor"}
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
    """Round 6 added opt-in compression fields (off at None). The continuation is still off by default: its fields
    stay out of the record, so a store recorded without them resumes; turning it on changes the key and is refused
    naming it."""
    spec = SweepSpec.from_mapping(DEM)
    was = {**spec.resolved_settings()}
    assert "continuation_stress_ratio" not in was["compression"]
    assert "continuation_min_factor" not in was["compression"]
    SweepStore(tmp_path / "s").open(_manifest(was))
    SweepStore(tmp_path / "s").open(_manifest(spec.resolved_settings()))
    on = SweepSpec.from_mapping({**DEM, "compression": {"continuation_stress_ratio": 1.4e-4}})
    assert on.cache_key() != spec.cache_key()
    with pytest.raises(ValueError, match=r"compression.continuation_stress_ratio = None \(now 0.00014\)"):
        SweepStore(tmp_path / "s").open(_manifest(on.resolved_settings()))


#: the resolved compression part of ``DEM``'s cache key with round 6's defaults (b473533 .. b0d05f6: the settling
#: cap off), and with round 7's (the settling cap 3 / 0.6 on by default)
ROUND6_RESOLVED_KEY = "c0332b0c"
ROUND7_KEY = "4ea2016804ec8b58-234bc8ed"
#: the same with round 8's defaults (the ramp at the Rayleigh-based step, ramp_max_time_step_factor 1)
ROUND8_KEY = "4ea2016804ec8b58-5bf70638"
#: round 8's defaults: no spin limit in the settling step (round 9's and 10's default; keys in test_upscale_resolved_spin.py),
#: and round 10's masses and contact limit (round 11's defaults: test_upscale_resolved_mass.py)
ROUND8 = {"spin_time_step_limit": None, **ROUND10}
#: round 7's defaults: the ramp's cap as the approach's
ROUND7 = {"ramp_max_time_step_factor": None, **ROUND8}


def test_the_settling_cap_default_moves_the_key_and_refuses_a_round_6_store(tmp_path):
    """The settling cap (settle_max_time_step_factor 3, settle_contact_time_step_factor 0.6) became the default in
    round 7: a conscious default change, so the cache key of a spec that does not set them moves (pinned), a store
    recorded with round 6's defaults (no settle_* fields) is refused naming both keys, and setting both to None (the
    settling cap off, the old behaviour) gives round 6's resolved settings and key part again, and resumes it."""
    # round 7's defaults (round 8's below; a compression table in the spec moves the fingerprint part of the key, the
    # resolved part is the settings')
    spec = SweepSpec.from_mapping({**DEM, "compression": dict(ROUND7)})
    assert dem.CompressionSettings().settle_max_time_step_factor == 3.0
    assert dem.CompressionSettings().settle_contact_time_step_factor == 0.6
    assert spec.cache_key().split("-")[1] == ROUND7_KEY.split("-")[1]
    now = spec.resolved_settings()
    assert now["compression"]["settle_max_time_step_factor"] == 3.0
    assert now["compression"]["settle_contact_time_step_factor"] == 0.6
    off = SweepSpec.from_mapping({**DEM, "compression": {"settle_max_time_step_factor": None,
                                                         "settle_contact_time_step_factor": None, **ROUND7}})
    round6 = off.resolved_settings()
    assert not {"settle_max_time_step_factor", "settle_contact_time_step_factor"} & set(round6["compression"])
    assert off.cache_key().split("-")[1] == ROUND6_RESOLVED_KEY
    assert spec.cache_key().split("-")[1] != ROUND6_RESOLVED_KEY
    SweepStore(tmp_path / "s").open(_manifest(round6))  # a store written with round 6's defaults
    with pytest.raises(ValueError, match=r"compression.settle_contact_time_step_factor = None \(now 0.6\); "
                                         r"compression.settle_max_time_step_factor = None \(now 3.0\)"):
        SweepStore(tmp_path / "s").open(_manifest(now))
    SweepStore(tmp_path / "s").open(_manifest(round6))  # with the cap off it resumes


def test_the_ramp_cap_default_moves_the_key_and_refuses_a_round_7_store(tmp_path):
    """Round 8: the ramp runs at the Rayleigh-based step by default (ramp_max_time_step_factor 1; cap 2 there shifted
    phi at 10 kPa, docs/dem.md): the cache key of a spec that does not set it moves (pinned), a store recorded with
    round 7's defaults (no ramp field) is refused naming the key, and the field set to None (round 7's protocol)
    gives round 7's key again and resumes that store."""
    assert dem.CompressionSettings().ramp_max_time_step_factor == 1.0
    spec = SweepSpec.from_mapping({**DEM, "compression": dict(ROUND8)})  # round 8's defaults (round 9's: the spin)
    assert spec.cache_key().split("-")[1] == ROUND8_KEY.split("-")[1] != ROUND7_KEY.split("-")[1]
    now = spec.resolved_settings()
    assert now["compression"]["ramp_max_time_step_factor"] == 1.0
    old = SweepSpec.from_mapping({**DEM, "compression": dict(ROUND7)})
    round7 = old.resolved_settings()
    assert "ramp_max_time_step_factor" not in round7["compression"]
    assert old.cache_key().split("-")[1] == ROUND7_KEY.split("-")[1]
    SweepStore(tmp_path / "s").open(_manifest(round7))  # a store written with round 7's defaults
    with pytest.raises(ValueError, match=r"compression.ramp_max_time_step_factor = None \(now 1.0\)"):
        SweepStore(tmp_path / "s").open(_manifest(now))
    SweepStore(tmp_path / "s").open(_manifest(round7))  # with the ramp's cap as round 7's it resumes


#: the fingerprint part of ``DEM``'s cache key (the spec as written; the resolved part after the "-" is pinned
#: above): a sweep that does not set stress_ratio, or sets it to 1, keeps it
DEM_FINGERPRINT = "4ea2016804ec8b58"


def test_stress_ratio_enters_the_key_only_when_not_one():
    """stress_ratio = 1 (the default, isotropic) is left out of the fingerprint: the key of every sweep made before
    it existed stays; any other ratio is in it (a cache must not serve isotropic RVEs for anisotropic ones)."""
    spec = SweepSpec.from_mapping(DEM)
    assert spec.stress_ratio == 1.0 and spec.fingerprint() == DEM_FINGERPRINT
    one = SweepSpec.from_mapping({**DEM, "stress_ratio": 1.0})
    assert one == spec and one.cache_key() == spec.cache_key()
    r = SweepSpec.from_mapping({**DEM, "stress_ratio": 0.75})
    assert r.fingerprint() != DEM_FINGERPRINT and r.cache_key().split("-")[1] == spec.cache_key().split("-")[1]
    assert SweepSpec.from_mapping({**DEM, "stress_ratio": 0.5}).fingerprint() != r.fingerprint()
    assert SweepSpec.from_mapping(r.to_dict()) == r and r.to_dict()["stress_ratio"] == 0.75
    assert "stress_ratio" not in spec.to_dict()  # the plain data of an isotropic sweep as before
