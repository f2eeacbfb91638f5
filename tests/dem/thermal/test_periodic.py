"""bc = "periodic": lattices in a periodic cell against their closed forms (docs/thermal.md,
"Lattices in a periodic cell"), the mode's own consistency checks, and its refusals.

``check_lattice`` takes a ``build(lattice, cells, radius, stress) -> (packing, contacts, stretch)``;
today ``frozen_cell`` (a touching lattice with the family forces of the stress). A compressed cell
from the periodic servo is one more builder with the same signature.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.averages import love_weber_stress
from dem.thermal import ThermalSettings, compute_etc
from dem.thermal.testing import (lattice_etc, lattice_families, lattice_forces, lattice_network,
                                 lattice_stress_network, random_network)

R = 2e-3
P = 1e6


def frozen_cell(lattice, cells, radius, stress):
    pk = dem.LATTICES[lattice](cells, radius, periodic=(True, True, True))
    return pk, lattice_stress_network(pk, lattice, stress), np.ones(3)


def check_lattice(lattice, stress, material, *, cells=(3, 3, 3), build=frozen_cell, rtol=1e-6):
    """compute_etc (bc periodic, full tensor) against lattice_etc at the stress the cell carries."""
    pk, net, stretch = build(lattice, cells, R, stress)
    carried = love_weber_stress(pk, net)
    K_exact = lattice_etc(lattice, R, carried, material, stretch)
    etc = compute_etc(pk, net, material, ThermalSettings(bc="periodic", directions="xyz"))
    scale = np.abs(K_exact).max()
    np.testing.assert_allclose(etc.tensor, K_exact, rtol=0, atol=rtol * scale)
    return etc, K_exact, carried


HYDRO = np.eye(3) * P


@pytest.mark.parametrize("lattice", ["sc", "bcc", "fcc"])
def test_hydrostatic_lattice_matches_closed_form_and_is_isotropic(lattice, zhang):
    etc, K, carried = check_lattice(lattice, HYDRO, zhang)
    np.testing.assert_allclose(carried, HYDRO, rtol=0, atol=1e-9 * P)
    k = etc.eigenvalues
    assert (k.max() - k.min()) / k.mean() < 1e-9
    off = etc.tensor - np.diag(np.diag(etc.tensor))
    assert np.abs(off).max() < 1e-9 * k.mean()
    # the printed closed forms: k_iso = c h / d with F = p d^2 / b (docs/thermal.md)
    d = 2 * R
    e_star = zhang.youngs_modulus / (2 * (1 - zhang.poisson_ratio ** 2))
    b, c = {"sc": (1.0, 1.0), "bcc": (math.sqrt(3), math.sqrt(3)), "fcc": (2 * math.sqrt(2), 2 * math.sqrt(2))}[lattice]
    f = P * d * d / b
    h = 2 * zhang.conductivity * (3 * f * (R / 2) / (4 * e_star)) ** (1 / 3)
    assert k.mean() == pytest.approx(c * h / d, rel=1e-12)
    # the flux average is exact here, so the fabric estimate (affine field) is the answer
    np.testing.assert_allclose(etc.fabric, etc.tensor, rtol=0, atol=1e-9 * k.mean())


def test_sc_under_uniaxial_stress_conducts_only_along_the_load(zhang):
    stress = np.diag([0.0, 0.0, P])
    etc, K, _ = check_lattice("sc", stress, zhang)
    assert K[2, 2] > 0
    T = etc.tensor
    assert np.abs(T - np.diag([0, 0, T[2, 2]])).max() < 1e-12 * T[2, 2]
    assert T[2, 2] == pytest.approx(check_lattice("sc", HYDRO, zhang)[0].tensor[0, 0], rel=1e-12)


@pytest.mark.parametrize("lattice, m", [("bcc", [1, 1, 1]), ("fcc", [1, 1, 0])])
def test_uniaxial_stress_along_a_contact_direction_conducts_only_along_it(lattice, m, zhang):
    """A uniaxial stress along a contact family loads that family only: K = (h |l|^2 / V_p) m (x) m."""
    m = np.asarray(m, float) / np.linalg.norm(m)
    stress = P * np.outer(m, m)
    etc, K, _ = check_lattice(lattice, stress, zhang)
    w = np.linalg.eigvalsh(etc.symmetric)
    assert abs(w[0]) < 1e-9 * w[-1] and abs(w[1]) < 1e-9 * w[-1]
    assert etc.tensor @ m == pytest.approx(w[-1] * m, rel=1e-9)


def test_fcc_axisymmetric_diagonal_stress(zhang):
    """FCC carries diag(s_l, s_l, s_a) for s_a < 2 s_l: F_xy = (V_p/|l|)(2 s_l - s_a)/2, F_xz = F_yz = (V_p/|l|) s_a/2."""
    stress = np.diag([0.6 * P, 0.6 * P, P])
    etc, K, _ = check_lattice("fcc", stress, zhang)
    f = lattice_forces("fcc", R, stress)
    l, vp = lattice_families("fcc", R)
    np.testing.assert_allclose(f, vp / (2 * R) * P * np.array([0.1, 0.1, 0.5, 0.5, 0.5, 0.5]), rtol=1e-12)
    assert K[2, 2] > K[0, 0]
    assert K[0, 0] == pytest.approx(K[1, 1], rel=1e-12)
    assert etc.tensor[2, 2] / etc.tensor[0, 0] == pytest.approx(K[2, 2] / K[0, 0], rel=1e-9)


def test_closed_form_inputs_are_checked():
    with pytest.raises(ValueError, match="cannot carry"):
        lattice_forces("bcc", R, np.diag([P, P, 2 * P]))
    with pytest.raises(ValueError, match="tensile"):
        lattice_forces("fcc", R, np.diag([0, 0, P]))
    with pytest.raises(ValueError, match="lattice must be"):
        lattice_forces("hcp", R, HYDRO)


def test_a_stretched_lattice_uses_its_own_geometry(zhang):
    """A cell whose lengths are L0 * stretch (as the servo leaves it): branch lengths and V_p follow."""
    def squeezed(lattice, cells, radius, stress):
        st = np.array([0.999, 0.999, 0.998]) if lattice == "sc" else np.full(3, 0.998)
        pk0 = dem.LATTICES[lattice](cells, radius, periodic=(True, True, True))
        pk = dem.Packing(pk0.positions * st, pk0.radii, pk0.box_lo * st, pk0.box_hi * st, pk0.periodic)
        return pk, lattice_stress_network(pk, lattice, stress, stretch=st), st

    check_lattice("sc", np.diag([0.5 * P, 0.5 * P, P]), zhang, build=squeezed)
    check_lattice("bcc", HYDRO, zhang, build=squeezed, cells=(2, 2, 2))


def test_flux_forms_agree_and_random_network_is_symmetric(zhang):
    pk, net = random_network(400, periodic=True, seed=3, jitter=0.15)
    etc = compute_etc(pk, net, zhang, ThermalSettings(bc="periodic", directions="xyz"))
    for r in etc.directions.values():
        np.testing.assert_allclose(r.flux_contact, r.flux_boundary, rtol=0, atol=1e-9 * np.abs(r.flux_contact).max())
        assert r.heat_in > 0
    assert etc.asymmetry < 1e-9  # the periodic (homogenised) tensor is symmetric
    assert np.all(etc.eigenvalues > 0)
    assert etc.n_inner == pk.n - etc.n_floating


def test_one_factorisation_serves_three_directions(zhang):
    pk, net = random_network(300, periodic=True, seed=1, jitter=0.15)
    all3 = compute_etc(pk, net, zhang, ThermalSettings(bc="periodic", directions="xyz"))
    for a in "xyz":
        one = compute_etc(pk, net, zhang, ThermalSettings(bc="periodic", directions=a))
        assert one.k_e[a] == pytest.approx(all3.k_e[a], rel=1e-10)
    cg = compute_etc(pk, net, zhang, ThermalSettings(bc="periodic", directions="xyz", linear_solver="cg", cg_tol=1e-12))
    np.testing.assert_allclose(cg.tensor, all3.tensor, rtol=1e-8)


def test_rattlers_float_and_clusters_pin(zhang):
    """A particle without contacts floats; two disconnected conducting sub-lattices each get a pin."""
    pk, net = frozen_cell("sc", (3, 3, 3), R, HYDRO)[:2]
    K0 = compute_etc(pk, net, zhang, ThermalSettings(bc="periodic", directions="xyz")).tensor
    f = net.normal_force.copy()
    f[(net.i == 13) | (net.j == 13)] = 0.0  # particle 13 loses its contacts
    net2 = dem.ContactNetwork(net.i, net.j, net.branch, f, net.overlap, net.wall_particle, net.wall_id,
                              net.wall_branch, net.wall_normal_force, net.wall_overlap)
    etc = compute_etc(pk, net2, zhang, ThermalSettings(bc="periodic", directions="xyz"))
    assert etc.n_floating == 1
    assert np.isnan(etc.directions["x"].temperatures[13])
    assert np.all(etc.eigenvalues < K0[0, 0]) and np.all(etc.eigenvalues > 0.5 * K0[0, 0])
    # uniaxial SC: the 9 chains along z are 9 components, one pin each, and all conduct
    pk, net, _ = frozen_cell("sc", (3, 3, 3), R, np.diag([0, 0, P]))
    etc = compute_etc(pk, net, zhang, ThermalSettings(bc="periodic", directions="z"))
    assert etc.n_floating == 0
    assert etc.k_e["z"] == pytest.approx(K0[0, 0], rel=1e-12)


def test_periodic_refusals(zhang):
    pk = dem.simple_cubic((3, 3, 3), R, periodic=(True, True, False))
    net = lattice_network(pk, 10.0)
    with pytest.raises(ValueError, match="every gradient axis periodic"):
        compute_etc(pk, net, zhang, ThermalSettings(bc="periodic", directions="xyz"))
    # walls normal to a non-gradient axis are adiabatic: x and y work on this cell
    etc = compute_etc(pk, net, zhang, ThermalSettings(bc="periodic", directions="xy"))
    assert etc.k_e["x"] == pytest.approx(etc.k_e["y"], rel=1e-12)
    with pytest.raises(ValueError, match="explicit"):
        ThermalSettings(bc="periodic", solver="explicit")
    pk2 = dem.simple_cubic((2, 3, 3), R, periodic=(True, True, True))
    with pytest.raises(ValueError, match="another image"):
        compute_etc(pk2, lattice_network(pk2, 10.0), zhang, ThermalSettings(bc="periodic", directions="xyz"))
