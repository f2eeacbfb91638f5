"""Profiles, heat solve, windows and alpha_w of dem.profiles against exact lattice answers."""
import math

import numpy as np
import pytest

import dem
import dem.profiles
import dem.thermal.testing
from dem.profiles import (bed_profiles, in_situ_windows, packing_heat, sphere_slab_volumes, wall_coefficient,
                          window_average, window_etc)
from dem.thermal.testing import lattice_etc, lattice_network

R = 1e-3
A = 2 * R


@pytest.fixture(scope="module")
def zhang():
    return dem.get_material("zhang2011")


def test_sphere_slab_volumes_add_up_and_match_a_cap():
    c = np.array([0.0, 0.3, -0.2])
    r = np.array([1.0, 0.5, 0.7])
    edges = np.array([-5.0, -0.1, 0.0, 0.4, 5.0])
    v = sphere_slab_volumes(c, r, edges)
    np.testing.assert_allclose(v.sum(axis=1), 4 / 3 * math.pi * r ** 3, rtol=1e-12)
    # the unit sphere between z = -0.1 and 0: a cap difference, by hand
    cap = lambda h: math.pi * h * h * (3 - h) / 3  # noqa: E731
    assert math.isclose(v[0, 1], cap(1.0) - cap(0.9), rel_tol=1e-12)


@pytest.mark.parametrize("offset", [0.0, 0.3])
def test_simple_cubic_solid_fraction_is_pi_over_6_in_any_slab_one_period_thick(offset):
    pk = dem.simple_cubic((4, 4, 6), R)
    lo = pk.box_lo[2] + offset * A
    prof = bed_profiles(pk, lattice_network(pk, 1.0), bins=4, lo=lo, hi=lo + 4 * A)
    np.testing.assert_allclose(prof["solid_fraction"].mean, math.pi / 6, rtol=1e-9)
    if offset == 0.0:  # sub-columns hold whole spheres only when the slabs hold whole layers
        np.testing.assert_allclose(prof["solid_fraction"].std, 0.0, atol=1e-12)


def test_simple_cubic_coordination_and_stress_are_the_closed_form():
    """SC lattice between walls with forces (Fx, Fy, Fz) by axis: every sphere has 6 contacts (walls replace
    missing neighbours), sigma_zz = Fz/d^2, (sigma_xx + sigma_yy)/2 = (Fx + Fy)/(2 d^2) in every slab."""
    pk = dem.simple_cubic((4, 4, 6), R)
    f = np.array([0.3, 0.5, 2.0])
    prof = bed_profiles(pk, lattice_network(pk, f), bins=6, groups=4)
    np.testing.assert_array_equal(prof["coordination"].mean, 6.0)
    np.testing.assert_array_equal(prof["coordination"].count, 16)
    np.testing.assert_allclose(prof["sigma_v"].mean, f[2] / A ** 2, rtol=1e-12)
    np.testing.assert_allclose(prof["sigma_h"].mean, 0.5 * (f[0] + f[1]) / A ** 2, rtol=1e-12)
    np.testing.assert_allclose(prof["sigma_v"].std, 0.0, atol=1e-9 * f[2] / A ** 2)
    # along x the lateral mean is (Fy + Fz)/2
    px = bed_profiles(pk, lattice_network(pk, f), axis=0, bins=4, groups=1)
    np.testing.assert_allclose(px["sigma_v"].mean, f[0] / A ** 2, rtol=1e-12)
    np.testing.assert_allclose(px["sigma_h"].mean, 0.5 * (f[1] + f[2]) / A ** 2, rtol=1e-12)
    assert np.all(np.isnan(px["sigma_v"].std))  # one group: no spread


def test_full_forces_give_the_love_weber_stress_of_the_whole_box():
    """With full force vectors, the bins together carry the box's Love-Weber stress."""
    pk, net = dem.thermal.testing.random_network(400, seed=3)
    rng = np.random.default_rng(0)
    f = rng.normal(size=(net.n_contacts, 3))
    fw = rng.normal(size=(net.n_wall_contacts, 3))
    prof = bed_profiles(pk, net, bins=7, forces=f, wall_forces=fw)
    sig = dem.love_weber_stress(pk, net, forces=f, wall_forces=fw)
    assert math.isclose(prof["sigma_v"].mean.mean(), sig[2, 2], rel_tol=1e-9)
    assert math.isclose(prof["sigma_h"].mean.mean(), 0.5 * (sig[0, 0] + sig[1, 1]), rel_tol=1e-9)


