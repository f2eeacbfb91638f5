"""The heat-path registry (conductance providers, non-contact edges) and the boundary-mode registry."""
import math

import numpy as np
import pytest

import dem
from dem.effects import validate_effects
from dem.thermal import ThermalSettings, compute_etc
from dem.thermal.boundary import BOUNDARY_MODES, Walls
from dem.thermal.paths import HEAT_PATHS, HeatPath, PathEdges, series_effects
from dem.thermal.solver import HeatNetwork
from dem.thermal.testing import lattice_network, neighbour_pairs

SYNTHETIC = "test-synthetic-path"


class _Fixed(HeatPath):
    """A synthetic heat path with given edges (i, j, h); branch vectors X_j - X_i."""

    def __init__(self, i, j, h):
        self.i, self.j, self.h = np.asarray(i), np.asarray(j), np.asarray(h, dtype=float)

    def edges(self, ctx):
        X = ctx.packing.positions
        return PathEdges.no_walls(self.i, self.j, X[self.j] - X[self.i], self.h)


@pytest.fixture
def synthetic(monkeypatch):
    """Register a synthetic path under its own effect, as a new heat path is registered (dem.effects)."""
    from dem.effects import EFFECTS, Effect

    monkeypatch.setitem(EFFECTS, SYNTHETIC, Effect(SYNTHETIC, ("thermal",), "a synthetic test path"))

    def register(path):
        monkeypatch.setitem(HEAT_PATHS, SYNTHETIC, path)
        return frozenset({"contact-conduction", SYNTHETIC})

    return register


def test_non_contact_and_parallel_edges_give_the_circuit_answer(zhang, synthetic):
    r, force, dT = 1e-3, 3.0, 10.0
    pk = dem.chain(5, r)
    net = lattice_network(pk, force)
    base = compute_etc(pk, net, zhang, ThermalSettings(delta_t=dT))
    h, h_w = base.conductances.h[0], base.conductances.wall_h[0]
    h_x, h_p = 0.7 * h, 0.4 * h
    # 1-3 do not touch (not in the ContactNetwork); 4-3 is parallel to contact 3-4, given reversed
    effects = synthetic(_Fixed([1, 4], [3, 3], [h_x, h_p]))
    assert not np.any((net.i == 1) & (net.j == 3))
    res = compute_etc(pk, net, zhang, ThermalSettings(delta_t=dT), effects=effects)
    resist = [1 / h_w, 1 / h, 1 / (h / 2 + h_x), 1 / (h + h_p), 1 / h_w]
    q = dT / sum(resist)
    t = np.empty(5)
    t[0] = 0.5 * dT - q / h_w
    t[1] = t[0] - q / h
    t[3] = t[1] - q / (h / 2 + h_x)
    t[2] = 0.5 * (t[1] + t[3])
    t[4] = t[3] - q / (h + h_p)
    d = res.directions["x"]
    np.testing.assert_allclose(d.temperatures - 273.0, t, rtol=1e-9)
    assert math.isclose(d.heat_in, q, rel_tol=1e-9) and math.isclose(d.heat_out, q, rel_tol=1e-9)
    # contact_heat_flow is the solid contact path's share of each contact pair
    np.testing.assert_allclose(d.contact_heat_flow, h * -np.diff(t), rtol=1e-9)
    # flux averages use the synthetic edges' branch vectors: the 1-3 edge is 2 d long
    dd, V = 2 * r, pk.volume
    q_x = h_x * (t[1] - t[3])
    assert q_x > 0.3 * q
    assert math.isclose(d.flux_contact[0], q * pk.lengths[0] / V, rel_tol=1e-9)
    np.testing.assert_allclose(d.flux_boundary, d.flux_contact, rtol=1e-9, atol=1e-12 * abs(d.flux_contact[0]))
    fab = (4 * h * dd ** 2 + 2 * h_w * r ** 2 + h_x * (2 * dd) ** 2 + h_p * dd ** 2) / V
    assert math.isclose(res.fabric[0, 0], fab, rel_tol=1e-12)
    assert SYNTHETIC in res.effects


