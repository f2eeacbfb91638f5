"""Shared machinery of the tabulated laws: porosity branches, (log sigma, phi) interpolation, range checks.

A *branch* is one packing protocol: a curve through (sigma_i, phi_i, values_i)
along the stress axis. Along a branch, values and porosity are interpolated by
PCHIP in log sigma (monotone where the data are, exact at the knots); across
branches, linearly in porosity between the two branches whose porosity at that
stress brackets the query. Everything is vectorised over query points.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Branch", "BranchSet", "sym6", "unsym6", "LawRangeWarning", "check_range"]

_IU = (np.array([0, 1, 2, 0, 0, 1]), np.array([0, 1, 2, 1, 2, 2]))


class LawRangeWarning(UserWarning):
    """A query outside a law's validity range was clamped (``clamp=True``)."""


def check_range(v: np.ndarray, lo: float, hi: float, *, what: str, unit: str = "", clamp: bool,
                tol: float = 0.0, hint: str = "", stacklevel: int = 3) -> np.ndarray:
    """``v`` if every value lies in [lo - tol, hi + tol]; else a ValueError naming the first one
    outside, or with ``clamp`` a :class:`LawRangeWarning` and ``v`` clipped to [lo, hi]. NaN is outside.

    ``what`` names the quantity ("power law: stress"), ``unit`` follows the numbers (" Pa").
    """
    bad = ~((v >= lo - tol) & (v <= hi + tol))
    if not np.any(bad):
        return v
    msg = (f"{what} {v[bad].reshape(-1)[0]:g}{unit} is outside the validity range [{lo:g}, {hi:g}]{unit} "
           f"({int(bad.sum())} of {v.size} points)")
    if not clamp:
        raise ValueError(msg + "; pass clamp=True to clamp with a warning" + hint)
    warnings.warn(msg + "; clamped", LawRangeWarning, stacklevel=stacklevel)
    return np.clip(v, lo, hi)


