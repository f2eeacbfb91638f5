"""random_loose: truncated normal diameters, no overlap, solid fraction, reproducibility."""
import math

import numpy as np
import pytest

from dem import random_loose
from dem.neighbours import brute_force_pairs


def test_random_loose_is_reproducible_and_seed_dependent():
    a = random_loose(500, 4e-3, seed=7)
    b = random_loose(500, 4e-3, seed=7)
    c = random_loose(500, 4e-3, seed=8)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.radii, b.radii)
    assert not np.array_equal(a.radii, c.radii)


@pytest.mark.parametrize("periodic", [(False, False, False), (True, True, False)])
def test_random_loose_geometry(periodic):
    d = 6e-3
    p = random_loose(3000, d, diameter_std=0.25, solid_fraction=0.33, aspect=(1, 1, 2), periodic=periodic, seed=1)
    dia = 2 * p.radii
    assert dia.min() >= 0.5 * d and dia.max() <= 1.5 * d  # truncated at +- 2 std
    assert dia.mean() == pytest.approx(d, rel=0.02)
    assert dia.std() == pytest.approx(0.25 * d * 0.88, rel=0.08)  # std of a normal truncated at +-2 sigma
    assert p.solid_fraction == pytest.approx(0.33, rel=1e-12)
    L = p.lengths
    assert L[2] / L[0] == pytest.approx(2.0) and L[1] == pytest.approx(L[0])
    i, _ = brute_force_pairs(p.positions, p.radii, p.box_lo, p.box_hi, p.periodic, 0.0)
    assert i.size == 0
    for a in range(3):
        if not periodic[a]:
            assert np.all(p.positions[:, a] - p.radii >= p.box_lo[a])
            assert np.all(p.positions[:, a] + p.radii <= p.box_hi[a])
    assert list(p.periodic) == list(periodic)


@pytest.mark.parametrize("kw, word", [({"n": 0}, "n must be"), ({"diameter": -1.0}, "diameter"),
                                      ({"diameter": float("nan")}, "diameter"),
                                      ({"solid_fraction": 0.6}, "solid_fraction")])
def test_random_loose_rejects_bad_input(kw, word):
    args = dict(n=10, diameter=1e-3)
    args.update(kw)
    with pytest.raises(ValueError, match=word):
        random_loose(args.pop("n"), args.pop("diameter"), **args)


def test_the_mean_diameter_is_what_was_asked_and_too_wide_spreads_are_refused():
    import numpy as np
    import pytest

    from dem.generate import MAX_DIAMETER_STD, random_loose

    p = random_loose(4000, 4e-3, diameter_std=MAX_DIAMETER_STD, seed=3)
    d = 2 * p.radii
    # the truncated normal is symmetric about the mean: the sample mean is unbiased (3 standard errors)
    assert abs(d.mean() - 4e-3) < 3 * d.std() / np.sqrt(d.size)
    with pytest.raises(ValueError, match="shift the mean"):
        random_loose(10, 4e-3, diameter_std=1.0)
