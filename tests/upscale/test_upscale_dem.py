"""Sweeps of real DEM RVEs: the stress exponent of the ETC (Hertz: a ∝ F^(1/3); Eq. 16: R_s ∝ 1/F).

Run once ``dem.compress`` and ``dem.thermal`` are present; skipped otherwise.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

dem = pytest.importorskip("dem")
if not (hasattr(dem, "compress") and hasattr(dem, "random_loose")):
    pytest.skip("dem.compress / dem.random_loose have not landed yet", allow_module_level=True)
pytest.importorskip("dem.thermal")

from upscale.laws import PowerLaw  # noqa: E402
from upscale.laws.power import fit_power  # noqa: E402
from upscale.sweep import run_sweep  # noqa: E402
from upscale.table import load_table  # noqa: E402


def _sweep(tmp_path, name, **kw):
    spec = {"name": name, "point": "dem", "replicates": 1, "mechanics_effects": [],
            "thermal": {"directions": "xyz"}}
    spec.update(kw)
    rep = run_sweep(spec, tmp_path / name, executor="serial", progress=False)
    assert rep.n_failed == 0, rep.failures
    return load_table(rep.table)


def test_sc_lattice_smooth_contacts_give_m_one_third(tmp_path):
    t = _sweep(tmp_path, "sc-smooth", stress=[1e5, 1e6, 1e7], packing=["sc"], n_particles=27)
    law = PowerLaw.fit(t)
    m = law.exponents["sc"]
    # Hertz: every conductance 2 k a with a ∝ (F r)^(1/3) and F = sigma x (cell face) -> k ∝ sigma^(1/3)
    # exactly, up to the change of the cell size under load (finite strain, O(overlap/d)); bound the
    # deviation by the measured linear strain between the lowest and the highest stress.
    sf = t.points["solid_fraction_mean"]
    strain = (sf.max() / sf.min()) ** (1.0 / 3.0) - 1.0
    assert 0 < strain < 0.02
    assert abs(m - 1.0 / 3.0) <= strain, (m, strain)
    assert law.quality["sc"]["r2"] > 1 - 1e-6
    # the lattice is isotropic: K = k I
    K = t.points["K_mean"]
    np.testing.assert_allclose(K, t.points["k_mean"][:, None, None] * np.eye(3), rtol=1e-6,
                               atol=1e-6 * t.points["k_mean"].max())


def test_sc_lattice_rough_contacts_raise_m_towards_one_at_low_stress(tmp_path):
    # rough and hard enough that R_s (Eq. 16, ∝ 1/F) dominates the Hertz resistance (∝ F^(-1/3)) at 1 kPa
    t = _sweep(tmp_path, "sc-rough", stress=[1e3, 1e4, 1e5], packing=["sc"], n_particles=27,
               roughness=[1e-6], hardness=[2e9], thermal_effects=["contact-conduction", "rough-contact"])
    s, k = t.points["target_stress"], t.points["k_mean"]
    m_low = fit_power(s[:2], k[:2])["m"]
    m_high = fit_power(s[1:], k[1:])["m"]
    print(f"SC rough: local m = {m_low:.4f} (1-10 kPa), {m_high:.4f} (10-100 kPa)")
    # series of a Hertz part and a rough part: the local exponent lies in (1/3, 1) and grows as the
    # stress falls (the rough part takes over)
    assert 1.0 / 3.0 + 0.05 < m_high < m_low < 1.0, (m_low, m_high)
    # and the data are that series: 1/k = A sigma^(-1/3) + B sigma^(-1) with A, B > 0
    X = np.column_stack([s ** (-1.0 / 3.0), 1.0 / s])
    (A, B), *_ = np.linalg.lstsq(X, 1.0 / k, rcond=None)
    assert A > 0 and B > 0
    sf = t.points["solid_fraction_mean"]
    strain = (sf.max() / sf.min()) ** (1.0 / 3.0) - 1.0
    np.testing.assert_allclose(X @ [A, B], 1.0 / k, rtol=max(3 * strain, 1e-6))


@pytest.mark.slow
def test_random_smooth_packings_m_at_or_a_little_above_one_third(tmp_path):
    t = _sweep(tmp_path, "rnd-smooth", stress=[1e5, 1e6, 1e7], packing=[{"kind": "random", "friction": 0.3}],
               n_particles=150, replicates=3, mechanics_effects=["friction"])
    law = PowerLaw.fit(t)
    q = law.quality["random-mu0.3"]
    m_rep = np.array(q["m_replicates"])
    sem = m_rep.std(ddof=1) / math.sqrt(len(m_rep))
    print(f"random smooth: m = {law.exponents['random-mu0.3']:.4f}, per replicate {m_rep.round(4).tolist()}")
    # the coordination number grows with stress, so m >= 1/3 (within the replicate spread) ...
    assert m_rep.mean() >= 1.0 / 3.0 - 3 * sem - 1e-3
    # ... but only a little: far below the rough-contact values
    assert m_rep.mean() < 0.6
