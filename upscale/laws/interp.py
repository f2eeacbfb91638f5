r"""Interpolation law: K(sigma, phi[, T, p]) from the table by PCHIP in log sigma and linear in porosity.

.. math::  K(\sigma, \phi) = (1 - w) K_a(\sigma) + w K_b(\sigma),\quad
           w = \frac{\phi - \phi_a(\sigma)}{\phi_b(\sigma) - \phi_a(\sigma)}

where ``a``, ``b`` are the two porosity branches (packing protocols) whose
porosity at that stress brackets ``phi``, and ``K_a``, ``phi_a`` are PCHIP
interpolants in ``log sigma`` of the branch's mean tensor components and mean
porosity. Properties: exact at the grid values; monotone between stress knots
wherever the data are (PCHIP does not overshoot); linear (hence monotone)
across porosity. Valid inside the stress range common to all branches and,
at each stress, between the lowest and the highest branch porosity. With one
branch the law does not depend on porosity and accepts the branch's porosity
range widened by ``porosity_tolerance``.

Gas state. A table with several temperatures and/or gas pressures gives a law of
(sigma, phi, T, p): one set of branches per state (T_i, p_j), combined by monotone
PCHIP in ``log p`` and linearly in ``T`` (:mod:`upscale.laws._state`), exact at the
grid states, refusing (or clamping) T and p outside the node ranges. An axis with a
single value is not an argument: the law holds at that value (``source["state"]``).
Vacuum rows (gas_pressure NaN) next to finite pressures are left out of the
pressure axis (``source["vacuum_rows_dropped"]``); fit them alone with
``--select gas_pressure=nan``.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ._branches import Branch, BranchSet, sym6, unsym6
from ._fit import slice_table, table_source
from ._state import STATE_AXES, StateGrid
from ._tabulated import TabulatedLaw

__all__ = ["InterpLaw"]

_COLUMNS = ["K_xx", "K_yy", "K_zz", "K_xy", "K_xz", "K_yz"]


def _branch_set(c: Mapping[str, np.ndarray], m: np.ndarray, porosity_tolerance: float) -> BranchSet:
    branches = []
    for label in dict.fromkeys(c["packing"][m].tolist()):
        mm = m & (c["packing"] == label)
        order = np.argsort(c["sigma"][mm])
        branches.append(Branch(str(label), c["sigma"][mm][order], c["porosity_mean"][mm][order],
                               sym6(c["K_mean"][mm][order])))
    return BranchSet(branches, porosity_tolerance)


class InterpLaw(TabulatedLaw):
    """K(sigma, phi) interpolated from the branch means of an ETC table (see the module docstring).

    Args:
        branches: a :class:`BranchSet` whose values are the 6 symmetric components
            (xx, yy, zz, xy, xz, yz) of K in W/(m K) (a law of sigma and phi), or a
            :class:`upscale.laws._state.StateGrid` of such branch sets (a law of the gas state too).
    """

    form = "interp"

    def __init__(self, branches: BranchSet | StateGrid, **kw: Any) -> None:
        super().__init__(**kw)
        if branches.n_values != 6:
            raise ValueError("an interp law needs 6 tensor components per point")
        if isinstance(branches, StateGrid) and not branches.axes:
            branches = branches.cells[0][0]
        self.grid = branches if isinstance(branches, StateGrid) else None
        self.branches = branches.cells[0][0] if self.grid is not None else branches
        self.state_axes = self.grid.axes if self.grid is not None else ()
        if not self.quality:
            cells = [c for row in self.grid.cells for c in row] if self.grid is not None else [self.branches]
            self.quality = {"exact_at_grid": True,
                            "n_points": int(sum(len(b.stress) for c in cells for b in c.branches)),
                            "branches": [b.label for b in self.branches.branches]}

    @classmethod
    def fit(cls, table: Any, select: Mapping[str, Any] | None = None, *, stress_variable: str = "target",
            porosity_tolerance: float = 0.0, clamp: bool = False) -> "InterpLaw":
        """Build from ``table`` (an :class:`upscale.table.EtcTable`) for one slice of its other axes.

        Gas pressure and temperature may vary in the slice: they become axes of the law.
        """
        _, c = slice_table(table, select, keep=("packing",) + STATE_AXES, stress_variable=stress_variable)
        source = table_source(table, select or {}, stress_variable, c)
        use = np.ones(len(c["sigma"]), dtype=bool)
        gp = np.asarray(c["gas_pressure"], dtype=float)
        if np.any(np.isnan(gp)) and np.any(np.isfinite(gp)):
            use &= np.isfinite(gp)
            source["vacuum_rows_dropped"] = int(np.sum(np.isnan(gp)))
        nodes: dict[str, list[float] | None] = {}
        state: dict[str, float] = {}
        for a in STATE_AXES:
            v = np.asarray(c[a], dtype=float)[use]
            if np.any(np.isnan(v)) and np.any(np.isfinite(v)):
                raise ValueError(f"the table's {a} axis mixes the default (NaN) with values; choose one with "
                                 f"--select {a}=VALUE")
            vals = sorted({float(x) for x in v if math.isfinite(x)})
            nodes[a] = vals if len(vals) > 1 else None
            if len(vals) == 1:
                state[a] = vals[0]
        if state:
            source["state"] = state
        if nodes["temperature"] is None and nodes["gas_pressure"] is None:
            return cls(_branch_set(c, use, porosity_tolerance), clamp=clamp, source=source)
        cells = []
        for T in nodes["temperature"] or [None]:
            row = []
            for p in nodes["gas_pressure"] or [None]:
                m = use.copy()
                if T is not None:
                    m &= np.isclose(c["temperature"], T, rtol=1e-12, atol=0.0)
                if p is not None:
                    m &= np.isclose(c["gas_pressure"], p, rtol=1e-12, atol=0.0)
                if not np.any(m):
                    raise ValueError(f"no finished grid point at temperature {T} K, gas pressure {p} Pa: "
                                     "an interp law over the gas state needs the full grid")
                row.append(_branch_set(c, m, porosity_tolerance))
            cells.append(row)
        return cls(StateGrid(nodes["temperature"], nodes["gas_pressure"], cells), clamp=clamp, source=source)

    def _values(self, stress, porosity, clamp, **kw):
        state = {a: kw.pop(a) for a in STATE_AXES if a in kw}
        if kw:
            raise TypeError(f"unexpected arguments {sorted(kw)}")
        if self.grid is None:
            return unsym6(self.branches.evaluate(stress, porosity, clamp=clamp, what="interp law"))
        return unsym6(self.grid.evaluate(stress, porosity, state, clamp=clamp, what="interp law"))

    def clip(self, stress, porosity):
        if self.grid is None:
            return super().clip(stress, porosity)
        return self.grid.clip(stress, porosity)

    @property
    def validity(self) -> dict[str, tuple[float, float]]:
        if self.grid is None:
            return {"stress": self.branches.stress_range, "porosity": self.branches.porosity_range}
        out = {"stress": self.grid.stress_range, "porosity": self.grid.porosity_range}
        for a in self.state_axes:
            out[a] = self.grid.range(a)
        return out

    def to_dict(self) -> dict[str, Any]:
        d = self._base_dict()
        if self.grid is None:
            d["data"] = self.branches.to_dict()
        else:
            d["format_version"] = 2
            d["data"] = self.grid.to_dict()
        d["data"]["values_columns"] = list(_COLUMNS)
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "InterpLaw":
        data = d["data"]
        src = StateGrid.from_dict(data) if "cells" in data else BranchSet.from_dict(data)
        return cls(src, clamp=d.get("clamp", False), source=d.get("source"), quality=d.get("quality"))
