"""The state axes of a tabulated law: temperature T (K) and gas pressure p (Pa).

A law with state axes holds one :class:`BranchSet` per grid state (T_i, p_j) (all with the same
branches). At a query (sigma, phi, T, p) each state's branch set is evaluated at (sigma, phi);
the results are interpolated by monotone PCHIP in ``log p`` across the pressure nodes (the
Smoluchowski S-curve is monotone in log p; with two nodes this is linear in log p) and then
linearly in ``T`` across the temperature nodes. Exact at the grid states; valid for T and p
within the node ranges (outside: ValueError, or a clamp with a :class:`LawRangeWarning`, as
for stress and porosity).
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from ._branches import BranchSet, check_range

__all__ = ["STATE_AXES", "STATE_UNITS", "StateGrid", "pchip_along"]

#: the state axes in their order (names are those of the table axes and of the K keywords)
STATE_AXES = ("temperature", "gas_pressure")
STATE_UNITS = {"temperature": "K", "gas_pressure": "Pa"}


def _edge_slope(h0: float, h1: float, d0: np.ndarray, d1: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson end slope as in scipy's PchipInterpolator (one-sided three-point, shape preserving)."""
    s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
    s = np.where(np.sign(s) != np.sign(d0), 0.0, s)
    big = (np.sign(d0) != np.sign(d1)) & (np.abs(s) > 3.0 * np.abs(d0))
    return np.where(big, 3.0 * d0, s)


def pchip_along(xk: np.ndarray, Y: np.ndarray, xq: np.ndarray) -> np.ndarray:
    """Monotone cubic (PCHIP, Fritsch-Carlson) interpolation of Y (n, Q, c) along axis 0 at xq (Q,).

    Query q uses the curve ``Y[:, q, :]`` through the knots ``xk`` (n,), strictly increasing:
    every query has its own curve, so this is one vectorised Hermite evaluation, not a loop.
    The slopes are scipy's (``PchipInterpolator``); the value at a knot is the data bit for bit.
    """
    xk = np.asarray(xk, dtype=float)
    n = xk.size
    if n == 1:
        return Y[0].copy()
    h = np.diff(xk)
    delta = np.diff(Y, axis=0) / h[:, None, None]  # (n-1, Q, c)
    if n == 2:
        d = np.stack([delta[0], delta[0]])
    else:
        d = np.zeros_like(Y)
        w1 = (2.0 * h[1:] + h[:-1])[:, None, None]
        w2 = (h[1:] + 2.0 * h[:-1])[:, None, None]
        a, b = delta[:-1], delta[1:]
        same = (np.sign(a) * np.sign(b)) > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            harm = (w1 + w2) / (w1 / a + w2 / b)
        d[1:-1] = np.where(same, harm, 0.0)
        d[0] = _edge_slope(h[0], h[1], delta[0], delta[1])
        d[-1] = _edge_slope(h[-1], h[-2], delta[-1], delta[-2])
    j = np.clip(np.searchsorted(xk, xq, side="right") - 1, 0, n - 2)
    q = np.arange(xq.size)
    hj = h[j][:, None]
    t = ((xq - xk[j]) / h[j])[:, None]
    y0, y1 = Y[j, q], Y[j + 1, q]
    d0, d1 = d[j, q], d[j + 1, q]
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * hj * d0 + (-2 * t3 + 3 * t2) * y1
            + (t3 - t2) * hj * d1)


def _nodes(name: str, v: Sequence[float] | None) -> np.ndarray | None:
    if v is None:
        return None
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.size == 0 or not np.all(np.isfinite(a)) or np.any(a <= 0) or np.any(np.diff(a) <= 0):
        raise ValueError(f"{name} nodes must be finite, > 0 {STATE_UNITS[name]} and strictly increasing, "
                         f"got {a.tolist()}")
    return a


