"""Issue 12 round 9: the spin limit in the settling step once it stalls (``spin_time_step_limit = "stall"``) was the
default; since round 10 its rule is ``"stall-peak"`` (the lowest restarted at the settling's highest check, 30 checks
without 5 % progress). The cache key of a sweep that does not set it moves (pinned), a store recorded with round 8's
or round 9's defaults is refused naming the keys, and the fields set back (None: round 8; "stall" with 20 checks:
round 9) give their keys again and resume them. Since round 11 the defaults are round 11's (test_upscale_resolved_mass):
these tests set round 10's masses and contact limit back (``dem.compress.ROUND10``) and compare the resolved part."""
import pytest

import dem
from dem.compress import ROUND10
from upscale.spec import SweepSpec
from upscale.store import SweepStore

DEM = {"name": "r", "point": "dem", "stress": [1e5], "replicates": 1, "n_particles": 50,
       "compression": dict(ROUND10)}
#: DEM's cache key with round 10's defaults; round 9's resolved part is f5ca995a, round 8's
#: (test_upscale_resolved.ROUND8_KEY) 5bf70638
ROUND10_KEY = "4ea2016804ec8b58-dc665fa9"
ROUND9_RESOLVED_KEY = "f5ca995a"
ROUND8_RESOLVED_KEY = "5bf70638"
#: round 9's defaults
ROUND9 = {"spin_time_step_limit": "stall", "spin_stall_checks": 20}


def _manifest(resolved):
    return {"format": "granetc-sweep-store", "version": 2, "fingerprint": "abc", "spec": {}, "ladders": [],
            "jobs": [], "resolved": resolved}


def test_the_spin_limit_default_moves_the_key_and_refuses_a_round_8_store(tmp_path):
    assert dem.CompressionSettings().spin_time_step_limit == "stall-peak"
    spec = SweepSpec.from_mapping(DEM)
    assert spec.cache_key().split("-")[1] == ROUND10_KEY.split("-")[1]
    now = spec.resolved_settings()
    assert now["compression"]["spin_time_step_limit"] == "stall-peak"
    assert now["compression"]["spin_stall_checks"] == 30 and now["compression"]["spin_stall_progress"] == 0.05
    old = SweepSpec.from_mapping({**DEM, "compression": {"spin_time_step_limit": None, **ROUND10}})
    round8 = old.resolved_settings()
    assert not {"spin_time_step_limit", "spin_stall_checks", "spin_stall_progress"} & set(round8["compression"])
    assert old.cache_key().split("-")[1] == ROUND8_RESOLVED_KEY != ROUND10_KEY.split("-")[1]
    SweepStore(tmp_path / "s").open(_manifest(round8))  # a store written with round 8's defaults
    with pytest.raises(ValueError, match=r"compression.spin_time_step_limit = None \(now 'stall-peak'\)"):
        SweepStore(tmp_path / "s").open(_manifest(now))
    SweepStore(tmp_path / "s").open(_manifest(round8))  # with the spin limit off it resumes
    # "always", "settle", another stall count or progress are other protocols: other keys
    keys = {SweepSpec.from_mapping({**DEM, "compression": {**c, **ROUND10}}).cache_key().split("-")[1]
            for c in ({"spin_time_step_limit": "always"}, {"spin_time_step_limit": "settle"}, {"spin_stall_checks": 10},
                      {"spin_stall_progress": 0.1})}
    assert len(keys) == 4 and not keys & {ROUND8_RESOLVED_KEY, ROUND9_RESOLVED_KEY, ROUND10_KEY.split("-")[1]}


def test_a_round_9_store_is_refused_naming_the_stall_rule_and_resumes_with_round_9s_rule(tmp_path):
    """Round 9's record has "stall" with 20 checks and no spin_stall_progress (only "stall-peak" reads it): its
    resolved key comes back with those two fields set, whatever spin_stall_progress says."""
    r9 = SweepSpec.from_mapping({**DEM, "compression": {**ROUND9, **ROUND10}})
    round9 = r9.resolved_settings()
    assert "spin_stall_progress" not in round9["compression"]
    assert r9.cache_key().split("-")[1] == ROUND9_RESOLVED_KEY
    other = SweepSpec.from_mapping({**DEM, "compression": {**ROUND9, "spin_stall_progress": 0.2, **ROUND10}})
    assert other.cache_key().split("-")[1] == ROUND9_RESOLVED_KEY
    now = SweepSpec.from_mapping(DEM).resolved_settings()
    SweepStore(tmp_path / "s").open(_manifest(round9))  # a store written with round 9's defaults
    with pytest.raises(ValueError, match=r"compression.spin_time_step_limit = 'stall' \(now 'stall-peak'\)") as e:
        SweepStore(tmp_path / "s").open(_manifest(now))
    assert "compression.spin_stall_checks = 20 (now 30)" in str(e.value)
    SweepStore(tmp_path / "s").open(_manifest(round9))  # with round 9's rule it resumes
