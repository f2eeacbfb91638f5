"""RVE averages shared by every boundary mode: best-fit gradient and the fabric estimate."""
from __future__ import annotations

import numpy as np

__all__ = ["best_fit_gradient", "fabric_estimate"]


def best_fit_gradient(positions, temperatures) -> np.ndarray:
    """Best-fit gradient g minimising sum_i (T_i - Tbar - g.(x_i - xbar))^2 (K/m).

    Relative positions and temperatures are taken about their means (Eqs. 22-25), so the
    result does not depend on the origin or on T0. Axes with no spread (a chain) get 0
    (minimum-norm least squares).
    """
    x = np.asarray(positions, dtype=float)
    t = np.asarray(temperatures, dtype=float)
    if x.shape[0] < 2:
        return np.full(3, np.nan)
    xc = x - x.mean(axis=0)
    tc = t - t.mean()
    scale = float(np.max(np.abs(xc))) or 1.0
    g, *_ = np.linalg.lstsq(xc / scale, tc, rcond=1e-10)
    return g / scale


def fabric_estimate(h, branch, volume) -> np.ndarray:
    """Affine (fabric-tensor) estimate K = (1/V) sum_c h_c l_c (x) l_c (W/m/K), Jagota & Hui (1990)."""
    l = np.asarray(branch, dtype=float)
    return np.einsum("c,ca,cb->ab", np.asarray(h, dtype=float), l, l) / volume