class StateGrid:
    """Per-(T, p) branch sets and their interpolation (see the module docstring).

    Args:
        temperature: temperature nodes (K), strictly increasing, or None (no temperature axis).
        gas_pressure: gas-pressure nodes (Pa), strictly increasing, or None (no pressure axis).
        cells: ``cells[i][j]`` the branch set at (temperature[i], gas_pressure[j]); an absent axis
            counts as one node.
    """

    def __init__(self, temperature: Sequence[float] | None, gas_pressure: Sequence[float] | None,
                 cells: Sequence[Sequence[BranchSet]]) -> None:
        self.nodes = {"temperature": _nodes("temperature", temperature),
                      "gas_pressure": _nodes("gas_pressure", gas_pressure)}
        nT = 1 if self.nodes["temperature"] is None else self.nodes["temperature"].size
        nP = 1 if self.nodes["gas_pressure"] is None else self.nodes["gas_pressure"].size
        if len(cells) != nT or any(len(row) != nP for row in cells):
            raise ValueError(f"a law with {nT} temperature(s) x {nP} pressure(s) needs that many branch sets")
        self.cells = [list(row) for row in cells]
        flat = [c for row in self.cells for c in row]
        if len({c.n_values for c in flat}) != 1:
            raise ValueError("every (temperature, pressure) state must carry the same value columns")
        labels = {tuple(b.label for b in c.branches) for c in flat}
        if len(labels) != 1:
            raise ValueError("every (temperature, pressure) state must have the same packing branches")

    @property
    def axes(self) -> tuple[str, ...]:
        """The state axes this grid has (a subset of STATE_AXES, in that order)."""
        return tuple(a for a in STATE_AXES if self.nodes[a] is not None)

    @property
    def n_values(self) -> int:
        return self.cells[0][0].n_values

    @property
    def stress_range(self) -> tuple[float, float]:
        flat = [c for row in self.cells for c in row]
        return (max(c.stress_range[0] for c in flat), min(c.stress_range[1] for c in flat))

    @property
    def porosity_range(self) -> tuple[float, float]:
        flat = [c for row in self.cells for c in row]
        return (max(c.porosity_range[0] for c in flat), min(c.porosity_range[1] for c in flat))

    def range(self, axis: str) -> tuple[float, float]:
        v = self.nodes[axis]
        return (float(v[0]), float(v[-1]))

    def evaluate(self, stress: np.ndarray, porosity: np.ndarray, state: dict[str, Any], *, clamp: bool,
                 what: str) -> np.ndarray:
        """Values (..., n_values) at the broadcast shape of stress, porosity and the state arrays."""
        arrays = [np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float)]
        arrays += [np.asarray(state[a], dtype=float) for a in self.axes]
        shape = np.broadcast(*arrays).shape
        flat = [np.broadcast_to(a, shape).reshape(-1) for a in arrays]
        s, p = flat[0], flat[1]
        st = dict(zip(self.axes, flat[2:]))
        for a in self.axes:
            if not np.all(np.isfinite(st[a])):
                raise ValueError(f"{what}: {a} must be finite")
            st[a] = check_range(st[a], *self.range(a), what=f"{what}: {a}", unit=f" {STATE_UNITS[a]}",
                                clamp=clamp, hint=", or extend the sweep's axis", stacklevel=5)
        # (nT, nP, Q, c): every state's branch set at (sigma, phi)
        V = np.stack([np.stack([c.evaluate(s, p, clamp=clamp, what=what) for c in row]) for row in self.cells])
        if self.nodes["gas_pressure"] is not None:
            lp = np.log(self.nodes["gas_pressure"])
            lq = np.log(st["gas_pressure"])
            V = np.stack([pchip_along(lp, V[i], lq) for i in range(V.shape[0])])
        else:
            V = V[:, 0]
        if self.nodes["temperature"] is not None:
            Tn = self.nodes["temperature"]
            T = st["temperature"]
            if Tn.size == 1:
                out = V[0]
            else:
                j = np.clip(np.searchsorted(Tn, T, side="right") - 1, 0, Tn.size - 2)
                w = ((T - Tn[j]) / (Tn[j + 1] - Tn[j]))[:, None]
                q = np.arange(T.size)
                out = (1.0 - w) * V[j, q] + w * V[j + 1, q]
                on = T == Tn[j]
                out[on] = V[j, q][on]
        else:
            out = V[0]
        return out.reshape(shape + (self.n_values,))

    def clip(self, stress: np.ndarray, porosity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(stress, porosity) moved into every state's validity region (identical bands in a sweep
        whose states share their packings)."""
        s, p = np.broadcast_arrays(np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float))
        for row in self.cells:
            for c in row:
                s, p = c.clip(s, p)
        return s, p

    def to_dict(self) -> dict[str, Any]:
        return {a: (None if self.nodes[a] is None else self.nodes[a].tolist()) for a in STATE_AXES} | \
            {"cells": [[c.to_dict() for c in row] for row in self.cells]}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "StateGrid":
        return cls(d.get("temperature"), d.get("gas_pressure"),
                   [[BranchSet.from_dict(c) for c in row] for row in d["cells"]])


def is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
