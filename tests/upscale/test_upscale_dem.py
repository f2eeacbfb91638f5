"""Sweeps of real DEM RVEs: the stress exponent of the ETC (Hertz: a ∝ F^(1/3); Eq. 16: R_s ∝ 1/F)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from upscale.laws import PowerLaw
from upscale.laws.power import fit_power
from upscale.sweep import run_sweep
from upscale.table import load_table


def _sweep(tmp_path, name, **kw):
    spec = {"name": name, "point": "dem", "replicates": 1, "mechanics_effects": [],
            "thermal": {"directions": "xyz"}}
    spec.update(kw)
    rep = run_sweep(spec, tmp_path / name, executor="serial", progress=False)
    assert rep.n_failed == 0, rep.failures
    return load_table(rep.table)


def test_sc_lattice_smooth_contacts_give_m_one_third(tmp_path):
    t = _sweep(tmp_path, "sc-smooth", stress=[1e5, 1e6, 1e7], packing=["sc"], n_particles=27,
               compression={"stress_tol": 1e-6, "unbalanced_force_tol": 1e-6})
    law = PowerLaw.fit(t)
    m = law.exponents["sc"]
    # Hertz: every conductance is 2 k a with a ∝ (F r)^(1/3) and F = sigma x (cell face), so
    # k ∝ sigma^(1/3) a_cell^(-1/3): exactly 1/3 up to the shrinking of the cell under load (finite
    # strain, O(overlap/d)) and the servo's stress tolerance. Bound the deviation by a third of the
    # measured linear strain between the lowest and highest stress plus 5e-4 (the servo holds 1e-6 here).
    sf = t.points["solid_fraction_mean"]
    strain = (sf.max() / sf.min()) ** (1.0 / 3.0) - 1.0
    print(f"SC smooth: m = {m:.6f} (1/3 + {m - 1 / 3:.2e}), linear strain 0.1-10 MPa {strain:.2e}")
    assert 0 < strain < 0.02
    assert abs(m - 1.0 / 3.0) <= strain / 3.0 + 5e-4, (m, strain)
    assert law.quality["sc"]["r2"] > 1 - 1e-6
    # the lattice is isotropic: K = k I
    K = t.points["K_mean"]
    np.testing.assert_allclose(K, t.points["k_mean"][:, None, None] * np.eye(3), rtol=1e-6,
                               atol=1e-6 * t.points["k_mean"].max())


def test_sc_lattice_rough_contacts_raise_m_towards_one_at_low_stress(tmp_path):
    # rough and hard enough that R_s (Eq. 16, ∝ 1/F) dominates the Hertz resistance (∝ F^(-1/3)) at 1 kPa
    # the fit below is against the target stress, so the servo must hold it far tighter than the
    # default stress_tol (2e-3; R_s ∝ 1/F passes a stress error straight into k)
    t = _sweep(tmp_path, "sc-rough", stress=[1e3, 1e4, 1e5], packing=["sc"], n_particles=27,
               roughness=[1e-6], hardness=[2e9], thermal_effects=["contact-conduction", "rough-contact"],
               compression={"stress_tol": 1e-6, "unbalanced_force_tol": 1e-6})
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
               n_particles=150, replicates=4, mechanics_effects=["friction"], compression={"max_steps": 300_000})
    rv = t.rves
    m_rep = []
    for lad in dict.fromkeys(rv["ladder"].tolist()):
        sel = rv["ladder"] == lad
        if sel.sum() == 3 and np.all(rv["converged"][sel] == 1):  # static at every stress
            m_rep.append(fit_power(t.points["target_stress"][rv["point"][sel]], rv["k"][sel])["m"])
    m_rep = np.array(m_rep)
    assert len(m_rep) >= 2, "fewer than two replicate ladders reached a static state"
    sem = m_rep.std(ddof=1) / math.sqrt(len(m_rep))
    print(f"random smooth (N=150, mu=0.3): m per converged replicate {m_rep.round(4).tolist()}, "
          f"mean {m_rep.mean():.4f} ± {m_rep.std(ddof=1):.2g} (std); coordination "
          f"{t.points['coordination_mean'].round(3).tolist()}")
    # the coordination number grows with stress, so m >= 1/3 (within the replicate spread) ...
    assert np.all(np.diff(t.points["coordination_mean"]) > 0)
    assert m_rep.mean() >= 1.0 / 3.0 - 3 * sem
    # ... but only a little: well below the rough-contact values
    assert m_rep.mean() < 0.5
