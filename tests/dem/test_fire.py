"""FIRE (dem.fire): the mixing rule of Bitzek et al. (2006) exactly, and compress(minimiser="fire")
reaching the exact static lattice answer and a static random packing under the same criteria."""
import math

import numpy as np
import pytest

from dem import CompressionSettings, compress, get_material, random_loose, simple_cubic
from dem.compress import FIXED_STEP
from dem.fire import fire_mix

MAT = get_material("zhang2011")
PARAMS = (5, 1.1, 0.5, 0.1, 0.99, 3e-6, 2e-8)  # n_min, f_inc, f_dec, alpha_start, f_alpha, dt_max, dt_min


def test_downhill_mixing_is_bitzek_rule_and_step_grows_after_n_min():
    rng = np.random.default_rng(0)
    f, t = rng.normal(size=(7, 3)), rng.normal(size=(7, 3))
    v, w = f + 0.3 * rng.normal(size=(7, 3)), t + 0.3 * rng.normal(size=(7, 3))  # P > 0
    v0, w0 = v.copy(), w.copy()
    state = np.array([1e-6, 0.1, 5.0])  # already n_min downhill steps
    power = fire_mix(v, w, f, t, state, *PARAMS)
    assert math.isclose(power, float(np.sum(f * v0) + np.sum(t * w0)), rel_tol=1e-12)
    a = 0.1
    np.testing.assert_allclose(v, (1 - a) * v0 + a * np.linalg.norm(v0) * f / np.linalg.norm(f), rtol=1e-12)
    np.testing.assert_allclose(w, (1 - a) * w0 + a * np.linalg.norm(w0) * t / np.linalg.norm(t), rtol=1e-12)
    np.testing.assert_allclose(state, [1.1e-6, 0.099, 6.0], rtol=1e-12)
    state[0] = 2.9e-6
    fire_mix(v, w, f, t, state, *PARAMS)
    assert state[0] == 3e-6  # capped at dt_max


def test_uphill_stops_everything_halves_step_and_resets_alpha():
    rng = np.random.default_rng(1)
    f = rng.normal(size=(5, 3))
    v, w, t = -f, np.zeros((5, 3)), np.zeros((5, 3))
    state = np.array([1e-6, 0.05, 9.0])
    assert fire_mix(v, w, f, t, state, *PARAMS) < 0
    assert not v.any() and not w.any()
    np.testing.assert_allclose(state, [0.5e-6, 0.1, 0.0])


def test_fire_compression_of_simple_cubic_carries_sigma_d2_per_contact():
    tight = dict(unbalanced_force_tol=1e-7, kinetic_energy_tol=1e-12, stress_tol=1e-7, max_steps=200_000)
    sigma, n = 2e5, 3
    r = compress(simple_cubic((n, n, n), 1e-3), (MAT,), sigma, effects=frozenset(),
                 settings=CompressionSettings(minimiser="fire", **tight))
    assert r.converged and r.contacts.n_contacts == 54
    L = r.packing.lengths
    for axis in range(3):
        along = np.abs(r.contacts.branch[:, axis]) > 1e-4
        np.testing.assert_allclose(r.contacts.normal_force[along], sigma * np.prod(np.delete(L, axis)) / n ** 2,
                                   rtol=1e-6)


def test_fire_random_frictional_compression_is_static_and_takes_fewer_steps():
    p = random_loose(300, 2e-3, seed=5)
    crit = dict(unbalanced_force_tol=5e-3, kinetic_energy_tol=1e-4, stress_tol=5e-3)
    a = compress(p, (MAT,), 1e5, settings=CompressionSettings(**FIXED_STEP, **crit))  # fixed step
    b = compress(p, (MAT,), 1e5, settings=CompressionSettings(minimiser="fire", **crit))
    assert b.converged and b.unbalanced_force_ratio < 5e-3 and b.kinetic_energy_ratio < 1e-4
    np.testing.assert_allclose(b.wall_stress, 1e5, rtol=5e-3)
    np.testing.assert_allclose(np.diag(b.stress_tensor), 1e5, rtol=2e-2)
    assert b.n_steps < 0.6 * a.n_steps
    assert abs(b.solid_fraction - a.solid_fraction) < 0.01
    assert abs(b.coordination_number - a.coordination_number) < 0.4


@pytest.mark.parametrize("kw", [dict(minimiser="fira"), dict(fire_dt_max_factor=0.5),
                                dict(fire_dt_max_factor=float("nan"))])
def test_bad_minimiser_settings_are_rejected(kw):
    with pytest.raises(ValueError, match="minimiser|fire_dt_max_factor"):
        CompressionSettings(**kw)


def test_fire_for_the_settling_only_reaches_the_same_static_criteria():
    p = random_loose(300, 2e-3, seed=5)
    crit = dict(unbalanced_force_tol=5e-3, kinetic_energy_tol=1e-4, stress_tol=5e-3)
    a = compress(p, (MAT,), 1e5, settings=CompressionSettings(**FIXED_STEP, **crit))  # fixed step
    b = compress(p, (MAT,), 1e5, settings=CompressionSettings(minimiser="fire-settle", **crit))
    assert b.converged and b.unbalanced_force_ratio < 5e-3 and b.kinetic_energy_ratio < 1e-4
    np.testing.assert_allclose(b.wall_stress, 1e5, rtol=5e-3)
    assert b.n_steps < a.n_steps
    assert abs(b.solid_fraction - a.solid_fraction) < 0.01
