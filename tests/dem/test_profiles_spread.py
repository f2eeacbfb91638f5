"""The spread's statistics of dem.profiles (issue 13): what an exact model scores against one bed's bins.

The checks simulate beds whose sub-column bin means are independent normal draws about a known profile, so
the exact model (that profile) and a biased one are known; the functions' closed forms and Monte Carlo nulls
must reproduce what the simulation counts.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from dem.profiles import exact_model_fraction_within_spread, profile_chi2, spread_at_scale


def _beds(rng, beds, bins, groups, sigma=1.0):
    """(beds, bins, groups) sub-column bin means about the profile 0 (one bed: a row of bins)."""
    return rng.normal(0.0, sigma, size=(beds, bins, groups))


def test_exact_model_fraction_is_the_student_t_probability_and_matches_a_simulation():
    # P(|t_3| <= 2) = 2 F_t3(2) - 1 = 0.860674 (t-table), P(|t_15| <= 2) = 0.936055
    assert exact_model_fraction_within_spread(4) == pytest.approx(0.860674, abs=1e-6)
    assert exact_model_fraction_within_spread(4, 15) == pytest.approx(0.936055, abs=1e-6)
    rng = np.random.default_rng(1)
    cells = _beds(rng, 20000, 1, 4)[:, 0, :]
    mean = cells.mean(axis=1)
    spread = cells.std(axis=1, ddof=1)
    # the exact model (0) against each bed's cross-section mean, tolerance = that bed's spread
    assert np.mean(np.abs(mean) <= spread) == pytest.approx(exact_model_fraction_within_spread(4), abs=0.01)
    # 20 independent bins all within: 0.86^20 = 5 %
    assert exact_model_fraction_within_spread(4) ** 20 == pytest.approx(0.0497, abs=5e-4)


def test_the_fine_split_estimates_the_coarse_spread_with_more_degrees_of_freedom():
    rng = np.random.default_rng(2)
    fine = _beds(rng, 4000, 20, 16)                 # 4x4 cells, independent
    # the 2x2 sub-columns: 4 cells each (which 4 does not matter for independent cells)
    coarse = fine.reshape(4000, 20, 4, 4).mean(axis=3)
    s4 = coarse.std(axis=2, ddof=1)
    s16 = spread_at_scale(fine.std(axis=2, ddof=1), 16, 4)
    # the same spread: rms over bins and beds agree (true value 1/2 for both)
    assert np.sqrt(np.mean(s4 ** 2)) == pytest.approx(0.5, rel=0.01)
    assert np.sqrt(np.mean(s16 ** 2)) == pytest.approx(0.5, rel=0.01)
    # ... with less scatter: the relative std of a 3-dof estimate is ~0.42, of a 15-dof one ~0.18
    assert np.std(s4) / np.mean(s4) > 2.0 * np.std(s16) / np.mean(s16)
    # and the exact model's fraction within the fine estimate is P(|t_15| <= 2)
    mean = coarse.mean(axis=2)
    assert np.mean(np.abs(mean) <= s16) == pytest.approx(exact_model_fraction_within_spread(4, 15), abs=0.01)
    with pytest.raises(ValueError, match="must be an integer above groups"):
        spread_at_scale(s16, 4, 4)


def test_profile_chi2_value_and_its_null():
    c = profile_chi2(np.array([0.01, -0.02, 0.005]), np.full(3, 0.04), 16)  # se = 0.04 / 4 = 0.01
    assert c.chi2 == pytest.approx(1.0 + 4.0 + 0.25)
    assert c.bins == 3 and c.spread_dof == 15 and c.expected == pytest.approx(3 * 15 / 13)
    # NaN bins are left out
    assert profile_chi2(np.array([0.01, np.nan]), np.array([0.04, 0.04]), 16).bins == 1
    # a huge nu: the null is chi-square with n degrees of freedom
    for x in (10.0, 20.0, 35.0):
        n = 20
        d = np.full(n, math.sqrt(x / n)) * 0.01
        p = profile_chi2(d, np.full(n, 0.01 * math.sqrt(10001)), 10001).p_value
        assert p == pytest.approx(stats.chi2.sf(x, n), abs=0.005)
    with pytest.raises(ValueError, match="same shape"):
        profile_chi2(np.zeros(3), np.ones(2), 16)
    with pytest.raises(ValueError, match="at least one bin"):
        profile_chi2(np.full(2, np.nan), np.ones(2), 16)


def test_profile_chi2_p_value_is_uniform_for_an_exact_model_and_small_for_a_biased_one():
    rng = np.random.default_rng(3)
    beds = _beds(rng, 600, 20, 16)
    mean = beds.mean(axis=2)
    std = beds.std(axis=2, ddof=1)
    p_exact = np.array([profile_chi2(0.0 - mean[b], std[b], 16).p_value for b in range(600)])
    # uniform: 5 % below 0.05 (binomial std 0.9 %), half below 0.5
    assert np.mean(p_exact < 0.05) == pytest.approx(0.05, abs=0.025)
    assert np.mean(p_exact < 0.5) == pytest.approx(0.5, abs=0.06)
    # a model off by 2 standard errors in every bin (se = 1 / sqrt(16) = 0.25, offset 0.5) is rejected
    p_bias = np.array([profile_chi2(0.5 - mean[b], std[b], 16).p_value for b in range(100)])
    assert np.mean(p_bias < 0.01) > 0.95
