"""The continuum reads a blend law (upscale.laws.BlendLaw) given inline as its to_dict() table: a uniform stress
below, inside and above the band gives the heat flow k(sigma) A dT / L of the blend's closed form."""
from __future__ import annotations

import math

import pytest

pytest.importorskip("dolfinx")

from _continuum_helpers import dirichlet, slab  # noqa: E402

from continuum import Material, StressField, solve_steady  # noqa: E402

pytestmark = pytest.mark.dolfinx


def power(C, m):
    return {"form": "power", "params": [{"label": "b", "porosity": 0.4, "porosity_range": [0.35, 0.45], "C": C,
                                         "m": m, "A": [1.0, 1.0, 1.0, 0.0, 0.0, 0.0], "stress_range": [100.0, 1e4]}]}


@pytest.mark.parametrize("sigma, w", [(200.0, 0.0), (math.sqrt(450.0 * 2000.0), 0.5), (5000.0, 1.0)])
def test_blend_law_inline_table(sigma, w):
    table = {"form": "blend", "stress_lo": 450.0, "stress_hi": 2000.0, "low": power(0.6, 0.3),
             "high": power(0.3, 0.4)}
    k = (1 - w) * 0.6 * sigma ** 0.3 + w * 0.3 * sigma ** 0.4
    cfg = slab(4, bcs=[dirichlet("xmin", 300.0), dirichlet("xmax", 310.0)])
    cfg = cfg.replace(material=Material(law=table), stress=StressField(kind="uniform", value=sigma))
    res = solve_steady(cfg, write=False)
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(10.0 * k, rel=1e-9)
