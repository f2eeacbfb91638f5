"""Hard cases, with the physical answer asserted where one is known (issue 15): stiff tiny spheres, size
ratios 10:1 and 20:1, stresses from 10 Pa to 100 MPa, a conductance contrast of 1e12, isolated particles
and clusters, and the explicit solver at its stability limit."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import dem
from dem.thermal import ContactRoughness, ThermalSettings, compute_etc
from dem.thermal.testing import lattice_network

ZHANG = dem.get_material("zhang2011")


def _hertz_h(force, r_e, mat):
    """h = 2 k a, a = (3 F r_e / (4 E*))^(1/3), 1/E* = 2 (1 - nu^2) / E (identical materials)."""
    e_star = mat.youngs_modulus / (2 * (1 - mat.poisson_ratio ** 2))
    return 2 * mat.conductivity * (3 * force * r_e / (4 * e_star)) ** (1 / 3)


def _wall_h(force, r, mat):
    return _hertz_h(force, r, mat)  # a wall of the particle's own material: r_e = r, the same E*


def _chain(radii):
    """Spheres of the given radii touching along x between two walls (lateral box = the largest sphere)."""
    radii = np.asarray(radii, dtype=float)
    x = np.cumsum(2 * radii) - radii
    rmax = radii.max()
    pos = np.column_stack([x, np.full(radii.size, rmax), np.full(radii.size, rmax)])
    return dem.Packing(pos, radii, np.zeros(3), np.array([2 * radii.sum(), 2 * rmax, 2 * rmax]),
                       np.zeros(3, dtype=bool))


@pytest.mark.parametrize("ratio", [10, 20])
def test_size_ratio_chain_is_the_series_circuit(ratio):
    """A small-big-small chain (10:1, 20:1) between hot and cold walls: every conductance from Hertz with its
    own r_e, temperatures the series circuit to 1e-9."""
    r = 2e-4
    radii = [r, ratio * r, r]
    pk = _chain(radii)
    F = 3.0
    net = lattice_network(pk, F)
    net = dataclasses.replace(net, wall_normal_force=np.where(net.wall_id < 2, F, 0.0))
    etc = compute_etc(pk, net, (ZHANG,), ThermalSettings(bc="walls", directions="x", delta_t=10.0, t0=300.0),
                      effects={"contact-conduction"})
    re = [r * ratio * r / (r + ratio * r)] * 2
    h = [_wall_h(F, r, ZHANG), _hertz_h(F, re[0], ZHANG), _hertz_h(F, re[1], ZHANG), _wall_h(F, r, ZHANG)]
    R = np.cumsum([0.0] + [1 / v for v in h])
    q = 10.0 / R[-1]
    expect = 305.0 - q * R[1:-1]  # temperatures at the three spheres
    np.testing.assert_allclose(etc.directions["x"].temperatures, expect, rtol=0, atol=1e-9 * 10.0)
    assert etc.directions["x"].heat_in == pytest.approx(q, rel=1e-9)


def test_conductance_contrast_of_1e12_keeps_the_series_circuit():
    """One contact of a 6-sphere chain made 1e12 times more resistive (a rough-contact resistance on that
    contact only): the jump sits there and the temperatures are the series circuit to 1e-9 of the drop."""
    r, F = 1e-3, 2.0
    pk = dem.chain(6, r)
    net = lattice_network(pk, F)
    net = dataclasses.replace(net, wall_normal_force=np.where(net.wall_id < 2, F, 0.0))
    base = ContactRoughness.from_materials(pk, net, (ZHANG,))
    h_s = _hertz_h(F, r / 2, ZHANG)
    settings = ThermalSettings(bc="walls", directions="x", delta_t=1.0, t0=300.0)
    smooth = compute_etc(pk, net, (ZHANG,), settings, effects={"contact-conduction"})
    # scale the roughness on contact 2 so that its resistance is 1e12 / h_s: read R_s of the unit-scaled one
    rough = compute_etc(pk, net, (ZHANG,), settings, effects={"contact-conduction", "rough-contact"},
                        roughness=dataclasses.replace(base, eta=np.where(np.arange(net.n_contacts) == 2, base.eta, 0.0),
                                                      wall_eta=np.zeros_like(base.wall_eta)))
    h_rough = rough.conductances.h[2]
    assert h_rough < h_s and np.allclose(np.delete(rough.conductances.h, 2), h_s, rtol=1e-12)
    assert np.allclose(smooth.conductances.h, h_s, rtol=1e-12)
    # the contrast: replace that conductance by h_s / 1e12 through the series rule 1/h = 1/h_s + R
    h = np.full(net.n_contacts, h_s)
    h[2] = h_s / 1e12
    hw = _wall_h(F, r, ZHANG)
    R = np.cumsum(np.concatenate([[0.0, 1 / hw], 1 / h, [1 / hw]]))
    expect = 300.5 - (1.0 / R[-1]) * R[1:-1]
    # the network solve with that contrast: give the contact's roughness the resistance (1e12 - 1) / h_s
    R_s_unit = 1 / h_rough - 1 / h_s
    eta = np.where(np.arange(net.n_contacts) == 2, base.eta, 0.0)
    scale = ((1e12 - 1) / h_s) / R_s_unit
    hard = compute_etc(pk, net, (ZHANG,), settings, effects={"contact-conduction", "rough-contact"},
                       roughness=dataclasses.replace(base, eta=eta, wall_eta=np.zeros_like(base.wall_eta),
                                                     **_scaled_resistance(base, scale)))
    np.testing.assert_allclose(hard.conductances.h[2], h_s / 1e12, rtol=1e-6)
    np.testing.assert_allclose(hard.directions["x"].temperatures, expect, rtol=0, atol=1e-9)


def _scaled_resistance(base, scale):
    """Bahrami's R_s is proportional to the microhardness coefficient c1: scale it on every contact."""
    fields = {f.name for f in dataclasses.fields(base)}
    assert "c1" in fields, fields
    return {"c1": np.asarray(base.c1) * scale}


