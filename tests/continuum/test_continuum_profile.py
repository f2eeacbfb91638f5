"""kind = "profile" stress and porosity fields: data along one coordinate, linear between, constant outside."""
from __future__ import annotations

import math

import numpy as np
import pytest

from continuum import BedConfig, Geometry, Material, PorosityField, StressField
from continuum.fields import GeometryInfo, porosity, stress_pair

BOX = GeometryInfo("box", (0.0, 0.0, 0.0), (0.1, 0.04, 0.2), 0.02, (0.05, 0.02))


def test_profile_fields_interpolate_linearly_and_hold_the_ends():
    f = PorosityField.from_mapping({"kind": "profile", "coordinate": "z", "at": [0.05, 0.1, 0.15],
                                    "values": [0.5, 0.4, 0.3]})
    z = np.array([0.0, 0.05, 0.075, 0.1, 0.13, 0.15, 0.2])
    x = np.vstack([np.full_like(z, 0.05), np.full_like(z, 0.02), z])
    np.testing.assert_allclose(porosity(f, x, BOX), [0.5, 0.5, 0.45, 0.4, 0.34, 0.3, 0.3], rtol=0, atol=1e-15)
    s = StressField.from_mapping({"kind": "profile", "coordinate": "x", "at": [0.0, 0.1], "values": [1e3, 3e3],
                                  "horizontal_values": [500.0, 1500.0]})
    xs = np.array([[0.0, 0.025, 0.1], [0.02] * 3, [0.1] * 3])
    sv, sh = stress_pair(s, xs, BOX)
    np.testing.assert_allclose(sv, [1e3, 1.5e3, 3e3])
    np.testing.assert_allclose(sh, [500.0, 750.0, 1500.0])
    # sigma_h defaults to sigma_v
    s2 = StressField.from_mapping({"kind": "profile", "coordinate": "z", "at": [0.0, 0.2], "values": [2e3, 0.0]})
    sv, sh = stress_pair(s2, xs, BOX)
    np.testing.assert_allclose(sv, [1e3] * 3) and np.testing.assert_allclose(sh, sv)


def test_wall_distance_profile_of_a_box():
    # nearest side wall of the 0.1 x 0.04 cross-section: (x, y) = (0.01, 0.02) -> 0.01; (0.05, 0.005) -> 0.005
    f = PorosityField.from_mapping({"kind": "profile", "coordinate": "wall_distance", "at": [0.0, 0.02],
                                    "values": [0.6, 0.4]})
    x = np.array([[0.01, 0.05, 0.05], [0.02, 0.005, 0.02], [0.1, 0.1, 0.1]])
    np.testing.assert_allclose(porosity(f, x, BOX), [0.5, 0.55, 0.4])


@pytest.mark.parametrize("table, msg", [
    ({"kind": "profile", "at": [0.0, 1.0]}, "needs porosity.at"),
    ({"kind": "profile", "at": [0.0, 1.0], "values": [0.4]}, "same length"),
    ({"kind": "profile", "at": [1.0, 0.0], "values": [0.4, 0.3]}, "strictly increasing"),
    ({"kind": "profile", "at": [0.0, 1.0], "values": [0.4, 1.2]}, r"must be \[0, 1\)"),
    ({"kind": "profile", "at": [0.0, 1.0], "values": [0.4, 0.3], "coordinate": "theta"}, "coordinate must be"),
    ({"kind": "profile", "at": [0.0, "a"], "values": [0.4, 0.3]}, "lists of numbers"),
    ({"kind": "uniform", "value": 0.4, "at": [0.0, 1.0]}, "read only by"),
])
def test_bad_porosity_profiles(table, msg):
    with pytest.raises(ValueError, match=msg):
        PorosityField.from_mapping(table)


def test_bad_stress_profiles():
    with pytest.raises(ValueError, match="stress.values must be >= 0 Pa"):
        StressField.from_mapping({"kind": "profile", "at": [0.0, 1.0], "values": [-1.0, 2.0]})
    with pytest.raises(ValueError, match="horizontal_values need|same length"):
        StressField.from_mapping({"kind": "profile", "at": [0.0, 1.0], "values": [1.0, 2.0],
                                  "horizontal_values": [1.0]})
    with pytest.raises(ValueError, match="read only by"):
        StressField.from_mapping({"kind": "janssen", "values": [1.0, 2.0]})


