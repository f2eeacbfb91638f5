"""Effect radiation: exact lattice increments, the enclosure rule, T^3 scaling, ZBS at 1000 K."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import dem
import dem.io
from dem.thermal import GasSettings, RadiationSettings, ThermalSettings, compute_etc, zbs_conductivity
from dem.thermal.gas import STEFAN_BOLTZMANN
from dem.thermal.paths import PathContext
from dem.thermal.paths.radiation import Radiation, view_factor
from dem.thermal.testing import lattice_network

from test_gas import GAS, inner_porosity, mean_k

DATA = Path(__file__).with_name("data") / "compressed_500.npz"
RAD = frozenset({"contact-conduction", "radiation"})


def test_sc_lattice_radiation_adds_exactly():
    """Simple cubic lattice touching its walls, cutoff below the face diagonal: every sphere sees six
    equal neighbours (spheres or wall images), F = 1/6, so each bond gets h = 4 sigma T^3 e/(2 - e) pi d^2/6
    and the border mode's k_e = G/d rises by exactly h/d."""
    r = 2e-3
    pk = dem.simple_cubic((7, 7, 7), r)
    net = lattice_network(pk, 1.0)
    mat = dem.get_material("zhang2011")
    st = ThermalSettings(bc="border", directions="xyz", border_thickness=2 * r)
    rs = RadiationSettings(emissivity=0.8, temperature=900.0, cutoff=0.3)
    k0 = compute_etc(pk, net, mat, st)
    k1 = compute_etc(pk, net, mat, st, effects=RAD, path_settings={"radiation": rs})
    h = 4 * STEFAN_BOLTZMANN * 900.0 ** 3 * 0.8 / (2 - 0.8) * math.pi * (2 * r) ** 2 / 6
    assert np.allclose(np.diag(k1.tensor) - np.diag(k0.tensor), h / (2 * r), rtol=1e-9)
    e = Radiation().edges(PathContext(pk, net, (mat,), RAD, st, path_settings={"radiation": rs}))
    assert np.allclose(e.h, h, rtol=1e-12) and np.allclose(e.wall_h, h, rtol=1e-12)


def test_enclosure_rule_and_t_cubed():
    """Each sphere's exchange sums to 4 sigma T^3 e/(2 - e) A (sum_j F_ij = 1) for equal spheres; h ~ T^3."""
    pk, c, mats = dem.io.load_packing(DATA)
    r = pk.radii
    pk = dem.Packing(pk.positions, np.full(pk.n, r.mean()), pk.box_lo, pk.box_hi, pk.periodic)
    rs = RadiationSettings(temperature=500.0)
    ctx = PathContext(pk, c, mats, RAD, ThermalSettings(), path_settings={"radiation": rs})
    e = Radiation().edges(ctx)
    tot = np.bincount(e.i, e.h, pk.n) + np.bincount(e.j, e.h, pk.n) + np.bincount(e.wall_particle, e.wall_h, pk.n)
    area = 4 * np.pi * r.mean() ** 2
    # symmetrising A_i F_ij and A_j F_ji keeps the total of every sphere at c A on average (exactly in sum)
    assert math.isclose(tot.sum(), rs.exchange * area * pk.n, rel_tol=1e-9)
    assert np.all(np.abs(tot / (rs.exchange * area) - 1) < 0.5)
    e2 = Radiation().edges(dataclasses.replace(ctx, path_settings={"radiation": rs.replace(temperature=1000.0)}))
    assert np.allclose(e2.h, 8 * e.h, rtol=1e-12)
    assert math.isclose(float(view_factor(1.0, 2.0)), (1 - math.sqrt(0.75)) / 2)


def test_radiation_at_1000K_against_zbs():
    """compressed_500 in air at 1 bar and 1000 K, k_s = 100 k_f, e = 0.9: the radiative increment of the
    mean k_e (border mode) within 25 % of the increment of ZBS (VDI Heat Atlas D6.3) from its k_rad terms."""
    pk, c, mats = dem.io.load_packing(DATA)
    gs = GasSettings(temperature=1000.0)
    m = dataclasses.replace(mats[0], conductivity=100 * gs.k_f)
    rs = RadiationSettings(emissivity=0.9, temperature=1000.0)
    st = ThermalSettings(bc="border", directions="xyz")
    k0 = mean_k(compute_etc(pk, c, m, st, effects=GAS, path_settings={"gas-conduction": gs}))
    k1 = mean_k(compute_etc(pk, c, m, st, effects=GAS | {"radiation"},
                            path_settings={"gas-conduction": gs, "radiation": rs}))
    psi = inner_porosity(pk, 4 * pk.radii.mean())
    d = 2 * pk.radii.mean()
    z0 = zbs_conductivity(m.conductivity, gs.k_f, psi, d, jump_length=gs.jump_length, flattening=0.0077)
    z1 = zbs_conductivity(m.conductivity, gs.k_f, psi, d, jump_length=gs.jump_length, flattening=0.0077,
                          emissivity=0.9, temperature=1000.0)
    assert 0.75 < (k1 - k0) / (z1 - z0) < 1.25, (k1 - k0, z1 - z0)


@pytest.mark.parametrize("table, msg", [
    ({"emissivity": 0.0}, "emissivity must be in"),
    ({"temperature": -5.0}, "temperature must be"),
    ({"cutoff": 0.0}, "cutoff must be"),
    ({"emisivity": 0.5}, "did you mean 'emissivity'"),
])
def test_radiation_settings_errors(table, msg):
    with pytest.raises(ValueError, match=msg):
        RadiationSettings.from_mapping(table)