def test_temperature_of_a_linear_field_is_recovered_and_nan_is_skipped():
    pk = dem.simple_cubic((4, 4, 6), R)
    t = 300.0 + 5e3 * pk.positions[:, 2]
    t[0] = np.nan
    prof = bed_profiles(pk, lattice_network(pk, 1.0), bins=6, temperatures=t)["T"]
    np.testing.assert_allclose(prof.mean, 300.0 + 5e3 * prof.centres, rtol=1e-12)
    assert prof.count[0] == 15 and prof.count[1] == 16


def test_bad_arguments_are_one_line_value_errors():
    pk = dem.simple_cubic((2, 2, 2), R)
    net = lattice_network(pk, 1.0)
    for kw, msg in (({"axis": 3}, "axis"), ({"bins": 0}, "bins"), ({"groups": 0}, "groups"),
                    ({"lo": 1.0, "hi": 0.0}, "hi > lo"), ({"temperatures": np.zeros(3)}, "temperatures")):
        with pytest.raises(ValueError, match=msg):
            bed_profiles(pk, net, **kw)


def test_window_etc_of_a_simple_cubic_window_is_the_lattice_closed_form(zhang):
    pk = dem.simple_cubic((10, 10, 10), R)
    F = 2.0
    net = lattice_network(pk, F)
    lo = pk.box_lo + A   # a window of 8^3 spheres whose faces are contact points
    res = window_etc(pk, net, zhang, lo, lo + 8 * A,
                     settings=dem.thermal.ThermalSettings(bc="border", border_thickness=A))
    k = lattice_etc("sc", R, F / A ** 2 * np.eye(3), zhang)
    np.testing.assert_allclose(res.tensor, k, rtol=1e-9, atol=1e-9 * k.max())
    assert res.n_particles == 512 and res.n_inner == 216 and res.bc == "border"


def test_wall_coefficient_of_a_simple_cubic_bed_is_the_series_circuit(zhang):
    """Every row along x is wall | h_w | sphere | h | ... | sphere | h_w | wall: a line through the interior
    temperatures T_k extrapolates to T_1 + q/(2h) at the wall plane (r before the first centre), so the
    jump is q (1/h_w - 1/(2h)) and alpha_w = 1 / (d^2 (1/h_w - 1/(2h))); the bulk conductivity is h/d."""
    pk = dem.simple_cubic((10, 3, 3), R)
    net = lattice_network(pk, np.array([3.0, 1.0, 1.0]))
    heat = packing_heat(pk, net, zhang, axis=0, hot_temperature=310.0, cold_temperature=290.0)
    cond = heat.etc.conductances
    xc = np.abs(net.branch[:, 0]) > 0.5 * A
    h = cond.h[xc]
    hw = cond.wall_h[net.wall_id < 2]
    assert np.ptp(h) <= 1e-12 * h[0] and np.ptp(hw) <= 1e-12 * hw[0]
    h, hw = h[0], hw[0]
    alpha = 1.0 / (A ** 2 * (1.0 / hw - 0.5 / h))
    q_row = 20.0 / (2.0 / hw + 9.0 / h)
    assert math.isclose(heat.heat_flow_W["hot"], 9 * q_row, rel_tol=1e-9)
    assert math.isclose(heat.heat_flow_W["cold"], 9 * q_row, rel_tol=1e-9)
    for side, sign in (("hot", 1.0), ("cold", -1.0)):
        wc = wall_coefficient(pk, heat, side=side, bins=10, margin=2.0)
        assert math.isclose(wc.alpha_w, alpha, rel_tol=1e-9)
        assert math.isclose(wc.bulk_k, h / A, rel_tol=1e-9)
        assert math.isclose(wc.wall_jump, sign * q_row * (1 / hw - 0.5 / h), rel_tol=1e-9)
        assert wc.residual < 1e-9 and wc.n_bins == 6
    with pytest.raises(ValueError, match="bins"):
        wall_coefficient(pk, heat, bins=10, margin=4.9)
    with pytest.raises(ValueError, match="side"):
        wall_coefficient(pk, heat, side="left")


def test_heat_needs_hot_above_cold(zhang):
    pk = dem.simple_cubic((3, 3, 3), R)
    with pytest.raises(ValueError, match="hot_temperature must be above"):
        packing_heat(pk, lattice_network(pk, 1.0), zhang, hot_temperature=290.0, cold_temperature=300.0)


def test_segment_fractions_by_hand():
    lo, hi = np.zeros(3), np.ones(3)
    start = np.array([[0.5, 0.5, 0.5], [-1.0, 0.5, 0.5], [0.5, 0.5, 2.0], [-0.5, -0.5, 0.5], [0.2, 0.2, 0.2]])
    branch = np.array([[1.0, 0.0, 0.0], [4.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 2.0, 0.0], [0.5, 0.5, 0.5]])
    # half out through x = 1; the middle quarter of a long one; parallel outside; the corner diagonal's middle
    # half; wholly inside
    np.testing.assert_allclose(dem.profiles.segment_fractions(start, branch, lo, hi),
                               [0.5, 0.25, 0.0, 0.5, 1.0], rtol=0, atol=1e-15)


