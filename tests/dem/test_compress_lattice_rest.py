"""A 2x2x2 FCC lattice between servo walls, its positions moved by 1e-12 or 1e-6 of the radius (docs/dem.md
"Round 8: a lattice that would not come to rest", "round 9"): at round 8's settling step (2.5 dt_R here, set by the
normal stiffnesses alone) the Cundall damping of the spins keeps a sliding spin limit cycle going. Since round 9 the
settling step also respects the spheres' spin on their tangential springs once the settling has stalled
(``spin_time_step_limit = "stall-peak"``, the default since round 10: after ``spin_stall_checks`` = 30 checks without
5 % progress since the settling's highest check; round 9's ``"stall"``: 20 checks without a new lowest), and the
lattice is static a few hundred steps after that; in the whole settling (``"settle"``) at once. With the limit off
the cycle is back (the check that this test still sees the mechanism), and round 8's documented workarounds still
work."""
import math

import numpy as np
import pytest

import dem
from dem.packing import Packing, fcc

R = 1.5e-3
MAT = dem.get_material("zhang2011")


def _jittered(eps):
    p = fcc((2, 2, 2), R)
    rng = np.random.default_rng(1)
    return Packing(p.positions + eps * R * rng.uniform(-1, 1, p.positions.shape), p.radii, p.box_lo, p.box_hi,
                   p.periodic)


def _check_static(res, s, max_steps=500):
    assert res.converged and res.n_steps <= max_steps
    assert res.unbalanced_force_ratio < s.unbalanced_force_tol
    # no rattler: every sphere of the lattice stays in the load-carrying skeleton
    assert res.n_rattlers == 0
    np.testing.assert_allclose(np.diag(res.stress_tensor), 1e5, rtol=5e-3)


@pytest.mark.parametrize("rule", [{}, {"spin_time_step_limit": "stall", "spin_stall_checks": 20}])
@pytest.mark.parametrize("eps", [1e-12, 1e-6])
def test_the_jittered_lattice_comes_to_rest_by_default(eps, rule):
    """By default (round 10's rule) and with round 9's: the cycle's measure is flat (it decays by ~1e-4 per check),
    so no check after the settling's first ones brings progress: stalled spin_stall_checks checks later."""
    s = dem.CompressionSettings(max_steps=6000).replace(**rule)
    if not rule:
        assert s.spin_time_step_limit == "stall-peak" and s.spin_stall_checks == 30
    res = dem.compress(_jittered(eps), (MAT,), 1e5, settings=s)
    stalled = res.phases["stalled_at"]
    assert stalled is not None and stalled <= (s.spin_stall_checks + 10) * s.check_interval
    _check_static(res, s, max_steps=stalled + 500)
    # from there the spin limit set the settling step: below round 8's 2.5 dt_R (about 1.7 dt_R)
    dt_r = s.time_step_factor * dem.critical_time_step(res.packing.radii, (MAT,))
    assert 1.0 < res.time_step / dt_r < 2.0


@pytest.mark.parametrize("eps", [1e-12, 1e-6])
def test_the_spin_limit_in_the_whole_settling_brings_it_to_rest_at_once(eps):
    s = dem.CompressionSettings(max_steps=3000, spin_time_step_limit="settle")
    res = dem.compress(_jittered(eps), (MAT,), 1e5, settings=s)
    _check_static(res, s)
    assert res.phases["stalled_at"] is None  # (the stall is the default's trigger only)


def test_without_the_spin_limit_the_limit_cycle_is_back():
    """Round 8's protocol (the spin limit off): the jittered lattice is not static after 3000 steps (it was not
    after 2e5 either), a net force of the order of the contact forces on the spinning spheres."""
    s = dem.CompressionSettings(max_steps=3000, spin_time_step_limit=None)
    res = dem.compress(_jittered(1e-6), (MAT,), 1e5, settings=s)
    assert not res.converged
    assert res.unbalanced_force_ratio > 0.3
    dt_r = s.time_step_factor * dem.critical_time_step(res.packing.radii, (MAT,))
    assert res.time_step / dt_r == pytest.approx(2.5, abs=0.1)


@pytest.mark.parametrize("changes", [{"settle_max_time_step_factor": 2.0}, {"settle_local_damping": 0.0}])
def test_round_8s_workarounds_still_bring_it_to_rest(changes):
    s = dem.CompressionSettings(max_steps=3000, spin_time_step_limit=None).replace(**changes)
    res = dem.compress(_jittered(1e-6), (MAT,), 1e5, settings=s)
    _check_static(res, s)


def test_the_exact_lattice_is_static_at_the_default_step():
    """Whether the exact lattice keeps its symmetry depends on the round-off (with round 8's kernel static after 200
    steps; the fused multiply-adds of round 9 break it and it stalls in the cycle first): static either way."""
    s = dem.CompressionSettings(max_steps=6000)
    res = dem.compress(_jittered(0.0), (MAT,), 1e5, settings=s)
    stalled = res.phases["stalled_at"]
    assert stalled is None or stalled <= (s.spin_stall_checks + 10) * s.check_interval
    _check_static(res, s, max_steps=(stalled or 0) + 500)
    assert math.isfinite(res.time_step)
