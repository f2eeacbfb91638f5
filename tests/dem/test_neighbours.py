"""Cell-list pair search equals the O(N^2) brute force (issue 2 acceptance), incl. 10:1 size ratios."""
import numpy as np
import pytest

from dem.neighbours import brute_force_pairs, pair_list
from dem.generate import random_loose


def _random_system(seed, n, ratio, periodic):
    rng = np.random.default_rng(seed)
    L = np.array([1.0, 1.3, 0.8]) * (n ** (1 / 3)) * 0.05
    pos = rng.random((n, 3)) * L
    rad = 0.01 * np.exp(rng.uniform(0, np.log(ratio), n))  # log-uniform in [r, ratio r]
    rad[0] = 0.01 * ratio
    rad[1] = 0.01
    return pos, rad, np.zeros(3), L, np.asarray(periodic)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("ratio, periodic", [(1.0, (False, False, False)), (3.0, (True, False, True)),
                                             (10.0, (False, False, False)), (10.0, (True, True, True))])
def test_cell_list_equals_brute_force(seed, ratio, periodic):
    pos, rad, lo, L, per = _random_system(seed, 400, ratio, periodic)
    L = np.maximum(L, 2.2 * (2 * rad.max() + 0.004))  # periodic boxes >= 2 (d_max + skin)
    for skin in (0.0, 0.004):
        i, j = pair_list(pos, rad, lo, L, per, skin)
        bi, bj = brute_force_pairs(pos, rad, lo, L, per, skin)
        assert len(i) > 0
        assert np.array_equal(i, bi) and np.array_equal(j, bj)


def test_few_cells_per_periodic_axis_counts_every_pair_once():
    # 2 cells along a periodic axis: offsets -1 and +1 are the same cell
    pos, rad, lo, L, per = _random_system(3, 200, 2.0, (True, True, True))
    L = np.full(3, 2.0 * (2 * rad.max()) * 1.05)
    i, j = pair_list(pos % L, rad, lo, L, per, 0.0)
    bi, bj = brute_force_pairs(pos % L, rad, lo, L, per, 0.0)
    assert np.array_equal(i, bi) and np.array_equal(j, bj)


def test_random_polydisperse_packing_neighbours():
    p = random_loose(1500, 6e-3, periodic=(True, False, False), seed=4)
    i, j = pair_list(p.positions, p.radii, p.box_lo, p.box_hi, p.periodic, 1e-3)
    bi, bj = brute_force_pairs(p.positions, p.radii, p.box_lo, p.box_hi, p.periodic, 1e-3)
    assert np.array_equal(i, bi) and np.array_equal(j, bj)
    # a loose packing has no overlaps
    assert pair_list(p.positions, p.radii, p.box_lo, p.box_hi, p.periodic, 0.0)[0].size == 0


def test_small_periodic_box_is_rejected():
    with pytest.raises(ValueError, match="periodic box edge along x"):
        pair_list(np.zeros((1, 3)), [1.0], [0, 0, 0], [3.0, 10, 10], [True, False, False])


@pytest.mark.parametrize("skin_factor", [0.1, 3.0])
def test_one_pass_build_equals_brute_force_also_where_a_chunk_overflows(skin_factor):
    # the one-pass build (round 12) writes each chunk of PAIR_CHUNK particles into PAIR_ROOM candidates per
    # particle; skin 0.1 d fits (the copy), skin 3 d overflows every chunk (its rows searched again)
    from dem import neighbours as nb

    p = random_loose(1000, 6e-3, diameter_std=0.25, solid_fraction=0.35, periodic=(True, False, True), seed=2)
    L = p.box_hi - p.box_lo
    skin = skin_factor * 6e-3
    if skin_factor > 1:
        L = np.maximum(L, 2.05 * (2 * p.radii.max() + skin))
    pos = p.box_lo + np.mod(p.positions - p.box_lo, L)
    ptr, nbr = nb.build_pairs(np.ascontiguousarray(pos), p.radii, p.box_lo, L, np.asarray(p.periodic), skin)
    per_chunk = np.diff(ptr[np.minimum(np.arange(0, p.n + nb.PAIR_CHUNK, nb.PAIR_CHUNK), p.n)])
    fits = per_chunk.max() <= nb.PAIR_CHUNK * nb.PAIR_ROOM
    assert fits == (skin_factor < 1)  # both paths are exercised
    bi, bj = brute_force_pairs(pos, p.radii, p.box_lo, p.box_lo + L, p.periodic, skin)
    assert np.array_equal(np.repeat(np.arange(p.n), np.diff(ptr)), bi) and np.array_equal(nbr, bj)