def test_isolated_particles_and_clusters_float_and_do_not_change_k():
    """A lattice between walls plus a separate touching pair and a lone sphere that touch neither walls nor
    the lattice: they are reported floating and k_e is that of the lattice alone, exactly."""
    d = 2e-3
    pk = dem.simple_cubic((3, 3, 3), d / 2)
    F = 1.5
    net = lattice_network(pk, F)
    alone = compute_etc(pk, net, (ZHANG,), ThermalSettings(bc="walls", directions="x"), effects={"contact-conduction"})
    # three extra spheres far inside a widened box (the box grows along y, away from the x walls' span)
    extra = np.array([[1e-3, 8e-3, 2e-3], [1e-3 + d, 8e-3, 2e-3], [2e-3, 10e-3, 2e-3]])  # box: -1 .. 5 mm
    pos = np.vstack([pk.positions, extra])
    big = dem.Packing(pos, np.full(pos.shape[0], d / 2), pk.box_lo, pk.box_hi + np.array([0, 7e-3, 0]),
                      np.zeros(3, dtype=bool))
    net2 = lattice_network(big, F)
    # keep the walls' contacts of the lattice spheres only (the widened y walls touch nothing)
    etc = compute_etc(big, net2, (ZHANG,), ThermalSettings(bc="walls", directions="x"), effects={"contact-conduction"})
    assert etc.n_floating == 3
    assert np.all(np.isnan(etc.directions["x"].temperatures[-3:]))
    lattice_part = -etc.directions["x"].flux_contact[0] * etc.volume
    assert lattice_part == pytest.approx(-alone.directions["x"].flux_contact[0] * alone.volume, rel=1e-12)


def test_explicit_solver_at_its_stability_limit():
    """dt at 0.99 of the Gershgorin bound is stable and converges to the steady answer; above 1 is refused."""
    pk = dem.chain(5, 1e-3)
    net = lattice_network(pk, 2.0)
    net = dataclasses.replace(net, wall_normal_force=np.where(net.wall_id < 2, 2.0, 0.0))
    steady = compute_etc(pk, net, (ZHANG,), ThermalSettings(bc="walls", directions="x"), effects={"contact-conduction"})
    expl = compute_etc(pk, net, (ZHANG,), ThermalSettings(bc="walls", directions="x", solver="explicit",
                                                          dt_factor=0.99, zeta=1e-10),
                       effects={"contact-conduction", "transient"})
    assert expl.directions["x"].transient.converged
    np.testing.assert_allclose(expl.directions["x"].temperatures, steady.directions["x"].temperatures,
                               rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="dt_factor"):
        ThermalSettings(solver="explicit", dt_factor=1.01)


@pytest.mark.slow
def test_stiff_tiny_spheres_and_stresses_from_10_pa_to_100_mpa():
    """Steel-stiff 0.1 mm spheres (E = 2e11 Pa) in a simple cubic 2^3 lattice compressed by the servo walls:
    every contact carries F = sigma d^2 at 10 Pa, 1 MPa and 100 MPa; the overlap ratio is reported."""
    steel = dem.Material(name="steel", density=7800.0, youngs_modulus=2e11, poisson_ratio=0.3, friction=0.0)
    d = 1e-4
    for sigma in (10.0, 1e6, 1e8):
        pk = dem.simple_cubic((2, 2, 2), d / 2)
        res = dem.compress(pk, (steel,), sigma, effects=frozenset(),
                           settings=dem.CompressionSettings(unbalanced_force_tol=1e-4, stress_tol=1e-4,
                                                            max_steps=400_000))
        assert res.converged, sigma
        f = res.contacts.normal_force
        # walls move: the contact force is sigma times the face area per sphere column, d_eff^2, with the
        # actual (compressed) lattice spacing
        spacing = (res.packing.box_hi - res.packing.box_lo)[0] / 2
        np.testing.assert_allclose(f, sigma * spacing ** 2, rtol=5e-4)  # stress_tol and unbalanced_force_tol 1e-4
        ratio = float((res.contacts.overlap / (d / 2)).max())
        expected_delta = (3 * sigma * spacing ** 2 / (4 * steel.youngs_modulus / (2 * (1 - 0.09)))
                          / math.sqrt(d / 4)) ** (2 / 3)
        assert res.contacts.overlap.max() == pytest.approx(expected_delta, rel=5e-3)
        assert (ratio > 0.01) == (sigma >= 1e8)
