"""Servo-controlled periodic cells: exact lattice forces, uniaxial and oedometric loading, a random RVE.

Closed forms (frictionless lattices under hydrostatic stress sigma, cubic cell edge a at the final state,
every contact carrying the same force F by symmetry). The Love-Weber stress of the cell is
sigma_ab = (1/V) sum_c F n_a l_b over the contacts of the cell, each counted once, with l = |l| n the
branch vector through the nearest image. With n_v particles per volume, z contacts per particle
(z/2 per particle counted once) and contact length l, an isotropic star of directions gives
sum_dirs n_x^2 = z/3, so

    sigma = n_v (z/2) F l / 3 = n_v z F l / 6.

* SC: n_v = 1/a^3, z = 6, l = a:                  sigma = F / a^2,             F = sigma a^2.
* BCC: n_v = 2/a^3, z = 8 along <111>, l = sqrt(3) a/2:
                                                  sigma = 4 F / (sqrt(3) a^2), F = sqrt(3) a^2 sigma / 4.
* FCC: n_v = 4/a^3, z = 12 along <110>, l = a/sqrt(2):
                                                  sigma = 4 sqrt(2) F / a^2,   F = a^2 sigma / (4 sqrt(2)).

(For BCC the 8 directions (+-1, +-1, +-1)/sqrt(3) have n_x^2 = 1/3 each; for FCC 8 of the 12 directions
(+-1, +-1, 0)/sqrt(2) and permutations have n_x^2 = 1/2: sum 4 = z/3. Off-diagonal sums vanish.)
The overlap is delta = 2 r - l (l from the cell length), and Hertz gives F = (4/3) E* sqrt(r/2) delta^(3/2).
"""
import math

import numpy as np
import pytest

import dem
from dem import CompressionSettings, compress, get_material, random_loose

MAT = get_material("zhang2011")
R = 1e-3
TIGHT = dict(unbalanced_force_tol=1e-7, kinetic_energy_tol=1e-12, stress_tol=1e-7, max_steps=200_000)
E_STAR = MAT.youngs_modulus / (2 * (1 - MAT.poisson_ratio ** 2))

# lattice -> (cells per axis, contact length / a, F / (sigma a^2), contacts per particle counted once)
LATTICE = {"sc": (3, 1.0, 1.0, 3), "bcc": (2, math.sqrt(3) / 2, math.sqrt(3) / 4, 4),
           "fcc": (2, 1 / math.sqrt(2), 1 / (4 * math.sqrt(2)), 6)}


@pytest.mark.parametrize("sigma", [1e5, 1e6])
@pytest.mark.parametrize("lattice", ["sc", "bcc", "fcc"])
def test_periodic_lattice_under_hydrostatic_stress_carries_the_closed_form_force(lattice, sigma):
    cells, l_over_a, f_over, z_half = LATTICE[lattice]
    p = dem.LATTICES[lattice]((cells,) * 3, R, periodic=(True,) * 3)
    r = compress(p, (MAT,), sigma, effects=frozenset(), settings=CompressionSettings(**TIGHT))
    assert r.converged and r.control == ("cell",) * 3
    assert r.contacts.n_contacts == z_half * p.n and r.contacts.n_wall_contacts == 0
    np.testing.assert_array_equal(r.target_stress, sigma)
    # the Love-Weber stress of the cell is the target, and isotropic
    np.testing.assert_allclose(np.diag(r.stress_tensor), sigma, rtol=TIGHT["stress_tol"])
    off = r.stress_tensor - np.diag(np.diag(r.stress_tensor))
    assert np.abs(off).max() < 1e-9 * sigma
    L = r.packing.lengths
    np.testing.assert_allclose(L, L[0], rtol=1e-12)
    assert L[0] < p.lengths[0]  # compressed
    a = L[0] / cells
    f = r.contacts.normal_force
    assert np.ptp(f) / f.mean() < 1e-6  # uniform
    np.testing.assert_allclose(f, f_over * sigma * a * a, rtol=1e-6)
    # the geometry of the cell gives the overlap, and Hertz the same force
    delta = 2 * R - l_over_a * a
    np.testing.assert_allclose(r.contacts.overlap, delta, rtol=1e-6)
    np.testing.assert_allclose(f, 4 / 3 * E_STAR * math.sqrt(R / 2) * delta ** 1.5, rtol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(r.contacts.branch, axis=1), l_over_a * a, rtol=1e-12)


