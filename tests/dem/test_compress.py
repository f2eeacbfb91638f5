"""Compression to a wall stress: exact lattice answers, Love-Weber stress, time step bound, reproducibility."""
import math

import numpy as np
import pytest

from dem import (CompressionSettings, compress, critical_time_step, detect_contacts, get_material, random_loose,
                 rayleigh_wave_speed, simple_cubic)
from dem.averages import love_weber_stress
from dem.compress import FIXED_STEP

MAT = get_material("zhang2011")
TIGHT = dict(unbalanced_force_tol=1e-7, kinetic_energy_tol=1e-12, stress_tol=1e-7, max_steps=200_000)


@pytest.fixture(scope="module")
def sc_state():
    p = simple_cubic((3, 3, 3), 1e-3)
    return compress(p, (MAT,), 2e5, effects=frozenset(), settings=CompressionSettings(**TIGHT))


@pytest.fixture(scope="module")
def sc_fixed_step():
    """The same with the fixed Rayleigh-based step (max_time_step_factor = 1, the protocol before issue 12)."""
    p = simple_cubic((3, 3, 3), 1e-3)
    return compress(p, (MAT,), 2e5, effects=frozenset(),
                    settings=CompressionSettings(**FIXED_STEP, **TIGHT))


def test_simple_cubic_carries_sigma_d2_per_contact(sc_state):
    r = sc_state
    sigma, n = 2e5, 3
    assert r.converged and r.contacts.n_contacts == 54 and r.contacts.n_wall_contacts == 54
    L = r.packing.lengths
    # per column of spheres: the wall force sigma * A / n^2 = sigma * d^2 with d the current lattice spacing
    for axis in range(3):
        f_exact = sigma * np.prod(np.delete(L, axis)) / n ** 2
        along = np.abs(r.contacts.branch[:, axis]) > 1e-4
        np.testing.assert_allclose(r.contacts.normal_force[along], f_exact, rtol=1e-6)
        wall = r.contacts.wall_id // 2 == axis
        np.testing.assert_allclose(r.contacts.wall_normal_force[wall], f_exact, rtol=1e-6)
    np.testing.assert_allclose(r.contacts.normal_force, sigma * (2e-3) ** 2, rtol=2e-3)  # d = 2 r, overlap ~ 1e-4 d
    # Hertz overlap of that force
    e_star = MAT.youngs_modulus / (2 * (1 - MAT.poisson_ratio ** 2))
    delta = (3 * sigma * 4e-6 / (4 * e_star * math.sqrt(0.5e-3))) ** (2 / 3)
    np.testing.assert_allclose(r.contacts.overlap, delta, rtol=2e-3)


def test_love_weber_stress_of_static_lattice_equals_wall_stress(sc_state):
    r = sc_state
    np.testing.assert_allclose(r.stress_tensor, 2e5 * np.eye(3), rtol=0, atol=2e5 * 1e-3)
    np.testing.assert_allclose(love_weber_stress(r.packing, r.contacts), 2e5 * np.eye(3), atol=2e5 * 1e-3)
    np.testing.assert_allclose(r.wall_stress, 2e5, rtol=1e-6)
    assert r.coordination_number == pytest.approx(6.0) and r.n_rattlers == 0
    np.testing.assert_allclose(r.fabric_tensor, np.eye(3) / 3, atol=1e-9)
    s = r.summary()
    assert s["n_particles"] == 27 and s["converged"] and set(s["timings"]) >= {"setup", "time_integration"}
    # the frozen packing gives the same forces through detect_contacts
    net = detect_contacts(r.packing, (MAT,))
    assert net.n_contacts == 54
    np.testing.assert_allclose(np.sort(net.normal_force), np.sort(r.contacts.normal_force), rtol=1e-5)


def test_anisotropic_stress_on_a_lattice_with_a_servo_periodic_axis():
    """Walls on x and z, the periodic length along y servo-controlled to its own target."""
    p = simple_cubic((3, 3, 3), 1e-3, periodic=(False, True, False))
    r = compress(p, (MAT,), (1e5, 5e4, 3e5), effects=frozenset(), settings=CompressionSettings(**TIGHT))
    assert r.converged and r.control == ("walls", "cell", "walls")
    assert r.target_stress[1] == 5e4 and np.isnan(r.wall_stress[1])
    np.testing.assert_allclose(np.diag(r.stress_tensor), (1e5, 5e4, 3e5), rtol=1e-6)
    np.testing.assert_allclose(r.wall_stress[[0, 2]], (1e5, 3e5), rtol=1e-6)
    L = r.packing.lengths
    assert L[1] < 6e-3
    # SC: the force on a column along y is sigma_yy times its cross-section (L_x / 3) (L_z / 3)
    along = np.abs(r.contacts.branch[:, 1]) > 1e-4
    np.testing.assert_allclose(r.contacts.normal_force[along], 5e4 * L[0] * L[2] / 9, rtol=1e-6)


