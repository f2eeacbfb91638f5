"""Series law, the paper's Eq. (55): 1/k = G0 + n G1, with n the size ratio.

.. math::  \\frac{1}{k(\\sigma, \\phi; d)} = G_0(\\sigma, \\phi) + n\\, G_1(\\sigma, \\phi),
           \\qquad n = d_\\mathrm{ref} / d

Meaning of ``n`` as fitted here: the number of particles of diameter ``d``
across a fixed length ``d_ref`` (default: the largest diameter of the table,
so ``n >= 1``), at the *same stress*. That is the paper's set-up of Eqs. (52)–(55):
the n^3 spheres of diameter D/n fill the same box under the same wall force,
i.e. the same stress. ``G0`` (m K/W) is the size-independent smooth Hertzian
part (``D / (2 k a)``); ``G1`` (m K/W) the rough-surface resistance per particle
(``D R_s``), zero for smooth contacts (then k does not depend on the size).

Fit: at every (branch, stress) of the table, linear least squares of 1/k over
the diameter axis (at least two diameters). ``G0``, ``G1``, the mean porosity and
the normalised tensor shape A = K/k are then interpolated like the interp law:
PCHIP in log sigma along each branch, linear in porosity across branches.
Evaluation at a diameter: ``law.K(sigma, phi, diameter=d)`` (default
``law.diameter``, which defaults to ``d_ref``); valid for d within the table's
diameters. Fit quality per (branch, stress): ``r2`` of 1/k and relative residuals.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ._branches import Branch, BranchSet, check_range, sym6, unsym6
from ._fit import line_fit, slice_table, table_source
from ._tabulated import TabulatedLaw

__all__ = ["SeriesLaw", "fit_series"]


def fit_series(n: np.ndarray, k: np.ndarray) -> dict[str, Any]:
    """Least squares of ``1/k = G0 + n G1``; returns G0, G1 (m K/W), r2, relative residuals of k."""
    n = np.asarray(n, dtype=float)
    y = 1.0 / np.asarray(k, dtype=float)
    if n.size < 2 or np.ptp(n) == 0:
        raise ValueError("a series-law fit needs at least two distinct diameters at each stress")
    g0, g1, _, r2 = line_fit(n, y)
    k_fit = 1.0 / (g0 + g1 * n)
    return {"G0": g0, "G1": g1, "r2": r2, "residuals": ((np.asarray(k) - k_fit) / k_fit).tolist()}


class SeriesLaw(TabulatedLaw):
    """1/k = G0 + n G1 with n = d_ref / d (see the module docstring).

    Args:
        branches: values per point: G0, G1 (m K/W), then the 6 components of A.
        reference_diameter: d_ref (m).
        diameter_range: (min, max) diameters of the data (m).
        diameter: default evaluation diameter (m); None means d_ref.
    """

    form = "series"

    def __init__(self, branches: BranchSet, reference_diameter: float, diameter_range: tuple[float, float],
                 diameter: float | None = None, **kw: Any) -> None:
        super().__init__(**kw)
        if branches.n_values != 8:
            raise ValueError("a series law needs G0, G1 and 6 shape components per point")
        if not (math.isfinite(reference_diameter) and reference_diameter > 0):
            raise ValueError(f"reference_diameter must be > 0 m, got {reference_diameter!r}")
        self.branches = branches
        self.reference_diameter = float(reference_diameter)
        self.diameter_range = (float(diameter_range[0]), float(diameter_range[1]))
        self.diameter = self.reference_diameter if diameter is None else float(diameter)
        self._check_d(np.asarray([self.diameter]), clamp=False)

    def _check_d(self, d: np.ndarray, clamp: bool) -> np.ndarray:
        lo, hi = self.diameter_range
        return check_range(d, lo, hi, what="series law: diameter", unit=" m", clamp=clamp, tol=1e-12 * hi,
                           stacklevel=5)

    @classmethod
    def fit(cls, table: Any, select: Mapping[str, Any] | None = None, *, stress_variable: str = "target",
            reference_diameter: float | None = None, diameter: float | None = None,
            porosity_tolerance: float = 0.0, clamp: bool = False) -> "SeriesLaw":
        """Fit per (packing branch, stress) over the diameter axis of one slice of ``table``."""
        _, c = slice_table(table, select, keep=("packing", "diameter"), stress_variable=stress_variable)
        dvals = np.unique(c["diameter"])
        if dvals.size < 2:
            raise ValueError("a series-law fit needs a table with at least two diameters (sweep diameter = [...])")
        d_ref = float(dvals.max()) if reference_diameter is None else float(reference_diameter)
        branches, quality = [], {}
        for label in dict.fromkeys(c["packing"].tolist()):
            mb = c["packing"] == label
            rows = []
            qb = []
            # group by the stress grid value (target index), so 'measured' stresses of a level stay together
            for si in np.unique(c["index"][mb, 0]):
                m = mb & (c["index"][:, 0] == si)
                f = fit_series(d_ref / c["diameter"][m], c["k_mean"][m])
                A = np.mean(c["K_mean"][m] / c["k_mean"][m][:, None, None], axis=0)
                rows.append((float(np.mean(c["sigma"][m])), float(np.mean(c["porosity_mean"][m])),
                             [f["G0"], f["G1"], *sym6(A).tolist()]))
                qb.append({"stress": rows[-1][0], "G0": f["G0"], "G1": f["G1"], "r2": f["r2"],
                           "residuals": f["residuals"], "n": (d_ref / c["diameter"][m]).tolist()})
            rows.sort(key=lambda r: r[0])
            branches.append(Branch(str(label), np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                                   np.array([r[2] for r in rows])))
            quality[str(label)] = qb
        return cls(BranchSet(branches, porosity_tolerance), d_ref, (float(dvals.min()), float(dvals.max())),
                   diameter, clamp=clamp, source=table_source(table, select or {}, stress_variable, c),
                   quality=quality)

    def coefficients(self, stress, porosity, *, clamp: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(G0, G1) in m K/W at (stress, porosity)."""
        v = self.branches.evaluate(stress, porosity, clamp=self.clamp if clamp is None else clamp,
                                   what="series law")
        return v[..., 0], v[..., 1]

    def _values(self, stress, porosity, clamp, diameter=None, **kw):
        if kw:
            raise TypeError(f"unexpected arguments {sorted(kw)}")
        d = np.asarray(self.diameter if diameter is None else diameter, dtype=float)
        shape = np.broadcast(stress, porosity, d).shape
        d = self._check_d(np.broadcast_to(d, shape).astype(float), clamp)
        v = self.branches.evaluate(np.broadcast_to(stress, shape), np.broadcast_to(porosity, shape), clamp=clamp,
                                   what="series law")
        n = self.reference_diameter / d
        k = 1.0 / (v[..., 0] + n * v[..., 1])
        return unsym6(k[..., None] * v[..., 2:])

    @property
    def validity(self) -> dict[str, tuple[float, float]]:
        return {"stress": self.branches.stress_range, "porosity": self.branches.porosity_range,
                "diameter": self.diameter_range}

    def to_dict(self) -> dict[str, Any]:
        d = self._base_dict()
        d["data"] = self.branches.to_dict()
        d["data"]["values_columns"] = ["G0", "G1", "A_xx", "A_yy", "A_zz", "A_xy", "A_xz", "A_yz"]
        d["reference_diameter"] = self.reference_diameter
        d["diameter_range"] = list(self.diameter_range)
        d["diameter"] = self.diameter
        d["units"].update({"G0": "m K/W", "G1": "m K/W", "diameter": "m"})
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SeriesLaw":
        return cls(BranchSet.from_dict(d["data"]), d["reference_diameter"], tuple(d["diameter_range"]),
                   d.get("diameter"), clamp=d.get("clamp", False), source=d.get("source"), quality=d.get("quality"))
