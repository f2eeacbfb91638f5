"""RVEs compressed under a stress ratio sigma_h / sigma_v (``SweepSpec.stress_ratio``): the spec, the target tensor,
the measured stress of a random RVE, and a simple cubic lattice whose anisotropic ETC is exact."""
from __future__ import annotations

import numpy as np
import pytest

from upscale.point import target_stress
from upscale.spec import SweepSpec
from upscale.sweep import run_sweep
from upscale.table import load_table


@pytest.mark.parametrize("bad, msg", [
    ({"stress_ratio": 0.0}, r"stress_ratio must be a finite number > 0"),
    ({"stress_ratio": -0.5}, r"stress_ratio must be a finite number > 0"),
    ({"stress_ratio": float("inf")}, r"stress_ratio must be a finite number > 0"),
    ({"stress_ratio": True}, r"stress_ratio must be a finite number > 0"),
    ({"stress_ratio": "0.75"}, r"stress_ratio must be a finite number > 0"),
    ({"stress_ratio": 0.75, "point": "synthetic"}, r"stress_ratio = 0.75 needs point = \"dem\""),
    ({"stress_ratio": 0.75, "packing": [{"kind": "deposit"}]}, r"does not apply to the deposit packing 'deposit'"),
])
def test_bad_stress_ratio_is_a_one_line_error(bad, msg):
    with pytest.raises(ValueError, match=msg) as exc:
        SweepSpec.from_mapping(bad)
    assert "\n" not in str(exc.value)


def test_target_tensor_has_the_mean_and_the_ratio():
    assert target_stress(2500.0) == 2500.0 and isinstance(target_stress(2500.0, 1.0), float)
    for r in (0.3, 0.75, 2.0):
        t = target_stress(2500.0, r)
        assert t.shape == (3,) and t[0] == t[1]
        assert np.mean(t) == pytest.approx(2500.0, rel=1e-14) and t[0] / t[2] == pytest.approx(r, rel=1e-14)


def test_the_packings_do_not_depend_on_the_ratio():
    """The seeds leave the ratio out: a sweep at another ratio compresses the same packings (paired RVEs)."""
    a = SweepSpec.from_mapping({"stress": [1e3, 1e4], "packing": ["random", "sc"], "replicates": 2})
    b = a.replace(stress_ratio=0.75)
    assert [L.seed for L in a.ladders()] == [L.seed for L in b.ladders()]
    assert b.task(b.ladders()[0])["stress_ratio"] == 0.75 and a.task(a.ladders()[0])["stress_ratio"] == 1.0


def _sweep(tmp_path, name, **kw):
    spec = {"name": name, "point": "dem", "replicates": 1, "periodic": [True, True, True],
            "thermal": {"bc": "periodic", "directions": "xyz"}}
    spec.update(kw)
    rep = run_sweep(spec, tmp_path / name, executor="serial", progress=False)
    assert rep.n_failed == 0, rep.failures
    return load_table(rep.table)


def test_random_rve_holds_the_requested_ratio(tmp_path):
    """A periodic random RVE under (r, r, 1): its measured (Love-Weber) stress has sigma_xx / sigma_zz = r and
    sigma_yy / sigma_zz = r, and the mean the rung's stress, within the servo's stress_tol on every axis (the
    static criterion: each axis within stress_tol of its target)."""
    tol = 2e-3
    r = 0.6
    t = _sweep(tmp_path, "rand", stress=[2000.0], stress_ratio=r, n_particles=120, mechanics_effects=["friction"],
               material=[{"preset": "zhang2011", "youngs_modulus": 5.0e6}], compression={"stress_tol": tol})
    st = np.asarray(t.rves["stress"], float)[0]
    sv = 3.0 * 2000.0 / (1.0 + 2.0 * r)
    np.testing.assert_allclose(np.diag(st), [r * sv, r * sv, sv], rtol=tol * 1.01)
    assert abs(st[0, 0] / st[2, 2] / r - 1.0) <= 2.0 * tol * 1.01
    assert float(t.rves["mean_stress"][0]) == pytest.approx(2000.0, rel=tol * 1.01)
    K = np.asarray(t.rves["K"], float)[0]
    assert K[2, 2] > 0.5 * (K[0, 0] + K[1, 1])  # the loaded axis conducts more


def test_sc_lattice_under_a_ratio_is_exact(tmp_path):
    """A periodic simple cubic lattice under (r, r, 1) sigma_v, smooth Hertz contacts: each axis is a chain of
    contacts h_a = 2 k a_a, a_a = (3 F_a r_e / 4 E_e)^(1/3), F_a = sigma_aa L_b L_c (L the lattice spacings), so
    K_aa = h_a L_a / (L_b L_c) and K_xx / K_zz = (F_x / F_z)^(1/3) (L_x / L_z)^2 exactly, the off-diagonal terms 0;
    here from the measured stress and cell, and r^(1/3) up to the lattice's O(overlap / d) strain."""
    r = 0.4
    t = _sweep(tmp_path, "sc", stress=[1e5], stress_ratio=r, packing=["sc"], n_particles=27, mechanics_effects=[],
               compression={"stress_tol": 1e-6, "unbalanced_force_tol": 1e-6})
    st = np.asarray(t.rves["stress"], float)[0]
    K = np.asarray(t.rves["K"], float)[0]
    assert st[0, 0] / st[2, 2] == pytest.approx(r, rel=3e-6)
    assert st[1, 1] / st[2, 2] == pytest.approx(r, rel=3e-6)
    # the spacings from the stress: F_a = sigma_aa L_b L_c; the cell strain is not recorded, so bound it: the
    # overlaps at 0.1 MPa on zhang2011 spheres are < 1e-4 d, L_x / L_z = 1 within that
    Fx_over_Fz = st[0, 0] / st[2, 2]
    assert K[0, 0] / K[2, 2] == pytest.approx(Fx_over_Fz ** (1.0 / 3.0), rel=5e-4)
    assert K[1, 1] / K[2, 2] == pytest.approx(Fx_over_Fz ** (1.0 / 3.0), rel=5e-4)
    off = K - np.diag(np.diag(K))
    assert np.max(np.abs(off)) < 1e-9 * K[2, 2]