def test_chain_under_axial_stress_carries_sigma_area_per_contact():
    from dem import chain

    p = chain(11, 1e-3)
    r = compress(p, (MAT,), (1e5, 0.0, 0.0), effects=frozenset(), settings=CompressionSettings(**TIGHT))
    assert r.converged and r.contacts.n_contacts == 10
    f = 1e5 * 3e-3 * 3e-3  # lateral walls fixed at +-1.5 r
    np.testing.assert_allclose(r.contacts.normal_force, f, rtol=1e-6)
    np.testing.assert_allclose(r.contacts.wall_normal_force, f, rtol=1e-6)
    assert r.packing.lengths[1] == pytest.approx(3e-3)


def test_time_step_is_b_rmin_over_rayleigh_speed_and_bound_is_enforced():
    lam = (0.1631 * MAT.poisson_ratio + 0.8766) * math.sqrt(MAT.shear_modulus / MAT.density)
    assert rayleigh_wave_speed(MAT) == pytest.approx(lam, rel=1e-14)
    assert critical_time_step(np.array([2e-3, 1e-3]), (MAT,)) == pytest.approx(1e-3 / lam, rel=1e-14)
    p = simple_cubic((1, 1, 2), 1e-3)
    with pytest.raises(ValueError, match=r"stability bound r_min/lambda_R = 3\.\d+e-07 s"):
        compress(p, (MAT,), 1e5, settings=CompressionSettings(time_step=1e-6))
    with pytest.raises(ValueError, match="time_step_factor"):
        CompressionSettings(time_step_factor=1.5)


def test_settings_from_mapping_rejects_typos():
    s = CompressionSettings.from_mapping({"contact_model": "linear", "gravity": [0, 0, -1]})
    assert s.contact_model == "linear" and s.gravity == (0.0, 0.0, -1.0)
    with pytest.raises(ValueError, match="did you mean 'max_steps'"):
        CompressionSettings.from_mapping({"max_step": 10})
    with pytest.raises(ValueError, match="contact_model"):
        CompressionSettings(contact_model="hertzian")


@pytest.mark.parametrize("stress, word", [(-1.0, "> 0 Pa"), (float("nan"), "> 0 Pa"), ((1, 2), "three numbers"),
                                          ((0, 0, 0), "> 0 Pa"), ((1e5, -1, 0), "> 0 Pa")])
def test_bad_stress_is_rejected(stress, word):
    with pytest.raises(ValueError, match=word):
        compress(simple_cubic((1, 1, 1), 1e-3), (MAT,), stress)


def test_unknown_material_id_is_rejected():
    p = simple_cubic((2, 1, 1), 1e-3)
    p = type(p)(p.positions, p.radii, p.box_lo, p.box_hi, p.periodic, [0, 1])
    with pytest.raises(ValueError, match="material id 1"):
        compress(p, (MAT,), 1e5)


def test_random_compression_is_reproducible():
    p = random_loose(120, 2e-3, seed=5)
    st = CompressionSettings(max_steps=1500)
    a = compress(p, (MAT,), 1e5, effects=frozenset(), settings=st)
    b = compress(p, (MAT,), 1e5, effects=frozenset(), settings=st)
    assert a.n_steps == b.n_steps == 1500 and not a.converged
    assert np.array_equal(a.packing.positions, b.packing.positions)
    assert np.array_equal(a.contacts.normal_force, b.contacts.normal_force)
    assert a.contacts.n_contacts > 0


def test_random_frictional_compression_reaches_static_state():
    p = random_loose(300, 2e-3, seed=5)
    a = compress(p, (MAT,), 1e5, settings=CompressionSettings(unbalanced_force_tol=5e-3, kinetic_energy_tol=1e-4,
                                                                 stress_tol=5e-3))
    assert a.converged and a.unbalanced_force_ratio < 5e-3 and a.kinetic_energy_ratio < 1e-4
    assert 0.50 < a.solid_fraction < 0.66  # 300 spheres: the wall layers lower it
    np.testing.assert_allclose(a.wall_stress, 1e5, rtol=5e-3)
    # frictionless walls: Love-Weber stress equals the wall stress at equilibrium
    np.testing.assert_allclose(np.diag(a.stress_tensor), 1e5, rtol=2e-2)
    assert 3.5 < a.coordination_number < 6.5


def test_settling_phase_damping_takes_effect_only_after_the_switch_and_keeps_the_static_criteria():
    """Damping by phase: with the settling damping equal to the global one the run is bit-identical to the
    default; with a lower one it differs, and ends static under the same criteria at the target stress."""
    p = random_loose(150, 2e-3, seed=3)
    crit = dict(unbalanced_force_tol=5e-3, kinetic_energy_tol=1e-3, stress_tol=2e-3)
    base = compress(p, (MAT,), 1e5, settings=CompressionSettings(**crit))
    same = compress(p, (MAT,), 1e5, settings=CompressionSettings(settle_local_damping=0.3, **crit))
    assert same.n_steps == base.n_steps and np.array_equal(same.packing.positions, base.packing.positions)
    low = compress(p, (MAT,), 1e5, settings=CompressionSettings(settle_local_damping=0.1, **crit))
    assert low.converged and low.unbalanced_force_ratio < 5e-3 and low.kinetic_energy_ratio < 1e-3
    np.testing.assert_allclose(low.wall_stress, 1e5, rtol=2e-3)
    assert not np.array_equal(low.packing.positions, base.packing.positions)


