"""HeatNetwork steady solvers: Jacobi-CG (single and blocked) against exact answers and the sparse LU."""
import numpy as np
import pytest

from dem.thermal.solver import HeatNetwork


def _chain(n, h):
    """n particles in series with conductances h (n-1 edges); couplings h0 to 1 K at 0 and h1 to 0 K at n-1."""
    i = np.arange(n - 1)
    return HeatNetwork(n, i, i + 1, h, np.ones(n, bool), [0, n - 1], [1.0, 1.0])


@pytest.mark.parametrize("method", ["cg", "direct"])
def test_series_chain_is_exact(method):
    # series resistances: q = dT / sum(1/h); T drops by q/h_e across every edge
    rng = np.random.default_rng(3)
    n = 300
    h = rng.uniform(0.1, 10.0, n - 1)
    hn = _chain(n, h)
    t = hn.solve_steady(np.array([1.0, 0.0]), method=method, tol=1e-13)
    q = 1.0 / (1.0 + 1.0 + np.sum(1.0 / h))
    expect = 1.0 - q * (1.0 + np.concatenate([[0.0], np.cumsum(1.0 / h)]))
    assert hn.last_method == method
    np.testing.assert_allclose(t, expect, rtol=0, atol=1e-10)


def _random_network(n, seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1, (n, 3))
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    i, j = np.nonzero(np.triu(d < 0.18, 1))
    h = rng.gamma(2.0, 1.0, i.size)
    cp = np.concatenate([np.flatnonzero(x[:, 0] < 0.1), np.flatnonzero(x[:, 0] > 0.9)])
    return HeatNetwork(n, i, j, h, np.ones(n, bool), cp, rng.uniform(0.5, 2.0, cp.size)), cp


def test_blocked_and_single_cg_match_lu():
    hn, cp = _random_network(600, 1)
    rng = np.random.default_rng(2)
    tb = rng.normal(size=(3, cp.size))
    src = rng.normal(size=(3, hn.n)) * 0.1
    ref = hn.solve_steady(tb, source=src, method="direct")
    blocked = hn.solve_steady(tb, source=src, method="cg", tol=1e-12)
    assert hn.last_method == "cg" and hn.last_iterations > 10
    single = np.array([hn.solve_steady(t, source=s, method="cg", tol=1e-12) for t, s in zip(tb, src)])
    scale = np.abs(ref).max()
    np.testing.assert_allclose(blocked, ref, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(single, ref, rtol=0, atol=1e-9 * scale)
    # the residual test is on ||b - A x|| / ||b||
    b = np.stack([hn.rhs(t, s) for t, s in zip(tb, src)], axis=1)
    res = np.linalg.norm(b - hn.matrix @ blocked.T, axis=0) / np.linalg.norm(b, axis=0)
    assert np.all(res <= 1e-12)