def sym6(K: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 6) of the symmetric part: xx, yy, zz, xy, xz, yz."""
    K = np.asarray(K, dtype=float)
    S = 0.5 * (K + np.swapaxes(K, -1, -2))
    return S[..., _IU[0], _IU[1]]


def unsym6(v: np.ndarray) -> np.ndarray:
    """(..., 6) -> (..., 3, 3) symmetric."""
    v = np.asarray(v, dtype=float)
    out = np.empty(v.shape[:-1] + (3, 3))
    out[..., _IU[0], _IU[1]] = v
    out[..., _IU[1], _IU[0]] = v
    return out


@dataclass(frozen=True)
class Branch:
    """One porosity branch.

    Attributes:
        label: packing protocol label.
        stress ((n,) ndarray): stresses (Pa), strictly increasing.
        porosity ((n,) ndarray): porosity at those stresses (-).
        values ((n, c) ndarray): the interpolated quantities (law specific).
    """

    label: str
    stress: np.ndarray
    porosity: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        s = np.asarray(self.stress, dtype=float).reshape(-1)
        p = np.asarray(self.porosity, dtype=float).reshape(-1)
        v = np.asarray(self.values, dtype=float)
        v = v.reshape(len(s), -1)
        if len(s) == 0:
            raise ValueError(f"branch {self.label!r} has no data points")
        if len(p) != len(s):
            raise ValueError(f"branch {self.label!r}: porosity needs {len(s)} values, got {len(p)}")
        if not (np.all(np.isfinite(s)) and np.all(s > 0) and np.all(np.diff(s) > 0)):
            raise ValueError(f"branch {self.label!r}: stresses must be finite, > 0 Pa and strictly increasing")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
            raise ValueError(f"branch {self.label!r}: porosity and values must be finite")
        object.__setattr__(self, "stress", s)
        object.__setattr__(self, "porosity", p)
        object.__setattr__(self, "values", v)

    def to_dict(self) -> dict[str, Any]:
        return {"label": self.label, "stress": self.stress.tolist(), "porosity": self.porosity.tolist(),
                "values": self.values.tolist()}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Branch":
        return cls(d["label"], np.asarray(d["stress"]), np.asarray(d["porosity"]), np.asarray(d["values"]))


class _Curve:
    """PCHIP in log sigma of (porosity, values) along one branch; constant if one point."""

    def __init__(self, b: Branch) -> None:
        self.b = b
        y = np.column_stack([b.porosity, b.values])
        if len(b.stress) >= 2:
            from scipy.interpolate import PchipInterpolator

            self.f = PchipInterpolator(np.log(b.stress), y, axis=0, extrapolate=True)
        else:
            self.f = None
            self.y0 = y[0]

    def __call__(self, log_s: np.ndarray) -> np.ndarray:
        if self.f is None:
            return np.broadcast_to(self.y0, log_s.shape + self.y0.shape)
        out = self.f(log_s)
        # at the knots return the data bit for bit (PCHIP evaluation can be 1 ulp off)
        ks = np.log(self.b.stress)
        idx = np.searchsorted(ks, log_s)
        idx = np.clip(idx, 0, len(ks) - 1)
        hit = ks[idx] == log_s
        if np.any(hit):
            y = np.column_stack([self.b.porosity, self.b.values])
            out[hit] = y[idx[hit]]
        return out


class BranchSet:
    """Branches sharing one set of value columns, evaluated at (sigma, phi).

    Args:
        branches: the branches (at least one).
        porosity_tolerance: with a single branch, porosity is not a variable of
            the law; queries are accepted for ``phi`` within the branch's porosity
            range widened by this much (-).
    """

    def __init__(self, branches: Sequence[Branch], porosity_tolerance: float = 0.0) -> None:
        if not branches:
            raise ValueError("a law needs at least one branch of data")
        ncol = {b.values.shape[1] for b in branches}
        if len(ncol) != 1:
            raise ValueError("all branches must carry the same value columns")
        if not (math.isfinite(porosity_tolerance) and porosity_tolerance >= 0):
            raise ValueError(f"porosity_tolerance must be >= 0, got {porosity_tolerance!r}")
        self.branches = list(branches)
        self.porosity_tolerance = float(porosity_tolerance)
        self.curves = [_Curve(b) for b in self.branches]
        self.stress_range = (max(float(b.stress[0]) for b in self.branches),
                             min(float(b.stress[-1]) for b in self.branches))
        if self.stress_range[0] > self.stress_range[1]:
            raise ValueError("the branches' stress ranges do not overlap; fit them separately")
        allp = np.concatenate([b.porosity for b in self.branches])
        tol = self.porosity_tolerance if len(self.branches) == 1 else 0.0
        self.porosity_range = (float(allp.min()) - tol, float(allp.max()) + tol)

    @property
    def n_values(self) -> int:
        return int(self.branches[0].values.shape[1])

    def evaluate(self, stress: ArrayLike, porosity: ArrayLike, *, clamp: bool = False,
                 what: str = "law") -> np.ndarray:
        """Values at the broadcast shape of (stress, porosity): (..., n_values)."""
        s = np.asarray(stress, dtype=float)
        p = np.asarray(porosity, dtype=float)
        shape = np.broadcast(s, p).shape
        s = np.broadcast_to(s, shape).reshape(-1)
        p = np.broadcast_to(p, shape).reshape(-1).copy()
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(p))):
            raise ValueError(f"{what}: stress and porosity must be finite")
        s = check_range(s, *self.stress_range, what=f"{what}: stress", unit=" Pa", clamp=clamp,
                        hint=", or extend the sweep", stacklevel=4)
        ls = np.log(s)
        Y = np.stack([c(ls) for c in self.curves], axis=1)  # (Q, B, 1 + n_values)
        if len(self.branches) == 1:
            plo, phi_ = self.porosity_range
            band_lo = np.full(p.shape, plo)
            band_hi = np.full(p.shape, phi_)
        else:
            band_lo = Y[:, :, 0].min(axis=1)
            band_hi = Y[:, :, 0].max(axis=1)
        bad = (p < band_lo) | (p > band_hi)
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            msg = (f"{what}: porosity {p[i]:g} at stress {s[i]:g} Pa is outside the validity range "
                   f"[{band_lo[i]:.6g}, {band_hi[i]:.6g}] of the data at that stress "
                   f"({int(bad.sum())} of {p.size} points)")
            if not clamp:
                raise ValueError(msg + "; pass clamp=True to clamp with a warning")
            warnings.warn(msg + "; clamped", LawRangeWarning, stacklevel=3)
            p = np.clip(p, band_lo, band_hi)
        if len(self.branches) == 1:
            out = Y[:, 0, 1:]
        else:
            order = np.argsort(Y[:, :, 0], axis=1, kind="stable")
            Ys = np.take_along_axis(Y, order[:, :, None], axis=1)
            P = Ys[:, :, 0]
            B = P.shape[1]
            j = np.clip(np.sum(P <= p[:, None], axis=1) - 1, 0, B - 2)
            rows = np.arange(len(p))
            p0, p1 = P[rows, j], P[rows, j + 1]
            with np.errstate(invalid="ignore", divide="ignore"):
                w = np.where(p1 > p0, (p - p0) / (p1 - p0), 0.0)
            w = np.clip(w, 0.0, 1.0)[:, None]
            out = (1.0 - w) * Ys[rows, j, 1:] + w * Ys[rows, j + 1, 1:]
            # exactly on a branch: its values, bit for bit
            on0 = (p == p0)
            out[on0] = Ys[rows, j, 1:][on0]
            on1 = (p == p1)
            out[on1] = Ys[rows, j + 1, 1:][on1]
        return out.reshape(shape + (self.n_values,))

    def porosity_band(self, stress: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(lowest, highest) porosity accepted at each stress (Pa, inside the stress range)."""
        s = np.asarray(stress, dtype=float)
        if len(self.branches) == 1:
            return np.full(s.shape, self.porosity_range[0]), np.full(s.shape, self.porosity_range[1])
        P = np.stack([c(np.log(s.reshape(-1)))[:, 0] for c in self.curves], axis=1)
        return P.min(axis=1).reshape(s.shape), P.max(axis=1).reshape(s.shape)

    def clip(self, stress: ArrayLike, porosity: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Stress and porosity moved into the validity region (no warning), broadcast together."""
        s, p = np.broadcast_arrays(np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float))
        s = np.clip(s, *self.stress_range)
        lo, hi = self.porosity_band(s)
        return s, np.clip(p, lo, hi)

    def to_dict(self) -> dict[str, Any]:
        return {"branches": [b.to_dict() for b in self.branches], "porosity_tolerance": self.porosity_tolerance}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "BranchSet":
        return cls([Branch.from_dict(b) for b in d["branches"]], float(d.get("porosity_tolerance", 0.0)))