@pytest.mark.parametrize("kw", [dict(settle_local_damping=1.0), dict(settle_local_damping=-0.1),
                                dict(settle_stress_error=0.0), dict(settle_stress_error=1.0),
                                dict(minimiser="fire_settle")])
def test_bad_settling_settings_are_rejected(kw):
    with pytest.raises(ValueError, match="settle_local_damping|settle_stress_error|minimiser"):
        CompressionSettings(**kw)


def _contact_limit(r, factor):
    """factor min_p sqrt(m_p / sum_c k_c) from the Hertz tangent stiffness k = 2 E* sqrt(R* delta) (N/m)."""
    from dem.contact import pair_tables

    ptab, wtab = pair_tables((MAT,))
    rad = r.packing.radii
    net = r.contacts
    k = np.zeros(r.packing.n)
    re = rad[net.i] * rad[net.j] / (rad[net.i] + rad[net.j])
    kc = 2 * ptab[0, 0, 0] * np.sqrt(re * net.overlap)
    np.add.at(k, net.i, kc)
    np.add.at(k, net.j, kc)
    np.add.at(k, net.wall_particle, 2 * wtab[0, 0] * np.sqrt(rad[net.wall_particle] * net.wall_overlap))
    mass = 4 / 3 * math.pi * rad ** 3 * MAT.density
    return factor * math.sqrt(np.min(mass / k))


@pytest.mark.parametrize("stress", [2e5, 2e8])
def test_adaptive_time_step_follows_the_contact_stiffness_and_keeps_the_exact_static_state(stress, sc_fixed_step):
    """max_time_step_factor: the step is min(factor dt_R, contact limit), never below dt_R; the static state is
    the same fixed point (Hertz forces of the lattice)."""
    assert CompressionSettings().max_time_step_factor == 2.0  # the default since the replicate test (docs/dem.md)
    p = simple_cubic((3, 3, 3), 1e-3)
    # (the settling cap off: one cap and one contact fraction throughout)
    s = CompressionSettings(max_time_step_factor=3.0, settle_max_time_step_factor=None,
                            settle_contact_time_step_factor=None, **TIGHT)
    r = compress(p, (MAT,), stress, effects=frozenset(), settings=s)
    assert r.converged
    dt_r = 0.7 * critical_time_step(p.radii, (MAT,))
    expected = max(dt_r, min(3.0 * dt_r, _contact_limit(r, s.contact_time_step_factor)))
    assert r.time_step == pytest.approx(expected, rel=1e-3)
    L = r.packing.lengths
    np.testing.assert_allclose(r.contacts.normal_force, stress * L[0] * L[1] / 9, rtol=1e-5)
    if stress == 2e5:
        assert r.n_steps < sc_fixed_step.n_steps and r.time_step > 1.2 * dt_r
        assert sc_fixed_step.time_step == pytest.approx(dt_r, rel=1e-12)
        np.testing.assert_allclose(r.contacts.overlap, sc_fixed_step.contacts.overlap, rtol=1e-5)
    else:  # stiff contacts: the contact limit binds
        assert r.time_step < 3.0 * dt_r * 0.99


@pytest.mark.parametrize("kw, word", [(dict(max_time_step_factor=0.5), "max_time_step_factor"),
                                      (dict(contact_time_step_factor=1.5), "contact_time_step_factor"),
                                      (dict(contact_time_step_factor=0.0), "contact_time_step_factor")])
def test_bad_time_step_settings_are_rejected(kw, word):
    with pytest.raises(ValueError, match=word):
        CompressionSettings(**kw)


def test_a_toml_table_sets_an_optional_field_to_none_with_the_string_none():
    """TOML has no null: from_mapping turns "none" into None for the fields that may be None (round 10's protocol in a
    scene: dem.compress.ROUND10), and leaves the string alone where it is a value (minimiser = "none")."""
    from dem.compress import ROUND10

    s = CompressionSettings.from_mapping({"mass_scaling_radius_factor": "none", "contact_limit_stiffness": "None",
                                          "spin_time_step_limit": "none", "minimiser": "none"})
    assert s == CompressionSettings(**ROUND10, spin_time_step_limit=None)
    assert s.minimiser == "none"
    with pytest.raises(ValueError, match="max_time_step_factor"):
        CompressionSettings.from_mapping({"max_time_step_factor": "none"})  # not optional: the usual error
