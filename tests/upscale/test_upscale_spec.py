"""SweepSpec: validation, the stress grid, seeds."""
from __future__ import annotations

import numpy as np
import pytest

from upscale.spec import PackingProtocol, SweepSpec, ladder_seed


def test_log_spaced_stress_grid_is_exact_at_the_ends():
    s = SweepSpec.from_mapping({"stress": {"min": 1e4, "max": 1e7, "num": 4}})
    assert s.stress == (1e4, 1e5, 1e6, 1e7)
    np.testing.assert_allclose(np.diff(np.log10(s.stress)), 1.0, rtol=1e-12)


def test_unknown_key_has_did_you_mean_hint():
    with pytest.raises(ValueError, match="did you mean 'replicates'"):
        SweepSpec.from_mapping({"replicate": 3})
    with pytest.raises(ValueError, match="did you mean 'friction'"):
        SweepSpec.from_mapping({"packing": [{"kind": "random", "fricton": 0.1}]})


@pytest.mark.parametrize("bad, msg", [
    ({"stress": [1e5, 1e4]}, "strictly increasing"),
    ({"stress": {"min": 1e4, "max": 1e3, "num": 3}}, "stress.max"),
    ({"diameter": [-1e-3]}, "diameter must be"),
    ({"replicates": 0}, "replicates must be"),
    ({"packing": [{"kind": "hcp"}]}, "packing kind"),
    ({"packing": [{"kind": "sc", "solid_fraction": 0.5}]}, "random packings only"),
    ({"packing": ["sc", "sc"]}, "distinct labels"),
    ({"point": "nope"}, "point must be"),
])
def test_invalid_specs_say_what_is_wrong(bad, msg):
    with pytest.raises(ValueError, match=msg):
        SweepSpec.from_mapping(bad)


def test_to_dict_round_trip_and_fingerprint():
    s = SweepSpec.from_mapping({"stress": [1e5, 1e6], "packing": [{"kind": "random", "friction": 0.2}, "sc"],
                                "diameter": [4e-3, 6e-3], "thermal": {"directions": ["x"]}})
    t = SweepSpec.from_mapping(s.to_dict())
    assert t == s
    assert t.fingerprint() == s.fingerprint()
    assert s.replace(name="other").fingerprint() == s.fingerprint()  # the name does not change results
    assert s.replace(replicates=4).fingerprint() != s.fingerprint()


def test_ladders_cover_the_grid_and_seeds_are_distinct():
    s = SweepSpec.from_mapping({"stress": [1e5, 1e6, 1e7], "packing": ["random", "sc"], "diameter": [4e-3, 6e-3],
                                "replicates": 3})
    ladders = s.ladders()
    assert len(ladders) == 2 * 2 * 3
    assert s.n_rves == 3 * len(ladders)
    assert len({L.seed for L in ladders}) == len(ladders)
    assert len({L.key for L in ladders}) == len(ladders)


def test_seeds_depend_on_values_not_on_other_points_or_order():
    a = SweepSpec.from_mapping({"diameter": [4e-3, 6e-3], "seed": 7})
    b = SweepSpec.from_mapping({"diameter": [6e-3], "seed": 7})
    seed_a = {(a.diameter[L.index[1]], L.replicate): L.seed for L in a.ladders()}
    seed_b = {(b.diameter[L.index[1]], L.replicate): L.seed for L in b.ladders()}
    for key, seed in seed_b.items():
        assert seed_a[key] == seed
    c = SweepSpec.from_mapping({"diameter": [6e-3], "seed": 8})
    assert {L.seed for L in c.ladders()}.isdisjoint(seed_b.values())
    # the derivation itself is pinned: independent of dict order
    assert ladder_seed(0, {"x": 1, "y": 2}, 0) == ladder_seed(0, {"y": 2, "x": 1}, 0)


def test_packing_labels_and_lattice_cells():
    assert PackingProtocol(kind="random", friction=0.3).label == "random-mu0.3"
    s = SweepSpec(n_particles=500)
    assert s.lattice_cells("sc") == (8, 8, 8)
    assert s.lattice_cells("fcc") == (5, 5, 5)
