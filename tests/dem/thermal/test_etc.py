import math

import numpy as np
import pytest

import dem
from dem.thermal import ContactRoughness, ThermalSettings, best_fit_gradient, compute_etc
from dem.thermal.testing import lattice_network, random_network

from thermal_refs import bahrami_resistance, hertz_conductance

ROUGH = frozenset({"contact-conduction", "rough-contact"})


def test_chain_of_11_with_one_rough_contact_is_a_series_circuit(zhang):
    r, c1, eta = 1e-3, 2.3e9, 0.13e-6
    # the paper's strain of 1e-3 as a Hertz overlap delta = 2 r 1e-3 between spheres (r_e = r/2)
    e_e = zhang.youngs_modulus / (2 * (1 - zhang.poisson_ratio ** 2))
    force = 4 / 3 * e_e * math.sqrt(r / 2) * (2e-3 * r) ** 1.5  # ~3.1 N
    pk = dem.chain(11, r)
    net = lattice_network(pk, force)
    rough_c = (net.i == 5) & (net.j == 6)  # spheres 6 and 7 (1-based)
    rough = ContactRoughness.uniform(net, c1=c1, eta=eta, mask=rough_c, wall_mask=False)
    res = compute_etc(pk, net, zhang, ThermalSettings(delta_t=10.0, t0=278.0), effects=ROUGH, roughness=rough)
    # independent series circuit: wall | 10 sphere contacts (one rough) | wall
    h_w = hertz_conductance(force, r, zhang)
    h = hertz_conductance(force, r / 2, zhang)
    s = 0.152 * (eta / 1e-6) ** 0.4
    r_rough = 1 / h + bahrami_resistance(force, zhang.conductivity, c1, 0.0, eta, s)
    resist = [1 / h_w] + [1 / h] * 5 + [r_rough] + [1 / h] * 4
    q = 10.0 / (sum(resist) + 1 / h_w)
    expect = 283.0 - q * np.cumsum(resist)
    t = res.directions["x"].temperatures
    np.testing.assert_allclose(t - 273.0, expect - 273.0, rtol=1e-9)
    np.testing.assert_allclose(res.directions["x"].contact_heat_flow, q, rtol=1e-9)
    drops = -np.diff(t)
    assert drops[5] > 1.03 * drops[4] and math.isclose(drops[5] / drops[4], r_rough * h, rel_tol=1e-9)
    d = res.directions["x"]
    assert math.isclose(d.heat_in, d.heat_out, rel_tol=1e-9) and math.isclose(d.heat_in, q, rel_tol=1e-9)


def _sc(n, total_force=34.75, diameter=8e-3):
    """(2n)^3 spheres of diameter D/n in a cube of side 2D, per-contact force F/n^2."""
    pk = dem.simple_cubic((2 * n,) * 3, diameter / (2 * n))
    return pk, lattice_network(pk, total_force / n ** 2)


def test_simple_cubic_smooth_ke_independent_of_n_and_rough_follows_eq55(zhang):
    D, F = 8e-3, 34.75
    k_exp = hertz_conductance(F, D / 4, zhang) / D  # Eq. (51) with r_e = D/4
    eta = math.sqrt(2) * zhang.roughness
    s = math.sqrt(2) * 0.152 * (zhang.roughness / 1e-6) ** 0.4
    g0 = D / hertz_conductance(F, D / 4, zhang)  # Eq. (53)
    g1 = D * bahrami_resistance(F, zhang.conductivity, zhang.vickers_microhardness, 0.0, eta, s)
    for n in (1, 2, 4):
        pk, net = _sc(n)
        smooth = compute_etc(pk, net, zhang, ThermalSettings(directions="xyz"))
        for v in smooth.k_e.values():
            assert math.isclose(v, k_exp, rel_tol=1e-9)
        np.testing.assert_allclose(smooth.eigenvalues, k_exp, rtol=1e-9)
        assert smooth.asymmetry < 1e-9
        rough = compute_etc(pk, net, zhang, ThermalSettings(), effects=ROUGH)
        assert math.isclose(rough.k_e["x"], 1 / (g0 + n * g1), rel_tol=1e-6)


def test_simple_cubic_border_region_is_exact(zhang):
    pk, net = _sc(4)  # 8^3 spheres of 2 mm; shell of one diameter ends at contact points
    res = compute_etc(pk, net, zhang, ThermalSettings(bc="border", border_thickness=2e-3, directions="xyz"))
    k_exp = hertz_conductance(34.75 / 16, 0.5e-3, zhang) / 2e-3
    np.testing.assert_allclose(res.tensor, k_exp * np.eye(3), rtol=1e-9, atol=1e-9 * k_exp)
    assert res.n_inner == 6 ** 3
    d = res.directions["y"]
    np.testing.assert_allclose(d.gradient, d.imposed_gradient, rtol=1e-9, atol=1e-9)


def test_best_fit_gradient_of_exact_linear_field():
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, (50, 3))
    g = np.array([3.0, -2.0, 0.5])
    np.testing.assert_allclose(best_fit_gradient(x, 273 + x @ g), g, rtol=1e-12)
    line = np.zeros((5, 3))
    line[:, 0] = np.arange(5)
    np.testing.assert_allclose(best_fit_gradient(line, 2.0 * line[:, 0]), [2.0, 0, 0], atol=1e-12)


