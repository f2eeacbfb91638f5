"""[compare].law_blend = "deposit": its keys and their validation, the default sweep's key (it must not move), the
deposit sweep's table, and the windows' spread blended as the law is (no DEM here: tests/granetc/test_compare.py
runs it on the test bed)."""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from granetc.kinds import compare  # noqa: E402
from granetc.scene import scene_from_mapping  # noqa: E402
from granetc.scene.core import read_toml  # noqa: E402
from upscale import SweepSpec  # noqa: E402
from upscale.laws import BlendLaw, ConstantLaw  # noqa: E402

pytestmark = pytest.mark.dolfinx

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "compare.toml"
#: the fingerprint of the reference bed's default sweep (examples/compare.toml, seed 1) over 300-2800 Pa: the
#: key its cached law lives under (/tmp/*_cache/sweeps/72639877e35029bd-<settings>); a change to the default
#: sweep table moves it and re-makes every cached law
DEFAULT_FINGERPRINT = "72639877e35029bd"


def _example(**compare_changes):
    d = copy.deepcopy(read_toml(EXAMPLE))
    d["compare"] = {**d["compare"], **compare_changes}
    return scene_from_mapping(d, name="ex", base_dir=EXAMPLE.parent)


def _tables(sc):
    rng = (300.0, 2800.0)
    main = compare._sweep_table(sc.compare, sc.column, sc.material, sc.effects, rng, 1.0)
    dep = compare._blend_sweep_table(sc.compare, sc.column, sc.material, sc.effects, rng)
    return SweepSpec.from_mapping(main), SweepSpec.from_mapping(dep)


def test_the_default_sweep_key_does_not_move():
    # the example turns the blend on (round 9); the [compare] default is off
    plain, blended = _example(law_blend="none"), _example()
    assert blended.compare.law_blend == "deposit" and blended.compare.law_blend_stress == (450.0, 2000.0)
    assert compare.CompareSpec().law_blend == "none"
    (m0, _), (m1, dep) = _tables(plain), _tables(blended)
    assert m0.fingerprint() == m1.fingerprint() == DEFAULT_FINGERPRINT
    assert m0.cache_key() == m1.cache_key()
    # the deposit sweep: the same table with deposited RVEs, its own key
    assert [pk.kind for pk in dep.packing] == ["deposit"] and dep.fingerprint() != DEFAULT_FINGERPRINT
    assert (dep.replicates, dep.n_particles, tuple(dep.stress)) == (m0.replicates, m0.n_particles, tuple(m0.stress))
    # [compare.blend_sweep] goes over it; the main sweep's stress_ratio does not reach it (a deposit's lid: sigma_v)
    sc = _example(law_blend="deposit", blend_sweep={"replicates": 3}, law_stress_ratio=0.75)
    m, dep = _tables(sc)
    assert dep.replicates == 3 and dep.stress_ratio == 1.0 and m.replicates == 6


@pytest.mark.parametrize("change, msg", [
    ({"law_blend": "periodic"}, r"\[compare\].law_blend must be one of 'none', 'deposit'"),
    ({"law_blend": "deposit", "law_blend_stress": [2000.0, 450.0]}, r"law_blend_stress must be two stresses 0 < lo"),
    ({"law_blend": "deposit", "law_blend_stress": [0.0, 450.0]}, r"law_blend_stress must be two stresses"),
    ({"law_blend": "deposit", "law_blend_stress": [450.0]}, r"law_blend_stress must be"),
    ({"law_blend": "none", "blend_sweep": {"replicates": 3}}, r"blend_sweep is read only with law_blend = \"deposit\""),
    ({"law_blend": "deposit", "blend_sweep": {"replicate": 3}}, "did you mean 'replicates'"),
    ({"law_blend": "deposit", "sweep": {"packing": [{"kind": "deposit"}]}}, r"the sweep is deposits already"),
])
def test_bad_blend_input_is_a_one_line_error(change, msg):
    with pytest.raises(ValueError, match=msg) as exc:
        _example(**change)
    assert "\n" not in str(exc.value)


def _branch(k_std, n=4):
    s = np.geomspace(300.0, 2800.0, n)
    return {"label": "b", "sigma": s, "k_std": np.full(n, k_std), "porosity": np.full(n, 0.41),
            "k_mean": np.ones(n), "coordination": np.ones(n)}


def test_the_windows_spread_is_blended_as_the_law():
    main = {"branches": [_branch(0.1)], "n_measured": 300.0}
    low = {"branches": [_branch(0.3)], "n_measured": 100.0}
    law = BlendLaw(ConstantLaw(5.0), ConstantLaw(9.0), 450.0, 2000.0)
    info = {"law": law, "main": main, "low": low}
    mid = math.sqrt(450.0 * 2000.0)
    assert compare.law_spread(info, 300.0, 0.41, False) == pytest.approx(0.3, rel=1e-12)
    assert compare.law_spread(info, 2500.0, 0.41, False) == pytest.approx(0.1, rel=1e-12)
    assert compare.law_spread(info, mid, 0.41, False) == pytest.approx(0.2, rel=1e-12)
    # scaled to a window of 200 spheres: each side by its own measured spheres, then blended
    assert compare.law_spread(info, mid, 0.41, False, n_spheres=200) == pytest.approx(
        0.5 * 0.3 * math.sqrt(100 / 200) + 0.5 * 0.1 * math.sqrt(300 / 200), rel=1e-12)
    # without a blend: the sweep's own
    assert compare.law_spread({**main, "main": main, "low": None}, mid, 0.41, False) == pytest.approx(0.1)
