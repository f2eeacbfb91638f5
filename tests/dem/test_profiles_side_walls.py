"""dem.profiles.side_wall_zone: the layers along a bed's adiabatic side walls, against an exact lattice."""
import math

import numpy as np
import pytest

import dem
from dem.profiles import packing_heat, side_wall_zone
from dem.thermal.testing import lattice_network

R = 1e-3
A = 2 * R


@pytest.fixture(scope="module")
def zhang():
    return dem.get_material("zhang2011")


def _bed(zhang, scale):
    """A 10 x 12 x 3 simple cubic bed heated across x; every contact of a sphere in row y_i (its x bonds and its
    x-wall contacts) carries ``scale[i]`` ** 3 times the base force (3 N along x, 1 N across), so each row's
    conductances are its own multiple of the interior's (h ~ F^(1/3)): every row has the same temperatures and
    carries that multiple of an interior row's heat, the rows in parallel."""
    pk = dem.simple_cubic((10, 12, 3), R)
    base = lattice_network(pk, np.array([3.0, 1.0, 1.0]))
    row = np.floor((pk.positions[:, 1] - pk.box_lo[1]) / A).astype(int)
    f = np.array([scale.get(r, 1.0) for r in range(12)]) ** 3
    along = np.abs(base.branch[:, 0]) > 0.5 * A
    force = np.where(along, base.normal_force * f[row[base.i]], base.normal_force)
    net0 = lattice_network(pk, force, wall_force=np.array([3.0, 1.0, 1.0]))
    wall_force = np.where(net0.wall_id < 2, net0.wall_normal_force * f[row[net0.wall_particle]], net0.wall_normal_force)
    net = lattice_network(pk, force, wall_force=wall_force)
    heat = packing_heat(pk, net, zhang, axis=0, hot_temperature=310.0, cold_temperature=290.0)
    return pk, net, heat, row


def test_side_layers_of_a_lattice_are_its_weak_rows(zhang):
    scale = {0: 0.5, 1: 0.8, 11: 0.6}
    pk, net, heat, row = _bed(zhang, scale)
    cond = heat.etc.conductances
    along = np.abs(net.branch[:, 0]) > 0.5 * A
    h_row = {r: cond.h[along & (row[net.i] == r)] for r in range(12)}
    h = float(h_row[5][0])
    ratio = {r: float(h_row[r][0]) / h for r in range(12)}
    for r in range(12):
        assert np.ptp(h_row[r]) <= 1e-12 * h
    for r, s in scale.items():  # the contact model's h ~ F^(1/3): the rows are the scaled ones
        assert math.isclose(ratio[r], s, rel_tol=1e-9)
    T = heat.temperatures.reshape(-1)
    x = pk.positions[:, 0]
    for xv in np.unique(np.round(x, 12)):  # one temperature per x: no heat across y
        assert np.ptp(T[np.isclose(x, xv)]) < 1e-9
    zw = side_wall_zone(pk, net, zhang, heat, margin=2.0, layer=1.0, slab=1.0, wall_margin=2.0)
    assert zw.axis == 1
    assert math.isclose(zw.interior_k, h / A, rel_tol=1e-9)
    assert math.isclose(zw.deficit_lo, (0.5 + 0.2) * A, rel_tol=1e-9)
    assert math.isclose(zw.deficit_hi, 0.4 * A, rel_tol=1e-9)
    assert math.isclose(zw.ratio_lo, 0.3, rel_tol=1e-9)
    assert math.isclose(zw.ratio_hi, 0.6, rel_tol=1e-9)
    assert math.isclose(zw.section_k, h / A * (12 - 0.7 - 0.4) / 12, rel_tol=1e-9)
    np.testing.assert_allclose(zw.k, [h / A * ratio[r] for r in range(12)], rtol=1e-9)
    assert math.isclose(zw.porosity_interior, 1 - math.pi / 6, rel_tol=1e-12)
    assert math.isclose(zw.porosity_section, 1 - math.pi / 6, rel_tol=1e-12)
    # a thicker layer at the same deficit: ratio = 1 - D / delta
    z2 = side_wall_zone(pk, net, zhang, heat, margin=2.0, layer=2.0, slab=1.0)
    assert math.isclose(z2.ratio_lo, 1 - 0.35, rel_tol=1e-9)
    # the section the continuum carries: the interior's k, the layers of delta with their ratios
    W = 12 * A
    assert math.isclose(zw.interior_k * (W - 2 * A + A * zw.ratio_lo + A * zw.ratio_hi) / W, zw.section_k,
                        rel_tol=1e-9)


def test_bad_side_wall_zones(zhang):
    pk, net, heat, _ = _bed(zhang, {0: 0.1, 1: 0.1})
    with pytest.raises(ValueError, match="make it thicker"):
        side_wall_zone(pk, net, zhang, heat, layer=1.0, slab=1.0)
    with pytest.raises(ValueError, match="layer must be"):
        side_wall_zone(pk, net, zhang, heat, layer=3.0, margin=2.0)
    with pytest.raises(ValueError, match="no slab lies farther"):
        side_wall_zone(pk, net, zhang, heat, margin=7.0, layer=1.0)
    heat_z = packing_heat(pk, net, zhang, axis=2, hot_temperature=310.0, cold_temperature=290.0)
    with pytest.raises(ValueError, match="lateral heat axis"):
        side_wall_zone(pk, net, zhang, heat_z)