@pytest.fixture(scope="module")
def iso_packing():
    return random_network(4000, seed=0, periodic=True, force_shape=4.0, jitter=0.2, coordination=8.0)


@pytest.mark.parametrize("bc", ["walls", "border"])
def test_flux_forms_agree_at_steady_state(zhang, bc):
    pk, net = random_network(1500, seed=2, periodic=False, jitter=0.25, zero_force_fraction=0.1)
    res = compute_etc(pk, net, zhang, ThermalSettings(bc=bc, directions="xyz", border_thickness=4e-3), effects=ROUGH)
    for d in res.directions.values():
        np.testing.assert_allclose(d.flux_boundary, d.flux_contact, rtol=1e-9, atol=1e-9 * np.abs(d.flux_contact).max())
        assert math.isclose(d.heat_in, d.heat_out, rel_tol=1e-9)


def test_isotropic_random_packing_tensor_below_fabric(zhang, iso_packing):
    pk, net = iso_packing
    res = compute_etc(pk, net, zhang, ThermalSettings(bc="border", border_thickness=4e-3, directions="xyz"))
    ev = res.eigenvalues
    assert ev.max() / ev.min() < 1.10
    assert res.asymmetry < 0.05
    # fabric (affine) estimate is an upper bound: K_fab - K_sym positive definite
    assert np.linalg.eigvalsh(res.fabric - res.symmetric).min() > 0
    summ = res.summary()
    assert summ["n_particles"] == pk.n and len(summ["etc_eigenvalues"]) == 3


@pytest.mark.parametrize("bc", ["border", "walls"])
def test_explicit_and_steady_agree(zhang, bc):
    pk, net = random_network(600, seed=5, periodic=bc == "border", jitter=0.25)
    st = ThermalSettings(bc=bc, border_thickness=4e-3, directions="x")
    steady = compute_etc(pk, net, zhang, st)
    expl = compute_etc(pk, net, zhang, st.replace(solver="explicit"))
    assert math.isclose(expl.k_e["x"], steady.k_e["x"], rel_tol=1e-3)
    tr = expl.directions["x"].transient
    assert tr.converged and tr.steps > 10
    assert abs(tr.heat_out[-1] - tr.heat_in[-1]) < st.zeta * tr.heat_in[-1]
    assert tr.snapshots.shape[1] == pk.n and tr.snapshots.shape[0] >= 2
    # Gershgorin bound: dt = 0.9 min m c / sum h (walls/boundary couplings included)
    h = steady.conductances.h
    diag = np.zeros(pk.n)
    np.add.at(diag, net.i, h)
    np.add.at(diag, net.j, h)
    if bc == "walls":
        sel = net.wall_id < 2
        np.add.at(diag, net.wall_particle[sel], steady.conductances.wall_h[sel])
        solved = ~expl.directions["x"].floating
    else:
        solved = np.isfinite(expl.directions["x"].temperatures)
    cap = zhang.density * zhang.specific_heat * 4 / 3 * np.pi * pk.radii ** 3
    if bc == "border":  # only inner particles are free; their diag counts all contacts to solved or shell
        assert 0 < tr.dt
    else:
        ok = solved & (diag > 0)
        assert math.isclose(tr.dt, 0.9 * np.min(cap[ok] / diag[ok]), rel_tol=1e-12)


def test_hard_cases_stay_finite(zhang):
    """Zero-force contacts, rattlers/floating clusters and a 1e9 conductance contrast."""
    pk, net = random_network(800, seed=7, periodic=False, jitter=0.25, zero_force_fraction=0.3)
    rng = np.random.default_rng(0)
    scale = np.where(rng.random(net.n_contacts) < 0.5, 1e-10, 1.0)  # rough: h ~ F at small F
    net2 = dem.ContactNetwork(net.i, net.j, net.branch, net.normal_force * scale, net.overlap,
                              net.wall_particle, net.wall_id, net.wall_branch, net.wall_normal_force, net.wall_overlap)
    for n_ in (net, net2):
        res = compute_etc(pk, n_, zhang, ThermalSettings(directions="xyz"), effects=ROUGH)
        assert res.n_floating > 0
        assert np.all(np.isfinite(res.tensor)) and np.all(np.isfinite(res.eigenvalues))
        for d in res.directions.values():
            assert np.all(np.isfinite(d.contact_heat_flow))
            np.testing.assert_allclose(d.flux_boundary, d.flux_contact, rtol=1e-6,
                                       atol=1e-6 * np.abs(d.flux_contact).max())
            assert math.isclose(d.heat_in, d.heat_out, rel_tol=1e-6)
    h = res.conductances.h
    assert h[h > 0].max() / h[h > 0].min() > 1e9