class LinearLaw:
    """K = (a + b sigma) (1 - phi) I (W/(m K)): K follows the profiles linearly."""

    a, b = 0.5, 1e-4

    def K(self, s, phi):
        k = (self.a + self.b * np.asarray(s, float)) * (1.0 - np.asarray(phi, float))
        return k[..., None, None] * np.eye(3)

    def k(self, s, phi):
        return np.trace(self.K(s, phi), axis1=-2, axis2=-1) / 3

    @property
    def validity(self):
        return {"stress": (0.0, 1e9), "porosity": (0.0, 0.99)}

    def to_dict(self):
        return {"form": "test_linear"}


def _resistance(at, k_at, length):
    """int_0^L dz / k(z) for k piecewise linear through (at, k_at), constant outside [at[0], at[-1]]."""
    r = at[0] / k_at[0] + (length - at[-1]) / k_at[-1]
    for z0, z1, k0, k1 in zip(at, at[1:], k_at, k_at[1:]):
        r += (z1 - z0) * (math.log(k1 / k0) / (k1 - k0) if k1 != k0 else 1.0 / k0)
    return r


@pytest.mark.dolfinx
def test_bar_with_a_porosity_profile_has_the_harmonic_mean_flux():
    pytest.importorskip("dolfinx")
    from continuum import solve_steady

    L, n = 0.3, 240
    at, phi = [0.05, 0.1, 0.25], [0.85, 0.2, 0.5]
    cfg = BedConfig.from_mapping({
        "geometry": {"kind": "interval", "lower": [0.0], "upper": [L], "cells": [n]},
        "material": {"law": LinearLaw()}, "stress": {"kind": "uniform", "value": 0.0},
        "porosity": {"kind": "profile", "coordinate": "x", "at": at, "values": phi},
        "bc": [{"tag": "xmin", "kind": "dirichlet", "temperature": 310.0},
               {"tag": "xmax", "kind": "dirichlet", "temperature": 300.0}],
        "output": {"xdmf": False, "plots": False, "summary": False}})
    res = solve_steady(cfg, write=False)
    k_at = [0.5 * (1 - p) for p in phi]
    q_exact = 10.0 / _resistance(at, k_at, L)  # W/m^2 of a unit cross-section
    assert res.summary["heat_flow_W"]["xmax"] == pytest.approx(q_exact, rel=2e-4)
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(-q_exact, rel=2e-4)
    # the arithmetic mean of k(x) (a wrong average) is off by far more than the tolerance
    zz = np.linspace(0.0, L, 30001)
    k_arith = np.trapz(np.interp(zz, at, k_at), zz) / L
    assert 10.0 * k_arith / L / q_exact - 1 > 0.1


@pytest.mark.dolfinx
def test_column_with_a_stress_profile_along_z_has_the_harmonic_mean_flux():
    pytest.importorskip("dolfinx")
    from continuum import solve_steady

    H, n = 0.2, 160
    at, sv = [0.0, 0.12, 0.2], [8e4, 2e4, 0.0]
    law = LinearLaw()
    cfg = BedConfig.from_mapping({
        "geometry": {"kind": "box", "lower": [0, 0, 0], "upper": [0.02, 0.02, H], "cells": [1, 1, n]},
        "material": {"law": law}, "stress": {"kind": "profile", "coordinate": "z", "at": at, "values": sv},
        "porosity": {"kind": "uniform", "value": 0.4},
        "bc": [{"tag": "bottom", "kind": "dirichlet", "temperature": 300.0},
               {"tag": "top", "kind": "dirichlet", "temperature": 290.0}],
        "output": {"xdmf": False, "plots": False, "summary": False}})
    res = solve_steady(cfg, write=False)
    k_at = [(law.a + law.b * s) * 0.6 for s in sv]
    q_exact = 10.0 / _resistance(at, k_at, H) * 0.02 ** 2
    assert res.summary["heat_flow_W"]["bottom"] == pytest.approx(-q_exact, rel=5e-4)