@pytest.mark.parametrize("lattice, cells, stress", [("sc", 10, 1.0e4), ("fcc", 7, 3.0e4)])
def test_in_situ_windows_of_a_lattice_are_the_closed_form(zhang, lattice, cells, stress):
    """The whole walled lattice solved with an affine border is exactly linear inside, so every window whose
    side is a whole number of cubic cells (any offset: any translate of it holds the same number of sites, so
    the cut branch segments add up to one per site and family) gives the periodic lattice's tensor."""
    per = dem.LATTICES[lattice]((cells,) * 3, R, periodic=(True,) * 3)
    a = dem.thermal.testing.lattice_constant(lattice, R)
    pnet = dem.thermal.testing.lattice_stress_network(per, lattice, stress * np.eye(3))
    # the same lattice as a finite bed: the contacts across the seams left out (they are the border's anyway)
    inner = np.all(np.isclose(per.positions[pnet.j] - per.positions[pnet.i], pnet.branch, rtol=0, atol=1e-12),
                   axis=1)
    pk = dem.Packing(per.positions, per.radii, per.box_lo, per.box_hi)
    net = dem.ContactNetwork(pnet.i[inner], pnet.j[inner], pnet.branch[inner], pnet.normal_force[inner],
                             pnet.overlap[inner], *(np.zeros(0, np.int64),) * 2, np.zeros((0, 3)), np.zeros(0),
                             np.zeros(0))
    k = lattice_etc(lattice, R, stress * np.eye(3), zhang)
    lo0 = pk.box_lo + 1.5 * a
    wins = [(lo0 + off * a, lo0 + off * a + side * a) for off, side in ((0.137, 3), (0.61, 4), (np.array([0.2, 0.7, 1.1]), 2))]
    res, etc = in_situ_windows(pk, net, zhang, wins, border_thickness=a)
    assert etc.bc == "border"
    for w in res:
        np.testing.assert_allclose(w.tensor, k, rtol=1e-9, atol=1e-9 * k.max())
        assert w.asymmetry < 1e-9 and w.n_particles > 0
    assert res[1].n_particles == {"sc": 64, "fcc": 256}[lattice]


def test_window_average_over_a_whole_periodic_cell_is_compute_etc_periodic(zhang):
    """A window that is the whole periodic cell counts every edge once (f = 1 over the segment's images), so its
    flux is compute_etc's (1/V) sum q l exactly, and -[q][G]^-1 with the imposed gradient G is the periodic
    tensor. The least-squares gradient of the cell's temperatures is not G: the periodic fluctuation u has a
    slope over a finite set of centres (measured here), which is why in_situ_windows fits the gradient (a window
    of a bed has no imposed one) and the periodic mode does not."""
    pk, net = dem.thermal.testing.random_network(600, periodic=True, seed=4)
    etc = dem.thermal.compute_etc(pk, net, zhang, dem.thermal.ThermalSettings(bc="periodic", directions="xyz"))
    qs, gs, G = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3))
    for a, key in enumerate("xyz"):
        d = etc.directions[key]
        q, g, n = window_average(pk.positions, d.temperatures, net.i, net.branch, d.contact_heat_flow, pk.box_lo,
                                 pk.box_hi, lengths=pk.lengths, periodic=pk.periodic)
        np.testing.assert_allclose(q, d.flux_contact, rtol=1e-9, atol=1e-9 * np.abs(d.flux_contact).max())
        assert n == pk.n - etc.n_floating
        qs[:, a], gs[:, a], G[:, a] = q, g, d.imposed_gradient
    np.testing.assert_allclose(-qs @ np.linalg.inv(G), etc.tensor, rtol=1e-9, atol=1e-9 * np.abs(etc.tensor).max())
    # the fitted gradient differs from G by the fluctuation's slope: 0.2-7 % on these 600 random spheres
    rel = np.abs(np.diag(gs) / np.diag(G) - 1.0)
    assert 1e-4 < rel.max() < 0.2


def test_in_situ_windows_reject_an_empty_window(zhang):
    pk = dem.simple_cubic((6, 6, 6), R)
    with pytest.raises(ValueError, match="hi > lo"):
        in_situ_windows(pk, lattice_network(pk, 1.0), zhang, [(pk.box_lo + 3 * A, pk.box_lo + 2 * A)],
                        border_thickness=A)