def test_non_contact_edges_in_border_mode_are_exact_on_a_lattice(zhang, synthetic):
    """SC lattice plus face-diagonal edges (length sqrt 2 d, not contacts): the field stays linear,
    so K = (h + 4 h_x)/d exactly; the clipped cross edges must use the diagonal branch vectors."""
    d = 2e-3
    pk = dem.simple_cubic((8, 8, 8), d / 2)
    net = lattice_network(pk, 2.0)
    i, j, br = neighbour_pairs(pk, cutoff_factor=1.5)
    diag = np.linalg.norm(br, axis=1) > 1.2 * d
    assert np.allclose(np.linalg.norm(br[diag], axis=1), math.sqrt(2) * d)
    h_x = 1e-3
    effects = synthetic(_Fixed(i[diag], j[diag], np.full(int(diag.sum()), h_x)))
    st = ThermalSettings(bc="border", border_thickness=d, directions="xyz")
    res = compute_etc(pk, net, zhang, st, effects=effects)
    h = res.conductances.h[0]
    k = (h + 4 * h_x) / d
    np.testing.assert_allclose(res.tensor, k * np.eye(3), rtol=1e-9, atol=1e-9 * k)
    for dr in res.directions.values():
        np.testing.assert_allclose(dr.flux_boundary, dr.flux_contact, rtol=1e-9, atol=1e-9 * k)


def test_heat_network_source_term_steady_and_explicit():
    h, hb, P = 2.0, 5.0, 3.0
    hn = HeatNetwork(3, [0, 1], [1, 2], [h, h], np.ones(3, bool), [0], [hb])
    src = np.array([0.0, 0.0, P])
    t = hn.solve_steady([0.0], source=src, method="direct")
    np.testing.assert_allclose(t, [P / hb, P / hb + P / h, P / hb + 2 * P / h], rtol=1e-12)
    both = hn.solve_steady(np.zeros((2, 1)), source=np.stack([src, 2 * src]), method="cg")
    np.testing.assert_allclose(both, [t, 2 * t], rtol=1e-9)
    te, rec = hn.solve_explicit([0.0], np.ones(3), np.zeros(3), zeta=1e-8, dt_factor=0.9, max_steps=100_000,
                                source=src)
    assert rec.converged
    np.testing.assert_allclose(te, t, rtol=1e-6)


def test_registries_are_consistent():
    for bc in BOUNDARY_MODES:
        assert ThermalSettings(bc=bc).bc == bc
    with pytest.raises(ValueError, match="'walls', 'border'"):
        ThermalSettings(bc="nope")
    # every heat path and every series effect is a registered effect
    assert validate_effects(set(HEAT_PATHS) | set(series_effects())) >= set(HEAT_PATHS)
    assert series_effects() == {"rough-contact": "contact-conduction"}


def test_a_registered_boundary_mode_is_used_without_touching_compute_etc(zhang, monkeypatch):
    calls = []

    class Logged(Walls):
        def flows(self, axis, temp, gradient, load):
            calls.append(axis)
            return super().flows(axis, temp, gradient, load)

    monkeypatch.setitem(BOUNDARY_MODES, "logged-walls", Logged)
    pk = dem.simple_cubic((3, 3, 3), 1e-3)
    net = lattice_network(pk, 2.0)
    ref = compute_etc(pk, net, zhang, ThermalSettings(directions="xyz"))
    res = compute_etc(pk, net, zhang, ThermalSettings(bc="logged-walls", directions="xyz"))
    assert calls == [0, 1, 2] and res.bc == "logged-walls" and "wall-conduction" in res.effects
    np.testing.assert_allclose(res.tensor, ref.tensor, rtol=1e-12)
