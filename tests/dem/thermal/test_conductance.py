import math

import numpy as np
import pytest

import dem
from dem.thermal import ContactRoughness, ThermalSettings, compute_etc, contact_conductances, hardness_coefficients
from dem.thermal import rough_resistance as rr
from dem.thermal import smooth_conductance as sc
from dem.thermal.testing import lattice_network

from thermal_refs import bahrami_resistance, hertz_conductance


def test_smooth_kernel_matches_numpy_reference():
    rng = np.random.default_rng(3)
    f = rng.exponential(5.0, 500)
    f[::7] = 0.0
    inv_re = 1 / rng.uniform(1e-4, 1e-2, 500)
    k = rng.uniform(1, 400, 500)
    inv_ee = 1 / rng.uniform(1e9, 2e11, 500)
    got = sc.smooth_conductance(f, inv_re, k, inv_ee)
    np.testing.assert_allclose(got, sc.smooth_conductance_reference(f, inv_re, k, inv_ee), rtol=1e-13)
    assert np.all(got[::7] == 0.0)


def test_rough_and_series_kernels_match_numpy_reference():
    rng = np.random.default_rng(4)
    n = 400
    f = rng.exponential(5.0, n)
    f[::5] = 0.0
    k = rng.uniform(1, 400, n)
    c1 = rng.uniform(1e7, 1e10, n)
    c2 = rng.uniform(-0.3, 0.0, n)
    eta = rng.uniform(0, 1e-6, n)
    eta[::3] = 0.0
    s = rr.slope_from_roughness(np.maximum(eta, 1e-9))
    got = rr.rough_resistance(f, k, c1, c2, eta, s)
    ref = rr.rough_resistance_reference(f, k, c1, c2, eta, s)
    np.testing.assert_array_equal(np.isinf(got), np.isinf(ref))
    fin = np.isfinite(ref)
    np.testing.assert_allclose(got[fin], ref[fin], rtol=1e-13)
    assert np.all(got[::3] == 0.0)  # eta = 0: smooth
    h = rng.uniform(0, 1, n)
    h[::4] = 0
    np.testing.assert_allclose(rr.series_conductance(h, got), rr.series_conductance_reference(h, got), rtol=1e-13)
    assert np.all(np.isfinite(rr.series_conductance(h, got)))


def test_eq17_and_eq18():
    assert math.isclose(float(rr.slope_from_roughness(1e-6)), 0.152)
    assert math.isclose(float(rr.slope_from_roughness(0.13e-6)), 0.152 * 0.13 ** 0.4)
    m = dem.Material(vickers_microhardness=None, brinell_hardness=3.178e9)  # kappa = 1
    c1, c2 = hardness_coefficients(m)
    assert math.isclose(c1, 3.178e9 * (4.0 - 5.77 + 4.0 - 0.61))
    assert math.isclose(c2, -0.57 + 0.82 - 0.41 + 0.06, abs_tol=1e-15)
    assert hardness_coefficients(dem.Material(vickers_microhardness=2.3e9)) == (2.3e9, 0.0)


@pytest.mark.parametrize("form", ["standard", "paper"])
def test_network_conductances_sphere_and_wall(zhang, form):
    pk = dem.chain(3, 1e-3)
    net = lattice_network(pk, 7.0)
    c = contact_conductances(pk, net, zhang, modulus_form=form)
    np.testing.assert_allclose(c.h, hertz_conductance(7.0, 0.5e-3, zhang, form), rtol=1e-13)
    np.testing.assert_allclose(c.wall_h, hertz_conductance(7.0, 1e-3, zhang, form), rtol=1e-13)
    assert c.r_s is None and c.modulus_form == form


def test_table2_smooth_value_needs_34_75_N(zhang):
    # D = 8 mm, k_e = h / D (Eq. 51); the standard modulus needs F ~ 34.75 N per contact
    assert math.isclose(hertz_conductance(34.75, 2e-3, zhang) / 8e-3, 2.8184, rel_tol=2e-4)


def test_rough_from_materials_combines_root_sum_of_squares(zhang):
    pk = dem.chain(2, 1e-3)
    net = lattice_network(pk, 3.0)
    rough = ContactRoughness.from_materials(pk, net, [zhang])
    eta = math.sqrt(2) * zhang.roughness
    s = math.sqrt(2) * 0.152 * (zhang.roughness / 1e-6) ** 0.4
    assert math.isclose(rough.eta[0], eta) and math.isclose(rough.slope[0], s)
    c = contact_conductances(pk, net, zhang, effects={"contact-conduction", "rough-contact"})
    r_s = bahrami_resistance(3.0, zhang.conductivity, 2.3e8, 0.0, eta, s)
    assert math.isclose(c.r_s[0], r_s, rel_tol=1e-12)
    h = hertz_conductance(3.0, 0.5e-3, zhang)
    assert math.isclose(c.h[0], 1 / (1 / h + r_s), rel_tol=1e-12)


def test_zero_force_gives_zero_conductance(zhang):
    pk = dem.chain(3, 1e-3)
    net = lattice_network(pk, 0.0)
    c = contact_conductances(pk, net, zhang, effects={"contact-conduction", "rough-contact"})
    assert np.all(c.h == 0) and np.all(c.wall_h == 0) and np.all(np.isinf(c.r_s))


def test_smooth_run_never_evaluates_roughness(zhang, monkeypatch):
    calls = []

    def boom(*a):
        calls.append(a)
        raise AssertionError("roughness kernel evaluated in a smooth run")

    monkeypatch.setattr(rr, "rough_resistance", boom)
    pk = dem.simple_cubic((3, 3, 3), 1e-3)
    net = lattice_network(pk, 5.0)
    res = compute_etc(pk, net, zhang, ThermalSettings(directions="xyz"))
    assert res.conductances.r_s is None and not calls
    with pytest.raises(AssertionError, match="roughness kernel"):
        compute_etc(pk, net, zhang, effects={"contact-conduction", "rough-contact"})


def test_roughness_without_effect_is_an_error(zhang):
    pk = dem.chain(3, 1e-3)
    net = lattice_network(pk, 1.0)
    rough = ContactRoughness.uniform(net, c1=1e9, eta=1e-7)
    with pytest.raises(ValueError, match="rough-contact"):
        compute_etc(pk, net, zhang, roughness=rough)
    with pytest.raises(ValueError, match="contact-conduction"):
        compute_etc(pk, net, zhang, effects=set())
