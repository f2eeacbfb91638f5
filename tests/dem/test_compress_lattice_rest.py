"""A 2x2x2 FCC lattice between servo walls, its positions moved by 1e-6 of the radius (docs/dem.md "Round 8: a
lattice that would not come to rest"): with the default settling step (2.5 dt_R here) the Cundall damping of the
spins keeps a sliding limit cycle going; the documented workarounds, a settling cap of 2 or no local damping in the
settling, bring it to rest within a few hundred steps, while the exact lattice is static in 200 steps either way."""
import numpy as np
import pytest

import dem
from dem.packing import Packing, fcc

R = 1.5e-3


def _jittered(eps):
    p = fcc((2, 2, 2), R)
    rng = np.random.default_rng(1)
    return Packing(p.positions + eps * R * rng.uniform(-1, 1, p.positions.shape), p.radii, p.box_lo, p.box_hi,
                   p.periodic)


@pytest.mark.parametrize("changes", [{"settle_max_time_step_factor": 2.0}, {"settle_local_damping": 0.0}])
def test_the_jittered_lattice_comes_to_rest_with_the_documented_workarounds(changes):
    s = dem.CompressionSettings(max_steps=3000).replace(**changes)
    res = dem.compress(_jittered(1e-6), (dem.get_material("zhang2011"),), 1e5, settings=s)
    assert res.converged and res.n_steps <= 500
    assert res.unbalanced_force_ratio < s.unbalanced_force_tol
    # no rattler: every sphere of the lattice stays in the load-carrying skeleton
    assert res.n_rattlers == 0
    np.testing.assert_allclose(np.diag(res.stress_tensor), 1e5, rtol=5e-3)


def test_the_exact_lattice_is_static_at_the_default_step():
    res = dem.compress(_jittered(0.0), (dem.get_material("zhang2011"),), 1e5,
                       settings=dem.CompressionSettings(max_steps=3000))
    assert res.converged and res.n_steps <= 300
