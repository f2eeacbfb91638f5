"""A conductivity tensor with anisotropy 1e6 (issue 15): finite, converged, energy balanced, exact flows."""
import numpy as np
import pytest

pytest.importorskip("dolfinx")

pytestmark = pytest.mark.dolfinx


@pytest.mark.parametrize("axis, k", [(0, 1e6), (1, 1.0)])
def test_anisotropy_1e6_box_gives_the_exact_flow(tmp_path, axis, k):
    from continuum import BedConfig, solve_steady

    lo, hi = np.zeros(3), np.array([0.2, 0.1, 0.05])
    tags = (("xmin", "xmax"), ("ymin", "ymax"))[axis]
    cfg = BedConfig.from_mapping({
        "kind": "bed", "geometry": {"kind": "box", "lower": lo.tolist(), "upper": hi.tolist(), "cells": [6, 5, 2]},
        "material": {"law": {"form": "constant", "tensor": [[1e6, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]}},
        "bc": [{"tag": tags[0], "kind": "dirichlet", "temperature": 310.0},
               {"tag": tags[1], "kind": "dirichlet", "temperature": 300.0}],
        "solver": {"rtol": 1e-12},
        "output": {"directory": str(tmp_path), "xdmf": False, "plots": False, "summary": False}})
    s = solve_steady(cfg).summary
    area = float(np.prod(np.delete(hi - lo, [axis, 2]))) * (hi - lo)[2]
    q = k * area * 10.0 / (hi - lo)[axis]
    assert np.isfinite(s["max_T"]) and 300.0 - 1e-6 <= s["min_T"] and s["max_T"] <= 310.0 + 1e-6
    assert s["heat_flow_W"][tags[1]] == pytest.approx(q, rel=1e-6)
    assert s["heat_flow_W"][tags[0]] == pytest.approx(-q, rel=1e-6)
    # the iterative solve stops at rtol 1e-12 of a matrix with a 1e6 contrast: the balance is residual-limited
    # at about rtol x contrast; measured 7.3e-9 (dolfinx 0.5.2) and 1.03e-8 (0.9) across the stiff direction
    assert s["energy_balance_error"] < 1e-7