def test_conductance_contrast_1e9_and_rough_dominated(zhang):
    pk = dem.chain(6, 1e-3)
    net = lattice_network(pk, np.array([1e-10, 1.0, 1e3, 1.0, 1e-6]), wall_force=1.0)
    # rough resistance >> smooth: the tiny force contact dominates
    res = compute_etc(pk, net, zhang, ThermalSettings(delta_t=10.0), effects=ROUGH)
    d = res.directions["x"]
    assert np.all(np.isfinite(d.temperatures)) and d.heat_in > 0
    assert math.isclose(d.heat_in, d.heat_out, rel_tol=1e-6)
    c = res.conductances
    assert c.r_s[0] * c.h_smooth[0] > 1e3  # R_s >> R_bar
    assert c.h.max() / c.h.min() > 1e9
    # series circuit
    r_tot = (1 / c.h).sum() + (1 / c.wall_h).sum()
    assert math.isclose(d.heat_in, 10.0 / r_tot, rel_tol=1e-6)


def test_rattlers_and_zero_force_network(zhang):
    pk = dem.simple_cubic((3, 3, 3), 1e-3)
    net = lattice_network(pk, 2.0)
    # particle 13 is the centre: make all its contacts zero-force -> rattler
    mask = (net.i == 13) | (net.j == 13)
    net = lattice_network(pk, np.where(mask, 0.0, 2.0), wall_force=2.0)
    res = compute_etc(pk, net, zhang, ThermalSettings(directions="xyz"))
    assert res.n_floating == 1 and np.isnan(res.directions["x"].temperatures[13])
    assert np.all(np.isfinite(res.tensor))
    zero = lattice_network(pk, 0.0)
    with pytest.raises(ValueError, match="not conduct"):
        compute_etc(pk, zero, zhang)


def test_walls_bc_needs_walls(zhang):
    pk = dem.simple_cubic((3, 3, 3), 1e-3, periodic=[True, False, False])
    net = lattice_network(pk, 1.0)
    with pytest.raises(ValueError, match="periodic"):
        compute_etc(pk, net, zhang, ThermalSettings(directions="x"))
    with pytest.raises(ValueError, match="inner region"):
        compute_etc(pk, net, zhang, ThermalSettings(bc="border", border_thickness=2e-3))


@pytest.mark.parametrize("bc", ["walls", "border"])
def test_cg_and_direct_solvers_agree(zhang, bc):
    pk, net = random_network(1500, seed=3, periodic=False, jitter=0.25, zero_force_fraction=0.05)
    st = ThermalSettings(bc=bc, border_thickness=4e-3, directions="xyz")
    direct = compute_etc(pk, net, zhang, st.replace(linear_solver="direct"), effects=ROUGH)
    cg = compute_etc(pk, net, zhang, st.replace(linear_solver="cg", cg_tol=1e-11), effects=ROUGH)
    assert direct.solver == "steady-direct" and cg.solver == "steady-cg"
    np.testing.assert_allclose(cg.tensor, direct.tensor, rtol=1e-8, atol=1e-8 * np.abs(direct.tensor).max())
    for d in cg.directions.values():
        np.testing.assert_allclose(d.flux_boundary, d.flux_contact, rtol=1e-8, atol=1e-8 * np.abs(d.flux_contact).max())


def test_border_with_a_degenerate_inner_region_is_refused(zhang):
    """A 4x4x3 SC lattice with a border one diameter thick leaves one coplanar layer of 2x2 inner spheres:
    the gradient normal to it does not exist.

    (Without the check, such RVEs gave ETC eigenvalues of 1e16 W/(m K) instead of an error.)
    """
    p = dem.simple_cubic((4, 4, 3), 1e-3)
    net = lattice_network(p, 1.0)
    with pytest.raises(ValueError, match="4 connected inner particle.*do not span three dimensions"):
        compute_etc(p, net, zhang, ThermalSettings(bc="border", border_thickness=2e-3, directions="xyz"))
    # a 4x4x4 lattice with the same border keeps 2x2x2 inner spheres: fine, and exact (k = h/d)
    p4 = dem.simple_cubic((4, 4, 4), 1e-3)
    r = compute_etc(p4, lattice_network(p4, 1.0), zhang, ThermalSettings(bc="border", border_thickness=2e-3,
                                                                          directions="xyz"))
    np.testing.assert_allclose(np.diag(r.tensor), r.k_e["x"], rtol=1e-9)


def test_explicit_progress_reports_the_eq21_imbalance_until_it_meets_zeta(zhang):
    pk, net = random_network(300, seed=5, jitter=0.25)
    st = ThermalSettings(bc="walls", directions="xy", solver="explicit", zeta=1e-3)
    calls = []
    res = compute_etc(pk, net, zhang, st, progress=lambda d, step, info: calls.append((d, step, info)))
    for d in "xy":
        mine = [c for c in calls if c[0] == d]
        tr = res.directions[d].transient
        assert mine and mine[-1][1] == tr.steps  # the last call is at the last step
        assert [c[1] for c in mine] == sorted(c[1] for c in mine)
        assert mine[-1][2]["imbalance"] < st.zeta <= mine[0][2]["imbalance"] or len(mine) == 1
        assert mine[-1][2]["zeta"] == st.zeta
    # the steady solver does not call it
    compute_etc(pk, net, zhang, st.replace(solver="steady"), progress=lambda *a: pytest.fail("called"))
