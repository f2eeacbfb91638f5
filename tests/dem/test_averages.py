"""Averages: coordination number with rattlers, fabric tensor, Love-Weber stress by hand."""
import numpy as np
import pytest

from dem import ContactNetwork, Packing, simple_cubic
from dem.averages import coordination_number, fabric_tensor, love_weber_stress


def _net(i, j, branch, fn, wp=(), wid=(), wb=None, wfn=()):
    m = len(i)
    w = len(wp)
    return ContactNetwork(np.array(i, np.int64), np.array(j, np.int64), np.array(branch, float).reshape(m, 3),
                          np.array(fn, float), np.zeros(m), np.array(wp, np.int64), np.array(wid, np.int64),
                          np.zeros((w, 3)) if wb is None else np.array(wb, float).reshape(w, 3),
                          np.array(wfn, float), np.zeros(w))


def test_coordination_number_removes_rattlers_iteratively():
    # triangle 0-1-2 (2 contacts each), dangling 3 attached to 2, 4 alone, 5 only a zero-force contact with 0
    net = _net([0, 0, 1, 2, 0], [1, 2, 2, 3, 5], np.ones((5, 3)), [1, 1, 1, 1, 0])
    z, nr = coordination_number(6, net)
    assert nr == 3 and z == pytest.approx(2.0)
    z4, nr4 = coordination_number(6, net, min_contacts=3)
    assert (z4, nr4) == (0.0, 6)


def test_wall_contacts_count_for_coordination():
    net = _net([0], [1], [[1, 0, 0]], [1.0], wp=[0, 1], wid=[0, 1], wfn=[1.0, 1.0])
    assert coordination_number(2, net) == (2.0, 0)
    assert coordination_number(2, net, include_walls=False) == (0.0, 2)


def test_fabric_tensor_of_simple_cubic_is_isotropic():
    b = [[1, 0, 0], [0, 2, 0], [0, 0, -1], [3, 0, 0], [0, 1, 0], [0, 0, 1]]
    net = _net([0] * 6, [1, 2, 3, 4, 5, 6], b, [1.0] * 6)
    np.testing.assert_allclose(fabric_tensor(net), np.eye(3) / 3, atol=1e-15)


def test_love_weber_by_hand():
    pk = Packing([[0, 0, 0], [1, 0, 0]], [0.5, 0.5], [-0.5, -0.5, -0.5], [1.5, 0.5, 0.5])  # V = 2
    net = _net([0], [1], [[1.0, 0, 0]], [4.0], wp=[0, 1], wid=[0, 1], wb=[[-0.5, 0, 0], [0.5, 0, 0]],
               wfn=[4.0, 4.0])
    s = love_weber_stress(pk, net)
    # chain: sum f l = 4 * 1 + 4 * 0.5 + 4 * 0.5 = 8 over V = 2
    np.testing.assert_allclose(s, np.diag([4.0, 0, 0]), atol=1e-15)
    f = np.array([[4.0, 1.0, 0]])
    s2 = love_weber_stress(pk, net, forces=f)
    assert s2[1, 0] == pytest.approx(0.5) and s2[0, 1] == 0.0
