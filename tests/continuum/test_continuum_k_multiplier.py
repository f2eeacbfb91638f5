"""[k_multiplier]: a dimensionless multiplier profile m(x) on the law's K (uniform, linear profile, steps)."""
from __future__ import annotations

import numpy as np
import pytest

from continuum import BedConfig, KMultiplier
from continuum.fields import GeometryInfo, k_multiplier

BOX = GeometryInfo("box", (0.0, 0.0, 0.0), (0.1, 0.04, 0.2), 0.02, (0.05, 0.02))


def _points(c, axis=0):
    x = np.vstack([np.full_like(c, 0.05), np.full_like(c, 0.02), np.full_like(c, 0.1)])
    x[axis] = c
    return x


def test_steps_are_piecewise_constant_with_the_ends_held():
    f = KMultiplier.from_mapping({"kind": "steps", "coordinate": "x", "edges": [0.01, 0.02, 0.05],
                                  "values": [0.5, 2.0]})
    c = np.array([0.0, 0.01, 0.015, 0.0199, 0.02, 0.03, 0.05, 0.09])
    np.testing.assert_array_equal(k_multiplier(f, _points(c), BOX), [0.5, 0.5, 0.5, 0.5, 2.0, 2.0, 2.0, 2.0])
    one = KMultiplier.from_mapping({"kind": "steps", "coordinate": "z", "edges": [0.0, 0.2], "values": [3.0]})
    np.testing.assert_array_equal(k_multiplier(one, _points(np.array([0.0, 0.1, 0.3]), 2), BOX), [3.0] * 3)


def test_profile_is_linear_and_uniform_is_constant():
    f = KMultiplier.from_mapping({"kind": "profile", "coordinate": "z", "at": [0.0, 0.1], "values": [1.0, 3.0]})
    np.testing.assert_allclose(k_multiplier(f, _points(np.array([0.0, 0.025, 0.1, 0.2]), 2), BOX),
                               [1.0, 1.5, 3.0, 3.0])
    u = KMultiplier.from_mapping({"value": 0.25})
    np.testing.assert_array_equal(k_multiplier(u, _points(np.array([0.0, 0.1])), BOX), [0.25, 0.25])
    assert BedConfig().k_multiplier == KMultiplier()


@pytest.mark.parametrize("table, msg", [
    ({"kind": "steps", "edges": [0.0, 1.0], "values": [1.0, 2.0]}, r"len\(edges\) = len\(values\) \+ 1"),
    ({"kind": "steps", "values": [1.0]}, "needs edges"),
    ({"kind": "steps", "edges": [1.0, 0.0], "values": [1.0]}, "strictly increasing"),
    ({"kind": "steps", "edges": [0.0, 1.0], "values": [0.0]}, "must be finite numbers > 0"),
    ({"kind": "steps", "edges": [0.0, 1.0], "values": [1.0], "at": [0.0, 1.0]}, "read only by kind = 'profile'"),
    ({"kind": "profile", "at": [0.0, 1.0], "values": [1.0, -2.0]}, "k_multiplier.values must be"),
    ({"kind": "profile", "at": [0.0, 1.0], "values": [1.0, 0.0]}, "must be finite numbers > 0"),
    ({"kind": "profile", "at": [0.0, 1.0]}, "needs k_multiplier.at"),
    ({"kind": "uniform", "value": 0.0}, "k_multiplier.value must be"),
    ({"kind": "uniform", "values": [1.0, 2.0]}, "read only by"),
    ({"kind": "wall"}, "k_multiplier.kind must be"),
    ({"kind": "steps", "edges": [0.0, 1.0], "values": [1.0], "coordinate": "theta"}, "coordinate must be"),
])
def test_bad_multipliers(table, msg):
    with pytest.raises(ValueError, match=msg):
        KMultiplier.from_mapping(table)


def test_bed_scene_takes_the_table():
    cfg = BedConfig.from_mapping({"k_multiplier": {"kind": "steps", "coordinate": "x", "edges": [0.0, 0.1, 0.2],
                                                   "values": [0.5, 1.0]}})
    assert cfg.k_multiplier.values == (0.5, 1.0)
    with pytest.raises(ValueError, match="did you mean"):
        BedConfig.from_mapping({"k_multiplier": {"kind": "steps", "edge": [0.0, 0.1]}})


