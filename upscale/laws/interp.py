"""Interpolation law: K(sigma, phi) from the table by PCHIP in log sigma and linear in porosity.

.. math::  K(\\sigma, \\phi) = (1 - w) K_a(\\sigma) + w K_b(\\sigma),\\quad
           w = \\frac{\\phi - \\phi_a(\\sigma)}{\\phi_b(\\sigma) - \\phi_a(\\sigma)}

where ``a``, ``b`` are the two porosity branches (packing protocols) whose
porosity at that stress brackets ``phi``, and ``K_a``, ``phi_a`` are PCHIP
interpolants in ``log sigma`` of the branch's mean tensor components and mean
porosity. Properties: exact at the grid values; monotone between stress knots
wherever the data are (PCHIP does not overshoot); linear (hence monotone)
across porosity. Valid inside the stress range common to all branches and,
at each stress, between the lowest and the highest branch porosity. With one
branch the law does not depend on porosity and accepts the branch's porosity
range widened by ``porosity_tolerance``.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ._branches import Branch, BranchSet, sym6, unsym6
from ._fit import slice_table, table_source
from ._tabulated import TabulatedLaw

__all__ = ["InterpLaw"]


class InterpLaw(TabulatedLaw):
    """K(sigma, phi) interpolated from the branch means of an ETC table (see the module docstring).

    Args:
        branches: a :class:`BranchSet` whose values are the 6 symmetric components
            (xx, yy, zz, xy, xz, yz) of K in W/(m K).
    """

    form = "interp"

    def __init__(self, branches: BranchSet, **kw: Any) -> None:
        super().__init__(**kw)
        if branches.n_values != 6:
            raise ValueError("an interp law needs 6 tensor components per point")
        self.branches = branches
        if not self.quality:
            self.quality = {"exact_at_grid": True,
                            "n_points": int(sum(len(b.stress) for b in branches.branches)),
                            "branches": [b.label for b in branches.branches]}

    @classmethod
    def fit(cls, table: Any, select: Mapping[str, Any] | None = None, *, stress_variable: str = "target",
            porosity_tolerance: float = 0.0, clamp: bool = False) -> "InterpLaw":
        """Build from ``table`` (an :class:`upscale.table.EtcTable`) for one slice of its other axes."""
        _, c = slice_table(table, select, keep=("packing",), stress_variable=stress_variable)
        branches = []
        for label in dict.fromkeys(c["packing"].tolist()):
            m = c["packing"] == label
            order = np.argsort(c["sigma"][m])
            branches.append(Branch(str(label), c["sigma"][m][order], c["porosity_mean"][m][order],
                                   sym6(c["K_mean"][m][order])))
        return cls(BranchSet(branches, porosity_tolerance), clamp=clamp,
                   source=table_source(table, select or {}, stress_variable, c))

    def _values(self, stress, porosity, clamp, **kw):
        if kw:
            raise TypeError(f"unexpected arguments {sorted(kw)}")
        return unsym6(self.branches.evaluate(stress, porosity, clamp=clamp, what="interp law"))

    @property
    def validity(self) -> dict[str, tuple[float, float]]:
        return {"stress": self.branches.stress_range, "porosity": self.branches.porosity_range}

    def to_dict(self) -> dict[str, Any]:
        d = self._base_dict()
        d["data"] = self.branches.to_dict()
        d["data"]["values_columns"] = ["K_xx", "K_yy", "K_zz", "K_xy", "K_xz", "K_yz"]
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "InterpLaw":
        return cls(BranchSet.from_dict(d["data"]), clamp=d.get("clamp", False), source=d.get("source"),
                   quality=d.get("quality"))
