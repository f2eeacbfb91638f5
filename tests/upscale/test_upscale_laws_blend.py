"""The blend law (upscale.laws.BlendLaw): exact limits, continuity (of K and of dK/d ln sigma), the midpoint, each
law evaluated only where it weighs, the JSON round trip, its validation."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from upscale.laws import BlendLaw, ConstantLaw, LAW_FORMS, LawRangeWarning, PowerLaw, law_from_dict, load_law

LO, HI = 450.0, 2000.0


def power(C, m, stress_range, porosity_range, A=(1.0, 1.0, 1.0, 0.0, 0.0, 0.0), label="b"):
    return PowerLaw([{"label": label, "porosity": float(np.mean(porosity_range)), "porosity_range": list(porosity_range),
                      "C": C, "m": m, "A": list(A), "stress_range": list(stress_range)}])


@pytest.fixture
def laws():
    low = power(0.6, 0.30, (300.0, 2800.0), (0.40, 0.43), A=(0.95, 0.95, 1.10, 0.0, 0.0, 0.0), label="deposit")
    high = power(0.3, 0.40, (300.0, 2800.0), (0.38, 0.42), label="random")
    return low, high, BlendLaw(low, high, LO, HI)


def test_exact_limits_outside_the_band(laws):
    low, high, b = laws
    s_lo = np.array([300.0, 400.0, LO])
    s_hi = np.array([HI, 2500.0, 2800.0])
    np.testing.assert_array_equal(b.K(s_lo, 0.41), low.K(s_lo, 0.41))  # bit for bit: weight exactly 0
    np.testing.assert_array_equal(b.K(s_hi, 0.41), high.K(s_hi, 0.41))
    np.testing.assert_array_equal(b.weight([1.0, LO, HI, 1e9]), [0.0, 0.0, 1.0, 1.0])


def test_midpoint_is_the_mean_of_the_two_laws(laws):
    low, high, b = laws
    mid = math.sqrt(LO * HI)
    assert float(b.weight(mid)) == pytest.approx(0.5, abs=1e-14)
    np.testing.assert_allclose(b.K(mid, 0.41), 0.5 * (low.K(mid, 0.41) + high.K(mid, 0.41)), rtol=1e-13)
    # a quarter of the way in log sigma: the smoothstep 3t^2 - 2t^3 = 5/32
    q = LO * (HI / LO) ** 0.25
    w = 5.0 / 32.0
    np.testing.assert_allclose(b.K(q, 0.41), (1 - w) * low.K(q, 0.41) + w * high.K(q, 0.41), rtol=1e-13)


def test_continuous_with_a_continuous_slope_at_both_ends(laws):
    low, high, b = laws
    for s0, inner in ((LO, low), (HI, high)):
        for eps in (1e-4, 1e-6):
            up, dn = s0 * math.exp(eps), s0 * math.exp(-eps)
            kb = b.k(np.array([dn, up]), 0.41)
            ki = inner.k(np.array([dn, up]), 0.41)
            # the jump across the end is O(eps^2) (the weight's slope vanishes there), the slope the inner law's
            assert np.max(np.abs(kb - ki)) < 10 * eps ** 2 * float(abs(low.k(s0, 0.41) - high.k(s0, 0.41))) + 1e-12
            slope_b = (kb[1] - kb[0]) / (2 * eps)
            slope_i = (ki[1] - ki[0]) / (2 * eps)
            assert slope_b == pytest.approx(slope_i, rel=1e-2)
    # and no jump anywhere inside: k(sigma) on a fine log grid moves by at most its local slope
    s = np.geomspace(300.0, 2800.0, 4001)
    k = b.k(s, 0.41)
    dk = np.abs(np.diff(k))
    assert np.max(dk) < 3 * np.max(np.abs(np.diff(high.k(s, 0.41))))


def test_weight_is_monotone_and_the_blend_lies_between(laws):
    low, high, b = laws
    s = np.geomspace(100.0, 5000.0, 500)
    w = b.weight(s)
    assert np.all(np.diff(w) >= 0) and w[0] == 0 and w[-1] == 1
    s = np.geomspace(300.0, 2800.0, 200)
    kl, kh, kb = low.k(s, 0.41), high.k(s, 0.41), b.k(s, 0.41)
    assert np.all(kb >= np.minimum(kl, kh) - 1e-12) and np.all(kb <= np.maximum(kl, kh) + 1e-12)
    assert np.all(np.linalg.eigvalsh(b.K(s, 0.41)) > 0)


def test_each_law_is_read_only_where_it_weighs():
    # the low law refuses stresses above 1 kPa, the high one below 500 Pa: outside the band neither is asked
    low = power(0.6, 0.3, (100.0, 1000.0), (0.40, 0.43))
    high = power(0.3, 0.4, (500.0, 5000.0), (0.38, 0.42))
    b = BlendLaw(low, high, 500.0, 1000.0)
    k = b.k(np.array([150.0, 700.0, 4000.0]), 0.41)
    assert k[0] == pytest.approx(float(low.k(150.0, 0.41)), rel=1e-15)
    assert k[2] == pytest.approx(float(high.k(4000.0, 0.41)), rel=1e-15)
    with pytest.raises(ValueError, match="outside the validity range"):
        b.k(5e4, 0.41)  # the high law's own error, not the blend's
    # clamp='porosity' (a power law extrapolates in stress) goes to both
    assert b.extrapolates_stress
    with pytest.warns(LawRangeWarning, match="extrapolated"):
        assert float(b.k(50.0, 0.41, clamp="porosity")) == pytest.approx(0.6 * 50.0 ** 0.3, rel=1e-12)


def test_spread_blends_with_the_same_weight(laws):
    _, _, b = laws
    s = np.array([300.0, math.sqrt(LO * HI), 2500.0])
    out = b.blend(s, [0.3, 0.3, np.nan], [np.nan, 0.1, 0.1])  # the unread side may be NaN
    np.testing.assert_allclose(out, [0.3, 0.2, 0.1], rtol=1e-14)


def test_clip_takes_the_governing_laws_band(laws):
    _, _, b = laws
    s, p = b.clip(np.array([100.0, 400.0, 2500.0, 1e5]), np.array([0.30, 0.50, 0.50, 0.30]))
    np.testing.assert_allclose(s, [300.0, 400.0, 2500.0, 2800.0])
    np.testing.assert_allclose(p, [0.40, 0.43, 0.42, 0.38])  # low band 0.40-0.43 below the middle, high 0.38-0.42
    assert b.validity == {"stress": (300.0, 2800.0), "porosity": (0.38, 0.43)}


def test_json_round_trip(laws, tmp_path):
    _, _, b = laws
    b.save(tmp_path / "blend.json")
    d = json.loads((tmp_path / "blend.json").read_text())
    assert d["form"] == "blend" and d["low"]["form"] == "power" and d["stress_lo"] == LO
    back = load_law(tmp_path / "blend.json")
    assert isinstance(back, BlendLaw) and isinstance(back, LAW_FORMS["blend"])
    s = np.geomspace(300.0, 2800.0, 50)
    np.testing.assert_array_equal(back.K(s, 0.41), b.K(s, 0.41))
    assert back.to_dict() == b.to_dict()
    assert "blend law" in back.describe()


def test_constant_laws_blend_in_closed_form():
    b = law_from_dict({"form": "blend", "stress_lo": 10.0, "stress_hi": 1000.0,
                       "low": {"form": "constant", "k": 2.0}, "high": {"form": "constant", "k": 4.0}})
    assert float(b.k(100.0, 0.4)) == pytest.approx(3.0, rel=1e-14)  # the geometric mean: w = 1/2
    assert float(b.k(5.0, 0.4)) == 2.0 and float(b.k(1e4, 0.4)) == 4.0
    # clamp goes only to laws that take it (a constant law has no range); clamp="porosity" needs two power laws
    assert float(b.k(100.0, 0.4, clamp=True)) == pytest.approx(3.0, rel=1e-14)
    assert not b.extrapolates_stress
    with pytest.raises(ValueError, match="cannot extrapolate in stress"):
        b.k(100.0, 0.4, clamp="porosity")


@pytest.mark.parametrize("d, word", [
    ({"stress_lo": 100.0, "stress_hi": 100.0}, "must be below"),
    ({"stress_lo": -1.0}, "finite stress > 0"),
    ({"stress_hi": float("nan")}, "NaN or infinite"),
    ({"low": 3.0}, "must be a law's table"),
    ({"low": {"form": "cubic"}}, "unknown law form"),
    ({"extra": 1}, "extra"),
])
def test_bad_blends_are_refused(d, word):
    base = {"form": "blend", "stress_lo": 100.0, "stress_hi": 1000.0,
            "low": {"form": "constant", "k": 2.0}, "high": {"form": "constant", "k": 4.0}}
    with pytest.raises(ValueError, match=word):
        law_from_dict({**base, **d})
    with pytest.raises(ValueError, match="is missing"):
        law_from_dict({"form": "blend", "stress_lo": 1.0, "stress_hi": 2.0, "low": {"form": "constant", "k": 1.0}})


def test_laws_of_different_variables_are_refused():
    class GasLaw(ConstantLaw):
        variables = ("stress", "porosity", "gas_pressure")

    with pytest.raises(ValueError, match="different arguments"):
        BlendLaw(ConstantLaw(1.0), GasLaw(2.0), 1.0, 2.0)
