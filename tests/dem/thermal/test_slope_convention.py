"""slope_convention: Eq. (17) with eta in micrometres (physical) or in metres (the paper's Table 2)."""
import math

import numpy as np
import pytest

import dem
from dem.thermal import ContactRoughness, ThermalSettings, compute_etc, slope_from_roughness
from dem.thermal.testing import lattice_network


def test_paper_convention_is_eta_in_metres():
    eta = 0.13e-6
    assert float(slope_from_roughness(eta, "paper")) == pytest.approx(0.152 * eta ** 0.4, rel=1e-14)
    ratio = float(slope_from_roughness(eta) / slope_from_roughness(eta, "paper"))
    assert ratio == pytest.approx(10 ** 2.4, rel=1e-12)  # 251.19: the factor Table 2 needs
    with pytest.raises(ValueError, match="slope convention"):
        slope_from_roughness(eta, "micrometre")
    with pytest.raises(ValueError, match="slope_convention"):
        ThermalSettings(slope_convention="micrometre")
    assert ThermalSettings().slope_convention == "physical"


def test_roughness_from_materials_follows_the_convention(zhang):
    pk = dem.simple_cubic((2, 2, 2), 4e-3)
    net = lattice_network(pk, 34.75)
    phys = ContactRoughness.from_materials(pk, net, [zhang])
    paper = ContactRoughness.from_materials(pk, net, [zhang], slope_convention="paper")
    np.testing.assert_allclose(phys.slope / paper.slope, 10 ** 2.4, rtol=1e-12)
    np.testing.assert_allclose(phys.wall_slope / paper.wall_slope, 10 ** 2.4, rtol=1e-12)
    np.testing.assert_array_equal(phys.eta, paper.eta)
    # an explicit material slope is used as it is under both
    m = dem.Material.from_mapping({"preset": "zhang2011", "slope": 0.1})
    a = ContactRoughness.from_materials(pk, net, [m], slope_convention="paper")
    np.testing.assert_allclose(a.slope, 0.1 * math.sqrt(2), rtol=1e-14)


@pytest.mark.parametrize("cells, paper", [(2, 1.9992), (4, 1.5490), (8, 1.0679)])
def test_table2_rough_column(cells, paper, zhang):
    """SC in a 16 mm box between walls, F = sigma d^2 at 5.43e5 Pa, Table 1 roughness: the paper's column."""
    d = 16e-3 / cells
    pk = dem.simple_cubic((cells,) * 3, d / 2)
    net = lattice_network(pk, 5.43e5 * d * d)
    eff = {"contact-conduction", "rough-contact"}
    k = compute_etc(pk, net, zhang, ThermalSettings(slope_convention="paper"), effects=eff).k_e["x"]
    assert k == pytest.approx(paper, rel=5e-3)
    assert abs(k / paper - 1) < 3e-4  # measured 1.3e-4 ... 2.5e-4
    # 1/k_e = G0 + n G1 with G1 = 251.19 times the physical one
    k_phys = compute_etc(pk, net, zhang, ThermalSettings(), effects=eff).k_e["x"]
    k_s = compute_etc(pk, net, zhang, ThermalSettings()).k_e["x"]
    assert (1 / k - 1 / k_s) / (1 / k_phys - 1 / k_s) == pytest.approx(10 ** 2.4, rel=1e-3)