def test_uniaxial_periodic_sc_loads_only_the_x_contacts():
    s = 5e5
    p = dem.simple_cubic((3, 3, 3), R, periodic=(True,) * 3)
    r = compress(p, (MAT,), (s, 0.0, 0.0), effects=frozenset(), settings=CompressionSettings(**TIGHT))
    assert r.converged and r.control == ("cell", "fixed cell", "fixed cell")
    assert np.isnan(r.target_stress[1]) and np.isnan(r.target_stress[2]) and r.target_stress[0] == s
    L = r.packing.lengths
    np.testing.assert_array_equal(L[1:], p.lengths[1:])  # lateral lengths kept exactly
    assert L[0] < p.lengths[0]
    along_x = np.abs(r.contacts.branch[:, 0]) > R
    loaded = r.contacts.normal_force > 0
    assert along_x.sum() == 27 and np.all(loaded[along_x])
    f_exact = s * (L[1] / 3) * (L[2] / 3)
    np.testing.assert_allclose(r.contacts.normal_force[along_x], f_exact, rtol=1e-6)
    assert np.all(r.contacts.normal_force[~along_x] < 1e-9 * f_exact)
    assert r.stress_tensor[0, 0] == pytest.approx(s, rel=TIGHT["stress_tol"])
    assert abs(r.stress_tensor[1, 1]) < 1e-9 * s and abs(r.stress_tensor[2, 2]) < 1e-9 * s


def test_oedometric_sc_periodic_laterally_walls_on_z():
    s = 2e5
    p = dem.simple_cubic((3, 3, 3), R, periodic=(True, True, False))
    r = compress(p, (MAT,), (0.0, 0.0, s), effects=frozenset(), settings=CompressionSettings(**TIGHT))
    assert r.converged and r.control == ("fixed cell", "fixed cell", "walls")
    np.testing.assert_array_equal(r.packing.lengths[:2], p.lengths[:2])
    assert r.wall_stress[2] == pytest.approx(s, rel=1e-6)
    assert r.stress_tensor[2, 2] == pytest.approx(s, rel=1e-6)
    f_exact = s * 2e-3 * 2e-3  # the lateral period 6 mm over 3 columns
    along_z = np.abs(r.contacts.branch[:, 2]) > R
    np.testing.assert_allclose(r.contacts.normal_force[along_z], f_exact, rtol=1e-6)
    np.testing.assert_allclose(r.contacts.wall_normal_force, f_exact, rtol=1e-6)
    assert np.all(r.contacts.normal_force[~along_z] < 1e-9 * f_exact)


def test_chain_with_periodic_lateral_axes_keeps_its_period():
    """The granetc chain scene: periodic lateral axes of 2.5 d, stress (s, 0, 0) on the end walls."""
    s, d = 1e5, 2 * R
    c = dem.chain(11, R)
    lo, hi = c.box_lo.copy(), c.box_hi.copy()
    lo[1:], hi[1:] = -1.25 * d, 1.25 * d
    p = dem.Packing(c.positions, c.radii, lo, hi, (False, True, True))
    r = compress(p, (MAT,), (s, 0.0, 0.0), effects=frozenset(), settings=CompressionSettings(**TIGHT))
    assert r.converged and r.control == ("walls", "fixed cell", "fixed cell")
    np.testing.assert_array_equal(r.packing.lengths[1:], 2.5 * d)
    np.testing.assert_allclose(r.contacts.normal_force, s * (2.5 * d) ** 2, rtol=1e-6)
    assert r.contacts.n_contacts == 10 and r.contacts.n_wall_contacts == 2


def test_random_frictional_periodic_cell_reaches_a_static_state_at_the_target_stress():
    p = random_loose(500, 2e-3, seed=5, periodic=(True,) * 3)
    st = CompressionSettings(unbalanced_force_tol=5e-3, kinetic_energy_tol=1e-4, stress_tol=5e-3)
    r = compress(p, (MAT,), 1e5, settings=st)
    assert r.converged and r.unbalanced_force_ratio < 5e-3 and r.kinetic_energy_ratio < 1e-4
    assert r.contacts.n_wall_contacts == 0
    np.testing.assert_allclose(np.diag(r.stress_tensor), 1e5, rtol=5e-3)
    # no wall layers: denser than the 300-sphere walled box (0.50-0.66), near random close packing
    assert 0.56 < r.solid_fraction < 0.66
    assert 3.8 < r.coordination_number < 6.5
    # the cell angles are fixed: shear stress is not controlled, but stays small
    off = r.stress_tensor - np.diag(np.diag(r.stress_tensor))
    assert np.abs(off).max() < 0.1e5
    # lengths servo-controlled independently: near-isotropic
    L = r.packing.lengths
    assert np.ptp(L) / L.mean() < 0.05


