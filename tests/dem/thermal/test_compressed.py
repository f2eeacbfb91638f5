"""Checks on a real packing: 500 spheres compressed by dem.compress to 1e5 Pa (data/compressed_500.npz,
made by data/make_compressed.py; stored so the default tests run no mechanics)."""
import math
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.thermal import ThermalSettings, compute_etc

DATA = Path(__file__).with_name("data") / "compressed_500.npz"


@pytest.fixture(scope="module")
def compressed():
    pk, net, mats = dem.io.load_packing(DATA)
    assert net is not None and net.n_contacts > 500
    return pk, net, mats


@pytest.mark.parametrize("bc", ["walls", "border"])
def test_compressed_explicit_matches_steady_and_fluxes_agree(compressed, bc):
    pk, net, mats = compressed
    st = ThermalSettings(bc=bc, border_thickness=4e-3, directions="x")
    steady = compute_etc(pk, net, mats, st, effects={"contact-conduction", "rough-contact"})
    expl = compute_etc(pk, net, mats, st.replace(solver="explicit"), effects={"contact-conduction", "rough-contact"})
    assert math.isclose(expl.k_e["x"], steady.k_e["x"], rel_tol=1e-3)
    tr = expl.directions["x"].transient
    assert tr.converged and abs(tr.heat_out[-1] - tr.heat_in[-1]) < 1e-4 * tr.heat_in[-1]
    d = steady.directions["x"]
    np.testing.assert_allclose(d.flux_boundary, d.flux_contact, rtol=1e-9, atol=1e-9 * abs(d.flux_contact).max())
    assert steady.n_floating > 0  # rattlers of a real packing are found and excluded


def test_compressed_tensor_below_fabric_with_border(compressed):
    pk, net, mats = compressed
    res = compute_etc(pk, net, mats, ThermalSettings(bc="border", border_thickness=4e-3, directions="xyz"))
    assert np.linalg.eigvalsh(res.fabric - res.symmetric).min() > 0
    assert np.all(res.eigenvalues > 0) and res.asymmetry < 0.05
