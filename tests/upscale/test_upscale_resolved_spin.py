"""Issue 12 round 9: the spin limit in the settling step once it stalls (``spin_time_step_limit = "stall"``) is the
default: the
cache key of a sweep that does not set it moves (pinned), a store recorded with round 8's defaults (no such field)
is refused naming the key, and the field set to None (round 8's protocol) gives round 8's key again and resumes it."""
import pytest

import dem
from upscale.spec import SweepSpec
from upscale.store import SweepStore

DEM = {"name": "r", "point": "dem", "stress": [1e5], "replicates": 1, "n_particles": 50}
#: DEM's cache key with round 9's defaults; round 8's resolved part (test_upscale_resolved.ROUND8_KEY) is 5bf70638
ROUND9_KEY = "4ea2016804ec8b58-f5ca995a"
ROUND8_RESOLVED_KEY = "5bf70638"


def _manifest(resolved):
    return {"format": "granetc-sweep-store", "version": 2, "fingerprint": "abc", "spec": {}, "ladders": [],
            "jobs": [], "resolved": resolved}


def test_the_spin_limit_default_moves_the_key_and_refuses_a_round_8_store(tmp_path):
    assert dem.CompressionSettings().spin_time_step_limit == "stall"
    spec = SweepSpec.from_mapping(DEM)
    assert spec.cache_key() == ROUND9_KEY
    now = spec.resolved_settings()
    assert now["compression"]["spin_time_step_limit"] == "stall"
    assert now["compression"]["spin_stall_checks"] == 20
    old = SweepSpec.from_mapping({**DEM, "compression": {"spin_time_step_limit": None}})
    round8 = old.resolved_settings()
    assert "spin_time_step_limit" not in round8["compression"] and "spin_stall_checks" not in round8["compression"]
    assert "spin_time_step_limit" not in round8["compression"]  # off: left out of the record, as before it existed
    assert old.cache_key().split("-")[1] == ROUND8_RESOLVED_KEY != ROUND9_KEY.split("-")[1]
    SweepStore(tmp_path / "s").open(_manifest(round8))  # a store written with round 8's defaults
    with pytest.raises(ValueError, match=r"compression.spin_time_step_limit = None \(now 'stall'\)"):
        SweepStore(tmp_path / "s").open(_manifest(now))
    SweepStore(tmp_path / "s").open(_manifest(round8))  # with the spin limit off it resumes
    # "always", "settle" and another stall count are other protocols: other keys
    keys = {SweepSpec.from_mapping({**DEM, "compression": c}).cache_key().split("-")[1]
            for c in ({"spin_time_step_limit": "always"}, {"spin_time_step_limit": "settle"}, {"spin_stall_checks": 10})}
    assert len(keys) == 3 and not keys & {ROUND8_RESOLVED_KEY, ROUND9_KEY.split("-")[1]}
