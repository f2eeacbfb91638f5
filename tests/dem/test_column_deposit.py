"""Deposited RVEs (dem.deposit): a column periodic in x and y settled under gravity, its slab's state and ETC."""
import numpy as np
import pytest

import dem
from dem.column import ColumnSpec, settle_column
from dem.deposit import (DepositSpec, deposit_ladder, slab_bounds, slab_etc, slab_state, tile_xy, weight_stress)
from dem.thermal.testing import lattice_constant, lattice_etc, lattice_stress_network

D = 6e-3
R = 0.5 * D
SOFT = dem.get_material("zhang2011").replace(youngs_modulus=5e6)


def test_fingerprint_of_a_walled_column_is_unchanged():
    """periodic_sides is left out at its default: the cached beds keep their key (values from before it existed)."""
    assert ColumnSpec().fingerprint() == "24f457d009041ca3"
    assert ColumnSpec(n=150, width=0.03).fingerprint() == "2347860ae1fbd19c"
    assert ColumnSpec(periodic_sides=True).fingerprint() != ColumnSpec().fingerprint()
    with pytest.raises(ValueError, match="periodic_sides"):
        ColumnSpec(periodic_sides=1)


@pytest.fixture(scope="module")
def rungs():
    """A 200-sphere deposit, 5 d wide, a 2 d slab: the settled state, then a lid to 300 Pa and 1500 Pa."""
    out = []
    deposit_ladder(DepositSpec(n=200, width=5.0, slab=2.0, seed=4), SOFT, [100.0, 300.0, 1500.0],
                   on_rung=lambda k, r: out.append(r))
    return out


def test_periodic_sides_settle_with_a_lid_floor_carries_weight_plus_lid():
    """No side walls: the floor carries the weight plus the lid's force, the lid its servo stress."""
    bed = settle_column(ColumnSpec(n=150, width=5 * D, surcharge=500.0, settle_modulus=None, periodic_sides=True,
                                   seed=2), SOFT)
    pk, net = bed.packing, bed.contacts
    assert pk.periodic.tolist() == [True, True, False] and bed.result.converged
    assert set(np.unique(net.wall_id).tolist()) <= {4, 5}  # floor and lid only
    area = pk.lengths[0] * pk.lengths[1]
    f = np.zeros(6)
    np.add.at(f, net.wall_id, net.wall_normal_force)
    weight = bed.weight_of(SOFT)
    assert f[5] / area == pytest.approx(500.0, rel=2e-3)
    assert f[4] == pytest.approx(weight + f[5], rel=2e-3)


def test_slab_stress_is_the_lid_plus_the_weight_above(rungs):
    """The exact force balance of a periodic-sides cell: the slab's mean sigma_zz with the full contact forces is
    the lid's stress plus the weight above each height averaged over the slab (to the static tolerance); with the
    normal forces only (compare's windows) it is within a few %."""
    assert [r.lid_stress > 0 for r in rungs] == [False, True, True]
    for r in rungs:
        assert r.converged
        assert r.slab_full.sigma_v == pytest.approx(r.weight_stress, rel=5e-3)
        assert r.slab.sigma_v == pytest.approx(r.weight_stress, rel=0.08)
        # the weight term alone is the free surface's (1 weight per area per mean layer above)
        assert r.weight_stress > r.lid_measured
    free = rungs[0]
    assert free.lid_measured == 0.0 and free.slab.mean_stress > 100.0  # its overburden exceeds the target
    for r in rungs[1:]:
        assert r.lid_measured == pytest.approx(r.lid_stress, rel=5e-3)
        assert r.slab.mean_stress == pytest.approx(r.target_stress, rel=0.05)  # the lid corrections meet it


def test_slab_of_a_deposit_has_every_sphere_in_contact(rungs):
    """Every sphere of a deposit carries its weight: no sphere of the slab is without a contact, z > 4."""
    for r in rungs:
        assert r.slab.n_floating == 0 and r.slab.coordination > 4.0 and 0.3 < r.slab.porosity < 0.5
        lo, hi = slab_bounds(r.packing, r.surface, DepositSpec(n=200, width=5.0, slab=2.0))
        assert (lo, hi) == (r.slab.lo, r.slab.hi)
        assert hi - lo == pytest.approx(2.0 * 2.0 * r.packing.radii.mean())


def test_slab_bounds_reject_a_short_deposit():
    pk = dem.simple_cubic((4, 4, 5), R, periodic=(True, True, False))
    with pytest.raises(ValueError, match="too short for a slab"):
        slab_bounds(pk, 5 * D, DepositSpec(slab=3.0))


