"""The jitted contact limit of the adaptive time step against a NumPy scatter of the same sums."""
import math

import numpy as np
import pytest

from dem._timestep import contact_limit_ratio
from dem.kernels import incidence


def _numpy_ratio(n, mass, pi, pj, pfn, pov, wp, wfn, wov):
    a = pov > 0.0
    kc = 1.5 * pfn[a] / pov[a]
    k = np.bincount(pi[a], kc, n) + np.bincount(pj[a], kc, n)
    w = wov > 0.0
    k += np.bincount(wp[w], 1.5 * wfn[w] / wov[w], n)
    q = k > 0.0
    return float(np.min(mass[q] / k[q])) if q.any() else math.inf


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_contact_limit_ratio_is_the_min_of_mass_over_the_summed_contact_stiffness(seed):
    rng = np.random.default_rng(seed)
    n, m, nw = 200, 700, 60
    pi = rng.integers(0, n - 1, m)
    pj = pi + 1 + rng.integers(0, n - 1 - pi)           # i < j, as in the half list
    srt = np.lexsort((pj, pi))
    pi, pj = pi[srt], pj[srt]
    pov = rng.uniform(-1e-6, 1e-6, m)                     # about half touching
    pfn = np.where(pov > 0, rng.uniform(0.0, 5.0, m), 0.0)
    wp = np.sort(rng.integers(0, n, nw))
    wov = rng.uniform(-1e-6, 1e-6, nw)
    wfn = np.where(wov > 0, rng.uniform(0.0, 5.0, nw), 0.0)
    wptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(wp, minlength=n), out=wptr[1:])
    mass = rng.uniform(1e-6, 1e-5, n)
    inc_ptr, inc_idx = incidence(n, pi, pj)
    got = contact_limit_ratio(mass, inc_ptr, inc_idx, pfn, pov, wptr, wfn, wov)
    want = _numpy_ratio(n, mass, pi, pj, pfn, pov, wp, wfn, wov)
    assert got == pytest.approx(want, rel=1e-12)
    # no touching contact: inf (the step control then keeps the step)
    assert contact_limit_ratio(mass, inc_ptr, inc_idx, pfn, -np.abs(pov), wptr, wfn, -np.abs(wov)) == math.inf
