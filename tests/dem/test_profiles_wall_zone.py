"""dem.profiles.wall_zone: the wall film and the near-wall layer of a bed, against exact series circuits."""
import math

import numpy as np
import pytest

import dem
from dem.profiles import packing_heat, wall_coefficient, wall_zone
from dem.thermal.testing import lattice_network

R = 1e-3
A = 2 * R


@pytest.fixture(scope="module")
def zhang():
    return dem.get_material("zhang2011")


def _lattice(zhang, f_layer):
    """A 10 x 3 x 3 simple cubic bed between walls on x: every row is wall | h_w | c_1 | h_12 | c_2 | h | ... |
    c_9 | h_12 | c_10 | h_w | wall, the contacts between the first and second layer at each wall carrying the
    force ``f_layer`` (the others 3 N along x, 1 N across)."""
    pk = dem.simple_cubic((10, 3, 3), R)
    base = lattice_network(pk, np.array([3.0, 1.0, 1.0]))
    x0 = float(pk.box_lo[0])
    xi, xj = pk.positions[base.i, 0] - x0, pk.positions[base.j, 0] - x0
    along = np.abs(base.branch[:, 0]) > 0.5 * A
    first_gap = along & (np.minimum(xi, xj) < 1.5 * A) | along & (np.maximum(xi, xj) > 8.5 * A)
    force = np.where(first_gap, f_layer, base.normal_force)
    net = lattice_network(pk, force, wall_force=np.array([3.0, 1.0, 1.0]))
    heat = packing_heat(pk, net, zhang, axis=0, hot_temperature=310.0, cold_temperature=290.0)
    cond = heat.etc.conductances
    h = cond.h[along & ~first_gap]
    h12 = cond.h[first_gap]
    hw = cond.wall_h[net.wall_id < 2]
    for v in (h, h12, hw):
        assert np.ptp(v) <= 1e-12 * v[0]
    return pk, heat, float(h[0]), float(h12[0]), float(hw[0])


@pytest.mark.parametrize("f_layer", [1.0, 10.0])
def test_wall_zone_of_a_lattice_with_its_own_first_gap_is_the_series_circuit(zhang, f_layer):
    """A layer from the wall plane to the second centre (delta = 1.5 d) whose conductance h_12 differs from the
    bulk's: the line through the bulk centres passes through c_2, so the layer's conductivity is h_12 / d and the
    film 1/alpha_film = d^2 (1/h_w - 1/(2 h_12)) (the layer's part before c_1 taken off the wall contact); the
    two-parameter model's excess resistance of the same bed is 1/alpha_film + delta/layer_k - delta/bulk_k."""
    pk, heat, h, h12, hw = _lattice(zhang, f_layer)
    assert abs(h12 / h - 1) > 0.3  # the first gap differs: the layer is not the bulk
    q_row = 20.0 / (2.0 / hw + 2.0 / h12 + 7.0 / h)
    assert math.isclose(heat.heat_flow_W["hot"], 9 * q_row, rel_tol=1e-9)
    for side in ("hot", "cold"):
        wz = wall_zone(pk, heat, side=side, bins=10, margin=2.0, layer=1.5)
        assert math.isclose(wz.first_distance, R, rel_tol=1e-9)
        assert math.isclose(wz.layer_k, h12 / A, rel_tol=1e-9)
        assert math.isclose(wz.bulk_k, h / A, rel_tol=1e-9)
        assert math.isclose(wz.layer_ratio, h12 / h, rel_tol=1e-9)
        assert math.isclose(wz.alpha_film, 1.0 / (A ** 2 * (1.0 / hw - 0.5 / h12)), rel_tol=1e-9)
        assert math.isclose(wz.layer_thickness, 1.5 * A, rel_tol=1e-12)
        wc = wall_coefficient(pk, heat, side=side, bins=10, margin=2.0)
        assert wz.alpha_w == wc.alpha_w
        # the two-parameter model's excess resistance, signed (a layer that conducts better than the bulk
        # makes it negative: the bulk line passes beyond the wall temperature; alpha_w = q/|jump| hides it)
        r_excess = np.sign(wc.wall_jump) * (1.0 if side == "hot" else -1.0) / wz.alpha_w
        assert (r_excess < 0) == (h12 > h)
        assert math.isclose(r_excess, 1.0 / wz.alpha_film + wz.layer_thickness / wz.layer_k
                            - wz.layer_thickness / wz.bulk_k, rel_tol=1e-9)
        # the model's series resistance of the whole bed (film, layer, bulk, layer, film) is the lattice's
    r_model = 2.0 / wz.alpha_film + 2.0 * 1.5 * A / wz.layer_k + 7.0 * A / wz.bulk_k
    assert math.isclose(20.0 / r_model, q_row / A ** 2, rel_tol=1e-9)


def test_a_layer_that_is_the_bulk_gives_back_the_two_parameter_model(zhang):
    """The uniform lattice (h_12 = h): the first centre lies on the bulk line, so the layer is the bulk
    (layer_ratio 1) and the film is alpha_w, for any layer thickness beyond the first centre."""
    pk, heat, h, h12, hw = _lattice(zhang, 3.0 * 1.0)
    assert math.isclose(h12, h, rel_tol=1e-12)
    for layer in (0.75, 1.0, 1.5, 2.0):
        for side in ("hot", "cold"):
            wz = wall_zone(pk, heat, side=side, bins=10, margin=2.0, layer=layer)
            assert math.isclose(wz.layer_ratio, 1.0, rel_tol=1e-9)
            assert math.isclose(wz.alpha_film, wz.alpha_w, rel_tol=1e-9)


def test_bad_layers_are_one_line_errors(zhang):
    pk, heat, *_ = _lattice(zhang, 0.3)
    with pytest.raises(ValueError, match="beyond the first bin"):
        wall_zone(pk, heat, bins=10, margin=2.0, layer=0.4)
    with pytest.raises(ValueError, match=r"in \(0, margin"):
        wall_zone(pk, heat, bins=10, margin=2.0, layer=2.5)
    with pytest.raises(ValueError, match="side"):
        wall_zone(pk, heat, side="left", bins=10, margin=2.0)