@pytest.mark.dolfinx
@pytest.mark.parametrize("cold", ["dirichlet", "robin"])
def test_wall_film_layer_and_bulk_in_series(cold):
    """A bar: a Robin wall film h at x = 0, a layer [0, delta] of m k, the bulk of k, and the cold end: the
    temperature is piecewise linear (kinks at the layer's edge and the wall jump) and the flux that of the
    series resistance 1/h + delta/(m k) + (L - delta)/k [+ 1/h_c]; P1 on a mesh with a node at delta is exact."""
    pytest.importorskip("dolfinx")
    from continuum import solve_steady

    L, n, k, m, delta, h, h_c = 0.09, 45, 8.0, 0.4, 0.006, 2500.0, 1800.0
    T_h, T_c = 283.0, 273.0
    bc_cold = ({"tag": "xmax", "kind": "dirichlet", "temperature": T_c} if cold == "dirichlet" else
               {"tag": "xmax", "kind": "robin", "h": h_c, "ambient": T_c})
    cfg = BedConfig.from_mapping({
        "geometry": {"kind": "interval", "lower": [0.0], "upper": [L], "cells": [n]},
        "material": {"law": {"form": "constant", "k": k}}, "stress": {"kind": "uniform", "value": 0.0},
        "porosity": {"kind": "uniform", "value": 0.4},
        "k_multiplier": {"kind": "steps", "coordinate": "x", "edges": [0.0, delta, L], "values": [m, 1.0]},
        "bc": [{"tag": "xmin", "kind": "robin", "h": h, "ambient": T_h}, bc_cold],
        "output": {"xdmf": False, "plots": False, "summary": False}})
    res = solve_steady(cfg, write=False)
    r = 1.0 / h + delta / (m * k) + (L - delta) / k + (1.0 / h_c if cold == "robin" else 0.0)
    q = (T_h - T_c) / r
    assert res.summary["heat_flow_W"]["xmax"] == pytest.approx(q, rel=1e-9)
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(-q, rel=1e-9)
    x = res.temperature.function_space.tabulate_dof_coordinates()[:, 0]
    t0 = T_h - q / h
    exact = np.where(x <= delta, t0 - q * x / (m * k), t0 - q * delta / (m * k) - q * (x - delta) / k)
    np.testing.assert_allclose(np.asarray(res.temperature.x.array)[: x.size], exact, rtol=0, atol=1e-9)
    # without the layer (m = 1) the same bar carries a flux this test tells apart
    assert (T_h - T_c) / (r - delta / (m * k) + delta / k) / q - 1 > 0.05


def test_product_multiplies_its_factors():
    f = KMultiplier.from_mapping({"kind": "product", "factors": [
        {"kind": "steps", "coordinate": "x", "edges": [0.0, 0.05, 0.1], "values": [0.5, 1.0]},
        {"kind": "steps", "coordinate": "y", "edges": [0.0, 0.01, 0.04], "values": [0.25, 1.0]}]})
    x = np.array([[0.01, 0.01, 0.07, 0.07], [0.005, 0.03, 0.005, 0.03], [0.1] * 4])
    np.testing.assert_array_equal(k_multiplier(f, x, BOX), [0.125, 0.5, 0.25, 1.0])
    assert all(isinstance(g, KMultiplier) for g in f.factors)


@pytest.mark.parametrize("table, msg", [
    ({"kind": "product"}, "needs factors"),
    ({"kind": "product", "factors": []}, "needs factors"),
    ({"kind": "product", "factors": [{"kind": "product", "factors": [{"value": 2.0}]}]}, "may not be products"),
    ({"kind": "product", "factors": [{"value": 2.0}], "values": [1.0]}, "takes factors"),
    ({"kind": "steps", "edges": [0.0, 1.0], "values": [1.0], "factors": [{"value": 2.0}]}, "read only by kind"),
    ({"kind": "product", "factors": [{"value": -1.0}]}, "k_multiplier.value must be"),
])
def test_bad_products(table, msg):
    with pytest.raises(ValueError, match=msg):
        KMultiplier.from_mapping(table)


@pytest.mark.dolfinx
def test_side_layers_conduct_in_parallel_with_a_series_layer_along_x():
    """A box heated across x (Dirichlet at xmin / xmax, the y and z faces insulated), K = m_x(x) m_y(y) k: layers
    of m_s along both y walls (parallel to the heat flow) and a layer of m_w at the hot wall (in series). The
    field is T(x) alone, so Q = H (int m_y dy) dT / (int dx / (k m_x)) exactly; P1 on a mesh with nodes at the
    layers' edges is exact."""
    pytest.importorskip("dolfinx")
    from continuum import solve_steady

    L, W, H, k = 0.09, 0.06, 0.03, 8.0
    d_s, m_lo, m_hi, d_w, m_w = 0.01, 0.4, 0.7, 0.009, 0.6
    T_h, T_c = 283.0, 273.0
    cfg = BedConfig.from_mapping({
        "geometry": {"kind": "box", "lower": [0.0, 0.0, 0.0], "upper": [L, W, H], "cells": [10, 6, 1]},
        "material": {"law": {"form": "constant", "k": k}}, "stress": {"kind": "uniform", "value": 0.0},
        "porosity": {"kind": "uniform", "value": 0.4},
        "k_multiplier": {"kind": "product", "factors": [
            {"kind": "steps", "coordinate": "x", "edges": [0.0, d_w, L], "values": [m_w, 1.0]},
            {"kind": "steps", "coordinate": "y", "edges": [0.0, d_s, W - d_s, W], "values": [m_lo, 1.0, m_hi]}]},
        "bc": [{"tag": "xmin", "kind": "dirichlet", "temperature": T_h},
               {"tag": "xmax", "kind": "dirichlet", "temperature": T_c}],
        "output": {"xdmf": False, "plots": False, "summary": False}})
    res = solve_steady(cfg, write=False)
    conductance_y = H * (d_s * m_lo + (W - 2 * d_s) + d_s * m_hi)
    q = conductance_y * (T_h - T_c) / (d_w / (k * m_w) + (L - d_w) / k)
    assert res.summary["heat_flow_W"]["xmax"] == pytest.approx(q, rel=1e-9)
    # the side layers take 1 - (int m_y dy) / W = 15 % off the section: a test that tells them apart
    assert 1.0 - conductance_y / (H * W) == pytest.approx(0.15)
