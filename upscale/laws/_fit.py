"""Slicing an ETC table into the branches a law is fitted to, and the straight-line fit the laws share."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

__all__ = ["slice_table", "STRESS_VARIABLES", "table_source", "line_fit"]

#: which stress the law is a function of
STRESS_VARIABLES = {
    "target": "target_stress",      # the servo target of the sweep grid (exact, log-spaced)
    "measured": "mean_stress_mean",  # the measured mean normal stress |tr sigma|/3 (replicate mean)
}


def line_fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float, np.ndarray, float]:
    """Least squares ``y = a + b x``: (a, b, residuals y - a - b x, R^2; 1 when y is constant)."""
    A = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res ** 2)) / ss_tot if ss_tot > 0 else 1.0
    return float(coef[0]), float(coef[1]), res, r2


def table_source(table: Any, selection: Mapping[str, Any], stress_variable: str,
                 cols: Mapping[str, Any] | None = None) -> dict[str, Any]:
    pv = getattr(table, "provenance", {}) or {}
    sw = pv.get("sweep", {})
    return {"sweep": sw.get("name"), "fingerprint": sw.get("fingerprint"), "table_created": pv.get("created"),
            "selection": {k: (v if isinstance(v, (str, int, float)) else str(v)) for k, v in selection.items()},
            "stress_variable": stress_variable,
            "tensor": ("full" if cols is None or bool(np.all(cols["tensor_complete"])) else
                       f"isotropic k I at {int(np.sum(~cols['tensor_complete']))} point(s) whose K was incomplete "
                       "(fewer than three thermal directions)")}


def slice_table(table: Any, selection: Mapping[str, Any] | None, *, keep: tuple[str, ...],
                stress_variable: str = "target") -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Rows of ``table`` for one slice in which only ``keep`` axes (and stress) vary.

    Returns:
        (mask, columns): the boolean row mask and the point columns restricted to it,
        plus ``"sigma"`` (the chosen stress variable, Pa).

    Raises:
        ValueError: another axis has several values and ``selection`` does not fix it,
            or the selection leaves no finished point.
    """
    if stress_variable not in STRESS_VARIABLES:
        raise ValueError(f"stress_variable must be one of {', '.join(STRESS_VARIABLES)}, got {stress_variable!r}")
    selection = dict(selection or {})
    mask = table.mask(**selection)
    fixed = {k.removesuffix("_index") for k in selection}
    for ax in table.varying_axes():
        if ax in keep or ax in fixed:
            continue
        vals = sorted({str(v) for v in np.asarray(table.points[ax])[mask]})
        if len(vals) > 1:
            raise ValueError(f"the table has several {ax} values ({', '.join(vals)}); choose one with "
                             f"--select {ax}=VALUE")
    mask &= np.asarray(table.points["n_replicates"]) > 0
    if not np.any(mask):
        raise ValueError("no finished grid point in this selection of the table")
    cols = {k: np.asarray(v)[mask] for k, v in table.points.items()}
    # directions not computed leave NaN columns in K: fall back to an isotropic tensor k I there
    K = np.array(cols["K_mean"], dtype=float)
    incomplete = ~np.all(np.isfinite(K.reshape(len(K), 9)), axis=1)
    if np.any(incomplete):
        K[incomplete] = cols["k_mean"][incomplete, None, None] * np.eye(3)
    cols["K_mean"] = K
    cols["tensor_complete"] = ~incomplete
    cols["sigma"] = np.asarray(table.points[STRESS_VARIABLES[stress_variable]], dtype=float)[mask]
    return mask, cols
