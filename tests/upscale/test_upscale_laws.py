"""Laws against tables with known answers: recovery of the synthetic laws, interpolation exactness, ranges."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from upscale.laws import (ConductivityLaw, ConstantLaw, InterpLaw, LAW_FORMS, LawRangeWarning, PowerLaw, SeriesLaw,
                          fit_law, load_law)
from upscale.laws._branches import Branch, BranchSet, sym6, unsym6

C, M = 0.05, 1.0 / 3.0


def test_power_law_recovers_k_equals_C_sigma_to_the_third(make_table):
    t = make_table(synthetic={"noise": 0.0})
    law = PowerLaw.fit(t)
    assert set(law.exponents) == {"random-mu0", "random-mu0.5"}
    for p in law.params:
        ip = 0 if p["label"] == "random-mu0" else 1
        assert abs(p["m"] - M) < 1e-6
        assert p["C"] == pytest.approx(C / (1 + 0.5 * ip), rel=1e-6)
        q = law.quality[p["label"]]
        assert q["r2"] == pytest.approx(1.0, abs=1e-12)
        assert np.max(np.abs(q["residuals"])) < 1e-9
        assert len(q["m_replicates"]) == 3 and abs(q["m_replicate_mean"] - M) < 1e-6
    # at a branch's mean porosity the law is that branch's power law
    p0 = law.params[1]
    s = np.geomspace(1e4, 1e7, 7)
    np.testing.assert_allclose(law.k(s, p0["porosity"]), p0["C"] * s ** p0["m"], rtol=1e-9)


def test_power_law_with_noise_reports_exponent_spread(make_table):
    t = make_table(synthetic={"noise": 0.05, "m": 0.5})
    law = PowerLaw.fit(t)
    for label, q in law.quality.items():
        # m agrees with the truth within a few replicate standard errors, and the spread is real
        se = q["m_replicate_std"] / np.sqrt(len(q["m_replicates"]))
        assert q["m_replicate_std"] > 0
        assert abs(law.exponents[label] - 0.5) < 5 * se + 1e-3
        assert 0.98 < q["r2"] <= 1.0


def test_series_law_recovers_G0_and_G1(make_table):
    d = [2e-3, 3e-3, 4e-3, 6e-3]
    G0, G1 = 20.0, 1.0e5
    t = make_table(diameter=d, replicates=2, synthetic={"form": "series", "G0": G0, "G1": G1,
                                                        "reference_diameter": 6e-3})
    law = SeriesLaw.fit(t)
    assert law.reference_diameter == 6e-3 and law.validity["diameter"] == (2e-3, 6e-3)
    for label, rows in law.quality.items():
        ip = 0 if label == "random-mu0" else 1
        for q in rows:
            s = q["stress"]
            assert q["G0"] == pytest.approx((1 + 0.5 * ip) * G0 * s ** (-1 / 3), rel=1e-6)
            assert q["G1"] == pytest.approx((1 + 0.5 * ip) * G1 / s, rel=1e-6)
            assert q["r2"] == pytest.approx(1.0, abs=1e-9)
    # evaluation at a grid point and diameter reproduces the data; n = d_ref / d
    i = int(np.flatnonzero((t.points["diameter"] == 3e-3) & (t.points["index"][:, 0] == 2)
                           & (t.points["packing"] == "random-mu0"))[0])
    k = law.k(t.points["target_stress"][i], t.points["porosity_mean"][i], diameter=3e-3)
    assert k == pytest.approx(t.points["k_mean"][i], rel=1e-9)
    with pytest.raises(ValueError, match="diameter 0.01 m is outside"):
        law.K(t.points["target_stress"][i], t.points["porosity_mean"][i], diameter=1e-2)
    # several diameters at once, vectorised
    K = law.K(t.points["target_stress"][i], t.points["porosity_mean"][i], diameter=np.array([2e-3, 4e-3, 6e-3]))
    assert K.shape == (3, 3, 3)
    assert np.all(np.diff(np.trace(K, axis1=1, axis2=2)) > 0)  # bigger particles conduct better (G1 > 0)


def test_series_fit_needs_several_diameters(make_table):
    with pytest.raises(ValueError, match="at least two diameters"):
        SeriesLaw.fit(make_table())


def test_interp_reproduces_grid_values_exactly(make_table):
    t = make_table()
    law = InterpLaw.fit(t)
    K = law.K(t.points["target_stress"], t.points["porosity_mean"])
    np.testing.assert_allclose(K, unsym6(sym6(t.points["K_mean"])), rtol=1e-13, atol=0)


def test_interp_is_monotone_between_knots_along_stress_and_porosity(make_table):
    t = make_table(synthetic={"noise": 0.0})
    law = InterpLaw.fit(t)
    b = law.branches
    s = np.geomspace(1e4, 1e7, 301)
    # along a branch (its own porosity curve) k increases with stress, like the data
    for curve in b.curves:
        phi_b = curve(np.log(s))[:, 0]
        k = law.k(s, phi_b)
        assert np.all(np.diff(k) > 0)
    # across porosity at fixed stress: linear between the branches, so monotone (k falls as phi rises here)
    Y = np.stack([c(np.log([3e5]))[0] for c in b.curves])
    phis = np.linspace(Y[:, 0].min(), Y[:, 0].max(), 50)
    k = law.k(3e5, phis)
    assert np.all(np.diff(k) < 0)
    np.testing.assert_allclose(np.diff(k, 2), 0.0, atol=1e-12 * k.max())


def test_pchip_does_not_overshoot_non_monotone_data():
    s = np.array([1e4, 1e5, 1e6, 1e7])
    v = np.array([1.0, 2.0, 2.0, 1.5])  # rise, plateau, fall
    bs = BranchSet([Branch("b", s, np.full(4, 0.4), np.column_stack([v] * 6))])
    q = np.geomspace(1e4, 1e7, 400)
    y = bs.evaluate(q, 0.4)[:, 0]
    lq = np.log10(q)
    seg = np.clip(np.searchsorted(np.log10(s), lq, side="right") - 1, 0, 2)
    lo = np.minimum(v[seg], v[seg + 1]) - 1e-12
    hi = np.maximum(v[seg], v[seg + 1]) + 1e-12
    assert np.all((y >= lo) & (y <= hi))
    plateau = (q > 1e5) & (q < 1e6)
    np.testing.assert_allclose(y[plateau], 2.0, rtol=1e-12)


def test_out_of_range_raises_or_clamps_with_warning(make_table):
    law = InterpLaw.fit(make_table())
    with pytest.raises(ValueError, match=r"stress 2e\+07 Pa is outside the validity range \[10000, 1e\+07\] Pa"):
        law.K(2e7, 0.35)
    with pytest.raises(ValueError, match="porosity 0.9 at stress"):
        law.K(1e5, 0.9)
    with pytest.warns(LawRangeWarning, match="clamped"):
        K = law.K(2e7, 0.35, clamp=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LawRangeWarning)
        edge = law.K(1e7, np.clip(0.35, *law.validity["porosity"]), clamp=True)
    assert np.all(np.isfinite(K)) and np.allclose(K, edge)
    # clip() moves queries into the stress-dependent band; the law then accepts them without warning
    s_c, p_c = law.clip([2e7, 1e5, 3e3], [0.35, 0.9, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert law.K(s_c, p_c).shape == (3, 3, 3)
    with pytest.warns(LawRangeWarning):
        clamped = law.K([2e7, 1e5, 3e3], [0.35, 0.9, 0.0], clamp=True)
    np.testing.assert_array_equal(law.K(s_c, p_c), clamped)
    p = PowerLaw.fit(make_table())
    with pytest.raises(ValueError, match="power law: stress 1 Pa is outside"):
        p.k(1.0, p.params[0]["porosity"])


def test_power_law_extrapolates_in_stress_with_clamp_porosity(make_table):
    """clamp="porosity": the power law continues k = C sigma^m past its end rungs (exactly its own formula) and
    clips the porosity; the interp and series forms refuse it (their stress dependence is not a formula)."""
    p = PowerLaw.fit(make_table())
    b = p.params[0]
    lo, hi = p.validity["stress"]
    A = unsym6(np.asarray(b["A"], float))
    for s in (0.1 * lo, 10.0 * hi):
        with pytest.warns(LawRangeWarning, match="extrapolated"):
            K = p.K(s, b["porosity"], clamp="porosity")
        np.testing.assert_allclose(K, b["C"] * s ** b["m"] * A, rtol=1e-12)
    with pytest.warns(LawRangeWarning):
        K_far = p.K(0.1 * lo, 0.99, clamp="porosity")  # porosity clipped into the band, stress not
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LawRangeWarning)
        np.testing.assert_allclose(K_far, p.K(0.1 * lo, p.validity["porosity"][1], clamp="porosity"), rtol=1e-12)
    with pytest.raises(ValueError, match="stress must be > 0"):
        p.K(0.0, b["porosity"], clamp="porosity")
    with pytest.raises(ValueError, match="cannot extrapolate in stress"):
        InterpLaw.fit(make_table()).K(1e5, 0.35, clamp="porosity")


@pytest.mark.parametrize("form", ["interp", "power", "series"])
def test_save_load_round_trip_and_vectorised_shapes(make_table, tmp_path, form):
    t = make_table(diameter=[4e-3, 6e-3], synthetic={"form": "series" if form == "series" else "power",
                                                      "noise": 0.01})
    sel = {} if form == "series" else {"diameter": 6e-3}
    law = fit_law(t, form, sel)
    assert isinstance(law, ConductivityLaw) and isinstance(law, LAW_FORMS[form])
    law.save(tmp_path / "law.json")
    back = load_law(tmp_path / "law.json")
    assert type(back) is type(law) and back.validity == law.validity
    lo, hi = law.validity["stress"]
    s = np.geomspace(lo, hi, 12).reshape(3, 4)
    p0, p1 = law.validity["porosity"]
    p = np.full((3, 4), 0.5 * (p0 + p1)) if form == "power" else None
    if p is None:  # the interp/series porosity band depends on the stress: stay on branch 0
        p = np.stack([law.branches.curves[0](np.log(row))[:, 0] for row in s])
    K = law.K(s, p)
    assert K.shape == (3, 4, 3, 3)
    np.testing.assert_array_equal(back.K(s, p), K)
    np.testing.assert_allclose(law.k(s, p), np.trace(K, axis1=-2, axis2=-1) / 3)
    np.testing.assert_allclose(K, np.swapaxes(K, -1, -2))


def test_selection_is_required_when_other_axes_vary(make_table):
    t = make_table(diameter=[4e-3, 6e-3])
    with pytest.raises(ValueError, match="several diameter values"):
        InterpLaw.fit(t)
    with pytest.raises(ValueError, match="diameter=0.005 is not in the table"):
        InterpLaw.fit(t, {"diameter": 5e-3})


def test_constant_law_save_load(tmp_path):
    law = ConstantLaw(2.5)
    law.save(tmp_path / "c.json")
    back = load_law(tmp_path / "c.json")
    np.testing.assert_array_equal(back.K([1e5, 1e6], 0.4), law.K([1e5, 1e6], 0.4))


def test_load_law_errors(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_law(tmp_path / "nope.json")
    (tmp_path / "x.json").write_text('{"form": "spline"}')
    with pytest.raises(ValueError, match="unknown law form 'spline'"):
        load_law(tmp_path / "x.json")


def test_power_law_of_one_replicate_saves_undefined_spread_as_null(make_table, tmp_path):
    """One replicate has no exponent spread: it is saved as null and shown as n/a, not refused as NaN."""
    law = PowerLaw.fit(make_table(replicates=1))
    assert any(not np.isfinite(q["m_replicate_std"]) for q in law.quality.values())
    law.save(tmp_path / "law.json")
    back = load_law(tmp_path / "law.json")
    assert all(q["m_replicate_std"] is None for q in back.quality.values())
    assert "n/a" in back.describe()
    np.testing.assert_array_equal(back.exponents["random-mu0"], law.exponents["random-mu0"])


def test_power_law_porosity_at_stress_recovers_the_branches_compaction(make_table, tmp_path):
    """The synthetic branches compact as phi_b = 0.36 + 0.03 b - 0.005 log10 sigma: the fitted porosity lines are
    exact, a query at (sigma, phi_b(sigma)) is branch b's power law, halfway between the branches' porosities at
    that stress log C is halfway, and a law saved with the lines loads with them."""
    t = make_table(synthetic={"noise": 0.0})
    law = PowerLaw.fit(t, porosity_at_stress=True)
    old = PowerLaw.fit(t)
    assert law.porosity_at_stress and not old.porosity_at_stress
    for p in law.params:
        b = 0 if p["label"] == "random-mu0" else 1
        assert p["porosity_fit"]["intercept"] == pytest.approx(0.36 + 0.03 * b, abs=1e-12)
        assert p["porosity_fit"]["slope"] == pytest.approx(-0.005 / np.log(10.0), abs=1e-12)
    s = np.geomspace(1e4, 1e7, 7)
    phi = lambda b: 0.36 + 0.03 * b - 0.005 * np.log10(s)  # noqa: E731
    for p in law.params:
        b = 0 if p["label"] == "random-mu0" else 1
        np.testing.assert_allclose(law.k(s, phi(b)), p["C"] * s ** p["m"], rtol=1e-9)
    p0, p1 = law.params
    mid = law.k(s, 0.5 * (phi(0) + phi(1)))
    np.testing.assert_allclose(mid, np.sqrt(p0["C"] * p1["C"]) * s ** (0.5 * (p0["m"] + p1["m"])), rtol=1e-9)
    # the old form interpolates on the mean porosities: at the dense branch's porosity at 1e7 Pa (below its mean)
    # it clamps; the new one is that branch exactly
    with pytest.raises(ValueError, match="outside the branches' porosities there"):
        law.k(np.array([1e4]), np.array([0.36 + 0.03 - 0.005 * 4 + 0.001]))
    assert law.validity["porosity"] == pytest.approx((0.36 - 0.005 * 7, 0.39 - 0.005 * 4), abs=1e-12)
    s_c, p_c = law.clip(np.array([1e4, 1e7]), np.array([0.5, 0.0]))
    np.testing.assert_allclose(p_c, [0.39 - 0.02, 0.36 - 0.035], atol=1e-12)
    law.save(tmp_path / "law.json")
    back = load_law(tmp_path / "law.json")
    assert back.porosity_at_stress
    np.testing.assert_allclose(back.K(s, phi(1)), law.K(s, phi(1)), rtol=0, atol=0)
    # a law file without the lines (an old one) evaluates as before
    d = law.to_dict()
    for p in d["params"]:
        p.pop("porosity_fit")
    plain = PowerLaw.from_dict(d)
    assert not plain.porosity_at_stress
    np.testing.assert_allclose(plain.K(s, p1["porosity"]), old.K(s, p1["porosity"]), rtol=1e-12)
    d["params"][0]["porosity_fit"] = {"intercept": 0.4, "slope": 0.0}
    with pytest.raises(ValueError, match="every branch has a porosity_fit"):
        PowerLaw.from_dict(d)