def _sc_slab_lattice(cells_xy=4, cells_z=9, stress=2.0e3):
    per = dem.LATTICES["sc"]((cells_xy, cells_xy, cells_z), R, periodic=(True,) * 3)
    pnet = lattice_stress_network(per, "sc", stress * np.eye(3))
    # walls in z: the contacts across the z seam left out
    dz = per.positions[pnet.j, 2] - per.positions[pnet.i, 2]
    keep = np.isclose(dz, pnet.branch[:, 2], rtol=0, atol=1e-12)
    pk = dem.Packing(per.positions, per.radii, per.box_lo, per.box_hi, np.array([True, True, False]))
    z0, z3, zf = np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0)
    net = dem.ContactNetwork(pnet.i[keep], pnet.j[keep], pnet.branch[keep], pnet.normal_force[keep],
                             pnet.overlap[keep], z0, z0, z3, zf, zf)
    return pk, net


def test_tile_xy_copies_every_contact_inside_the_block():
    pk, net = _sc_slab_lattice()
    tp, tn, tile = tile_xy(pk, net, 3)
    assert tp.n == 9 * pk.n and not tp.periodic[0] and not tp.periodic[1]
    np.testing.assert_allclose(tp.positions[tn.j] - tp.positions[tn.i], tn.branch, rtol=0, atol=1e-12)
    count = np.bincount(np.concatenate([tn.i, tn.j]), minlength=tp.n)
    centre = tile == 4
    np.testing.assert_array_equal(tp.positions[centre], pk.positions)
    # every sphere of the central tile keeps its 4 in-plane contacts, and its z contacts (4 + 2 inside, 5 at z walls)
    zc = np.isclose(tp.positions[:, 2], pk.positions[:, 2].min()) | np.isclose(tp.positions[:, 2],
                                                                            pk.positions[:, 2].max())
    assert np.all(count[centre & ~zc] == 6) and np.all(count[centre & zc] == 5)
    with pytest.raises(ValueError, match="periodic in x and y"):
        tile_xy(dem.Packing(pk.positions, pk.radii, pk.box_lo, pk.box_hi), net)


def test_slab_of_a_periodic_sides_lattice_is_the_closed_form():
    """An SC lattice periodic in x-y with walls in z: the in-situ estimator on the tiled cell is exactly linear,
    so the slab (whole cross-section, a whole number of cells thick, any offset) gives lattice_etc, and its
    cut-weighted stress, porosity and coordination are the lattice's."""
    stress = 2.0e3
    pk, net = _sc_slab_lattice(stress=stress)
    a = lattice_constant("sc", R)
    k = lattice_etc("sc", R, stress * np.eye(3), SOFT)
    for off, cells in ((2.137, 3), (3.6, 2)):
        lo = float(pk.box_lo[2] + off * a)
        hi = lo + cells * a
        w, etc = slab_etc(pk, net, SOFT, lo, hi)
        assert etc.bc == "border"
        np.testing.assert_allclose(w.tensor, k, rtol=1e-9, atol=1e-9 * k.max())
        assert w.n_particles == 16 * cells
        s = slab_state(pk, net, lo, hi)
        np.testing.assert_allclose(s.stress, stress * np.eye(3), rtol=1e-9, atol=1e-9 * stress)
        assert s.porosity == pytest.approx(1.0 - np.pi / 6.0, rel=1e-9)
        assert s.coordination == 6.0 and s.n_floating == 0 and s.n_spheres == 16 * cells


def test_weight_stress_of_a_lattice_counts_the_centres_above():
    pk = dem.simple_cubic((2, 2, 6), R, periodic=(True, True, False))
    m = SOFT.density * 4.0 / 3.0 * np.pi * R ** 3
    # layers at z = 0, a, .., 5 a; slab from 1.5 a to 2.5 a: the layers at 3 a .. 5 a wholly above, the one at 2 a
    # for half the slab; 4 spheres per layer, area 4 a^2
    got = weight_stress(pk, SOFT, 1.5 * D, 2.5 * D, gravity=9.81, lid_stress=10.0)
    assert got == pytest.approx(10.0 + 9.81 * m * 4 * 3.5 / (4 * D * D), rel=1e-12)


@pytest.mark.parametrize("kw, msg", [({"width": 2.0}, "width must be >= 3"), ({"slab": 0.0}, "slab must"),
                                     ({"n": 1}, "n must")])
def test_bad_deposit_specs(kw, msg):
    with pytest.raises(ValueError, match=msg):
        DepositSpec(**kw)