@pytest.mark.slow
def test_random_frictional_oedometric_cell():
    p = random_loose(500, 2e-3, seed=5, periodic=(True, True, False))
    st = CompressionSettings(unbalanced_force_tol=5e-3, kinetic_energy_tol=1e-4, stress_tol=5e-3)
    r = compress(p, (MAT,), (0.0, 0.0, 1e5), settings=st)
    assert r.converged and r.control == ("fixed cell", "fixed cell", "walls")
    np.testing.assert_array_equal(r.packing.lengths[:2], p.lengths[:2])
    np.testing.assert_allclose(r.wall_stress[2], 1e5, rtol=5e-3)
    assert r.stress_tensor[2, 2] == pytest.approx(1e5, rel=2e-2)
    k0 = 0.5 * (r.stress_tensor[0, 0] + r.stress_tensor[1, 1]) / r.stress_tensor[2, 2]
    assert 0.3 < k0 < 0.95  # at rest, frictional: lateral stress below the vertical one


def _two_sphere_engine(target, friction):
    from dem.compress import _Engine, _mechanics_flags

    pos = np.array([[2e-3, 2e-3, 5e-3], [3.40e-3, 3.42e-3, 5e-3]])  # overlap 4e-5 m along a diagonal
    pk = dem.Packing(pos, np.full(2, R), np.zeros(3), np.full(3, 10e-3), (True,) * 3)
    mech, *_ = _mechanics_flags({"friction"} if friction else ())
    st = CompressionSettings(local_damping=0.0, wall_damping=0.0, parallel_min_particles=10 ** 9)
    return _Engine(pk, (MAT,), np.asarray(target, float), mech, st)


@pytest.mark.parametrize("friction", [False, True])
def test_affine_cell_motion_is_seen_by_the_contacts_as_a_relative_velocity(friction):
    """A cell compressing along x at edot with particles at rest (in the affine frame) loads a contact like a
    fixed cell with the particles moving at the affine relative velocity -edot (x_j - x_i): same normal
    dashpot force and, with friction, the same tangential spring."""
    a = _two_sphere_engine((1.0, 0.0, 0.0), friction)
    assert a.cell_mode.tolist() == [1, 0, 0]
    a.cell_mass[:] = 1e30  # the servo leaves the cell speed unchanged during the step
    u = -0.5  # dL_x/dt (m/s)
    a.cell_vel[0] = u
    b = _two_sphere_engine((0.0, 0.0, 0.0), friction)
    assert not b.cell_mode.any()
    i = int(np.flatnonzero(b.order == 0)[0])  # engine arrays are spatially sorted
    j = 1 - i
    d = b.pos[j] - b.pos[i]
    b.vel[i, 0] = -(u / b.length[0]) * d[0]  # v_i - v_j = -edot d_x
    for e in (a, b):
        assert e.run(1) == (1, False)
    c = _two_sphere_engine((0.0, 0.0, 0.0), friction)  # at rest: the elastic force alone
    c.run(1)
    assert a.pfn[0] > c.pfn[0] * (1 + 1e-3)  # the affine approach loads the dashpot
    np.testing.assert_allclose(a.pf, b.pf, rtol=1e-12, atol=0)
    if friction:
        assert np.abs(a.shear).max() > 0
        np.testing.assert_allclose(a.shear, b.shear, rtol=1e-12, atol=0)
    # after the (peculiar) Euler step x + v dt the positions follow the affine map x -> lo + x (1 + u dt / L)
    assert a.length[0] == pytest.approx(10e-3 + u * a.dt, rel=1e-15)
    x0 = _two_sphere_engine((1.0, 0.0, 0.0), friction).pos
    np.testing.assert_allclose(a.pos[:, 0], (x0[:, 0] + a.vel[:, 0] * a.dt) * (1 + u * a.dt / 10e-3), rtol=1e-14)
    np.testing.assert_allclose(a.pos[:, 1:], x0[:, 1:] + a.vel[:, 1:] * a.dt, rtol=1e-14)
