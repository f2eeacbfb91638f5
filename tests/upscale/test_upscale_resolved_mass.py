"""Issue 12 round 11: the density scaling of the small spheres (``mass_scaling_radius_factor = 1``) and the elastic
contact limit (``contact_limit_stiffness = "elastic"``) are the defaults. The cache key of a sweep that does not set
them moves (pinned), a store recorded with round 10's defaults is refused naming both, and both set back to None
give round 10's resolved key again and resume it."""
import pytest

import dem
from dem.compress import ROUND10
from upscale.spec import SweepSpec
from upscale.store import SweepStore

DEM = {"name": "r", "point": "dem", "stress": [1e5], "replicates": 1, "n_particles": 50}
#: DEM's cache key with round 11's defaults; round 10's resolved part (test_upscale_resolved_spin.ROUND10_KEY)
ROUND11_KEY = "4ea2016804ec8b58-20f74bad"
ROUND10_RESOLVED_KEY = "dc665fa9"


def _manifest(resolved):
    return {"format": "granetc-sweep-store", "version": 2, "fingerprint": "abc", "spec": {}, "ladders": [],
            "jobs": [], "resolved": resolved}


def test_round_11s_defaults_move_the_key_and_refuse_a_round_10_store(tmp_path):
    s = dem.CompressionSettings()
    assert s.mass_scaling_radius_factor == 1.0 and s.contact_limit_stiffness == "elastic"
    spec = SweepSpec.from_mapping(DEM)
    assert spec.cache_key() == ROUND11_KEY
    now = spec.resolved_settings()
    assert now["compression"]["mass_scaling_radius_factor"] == 1.0
    assert now["compression"]["contact_limit_stiffness"] == "elastic"
    old = SweepSpec.from_mapping({**DEM, "compression": ROUND10})
    round10 = old.resolved_settings()
    assert not {"mass_scaling_radius_factor", "contact_limit_stiffness"} & set(round10["compression"])
    assert old.cache_key().split("-")[1] == ROUND10_RESOLVED_KEY != ROUND11_KEY.split("-")[1]
    SweepStore(tmp_path / "s").open(_manifest(round10))  # a store written with round 10's defaults
    with pytest.raises(ValueError, match=r"compression.mass_scaling_radius_factor = None \(now 1.0\)") as e:
        SweepStore(tmp_path / "s").open(_manifest(now))
    assert "compression.contact_limit_stiffness = None (now 'elastic')" in str(e.value)
    SweepStore(tmp_path / "s").open(_manifest(round10))  # with round 10's protocol it resumes
    # each alone, or another reference radius, is another protocol: another key
    keys = {SweepSpec.from_mapping({**DEM, "compression": c}).cache_key().split("-")[1]
            for c in ({"mass_scaling_radius_factor": None}, {"contact_limit_stiffness": None},
                      {"mass_scaling_radius_factor": 0.8})}
    assert len(keys) == 3 and not keys & {ROUND10_RESOLVED_KEY, ROUND11_KEY.split("-")[1]}


def test_the_reference_bed_key_does_not_read_them():
    """dem.column settles with dem.simulate (no step control, gravity): neither field is in a bed's key."""
    from dem.column import settle_settings_key

    assert settle_settings_key(dem.CompressionSettings()) == settle_settings_key(
        dem.CompressionSettings(**ROUND10))
