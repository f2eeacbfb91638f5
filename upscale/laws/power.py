"""Power law per porosity branch: k = C sigma^m, K = k A.

.. math::  k_b(\\sigma) = C_b\\, \\sigma^{m_b}, \\qquad K_b = k_b\\, A_b

fitted per branch ``b`` (packing protocol) by least squares of ``log k`` on
``log sigma`` (sigma in Pa, C in W/(m K) at 1 Pa). ``A_b`` (trace 3) is the mean
normalised tensor K/k of the branch. Smooth Hertzian contacts give
``m = 1/3`` exactly on a lattice (``a ∝ F^(1/3)``, Eq. 14); random packings a
little more (the coordination number grows with stress); rough contacts more,
towards 1 at low stress (Eq. 16, ``R_s ∝ 1/F``).

Across branches, ``log C``, ``m`` and ``A`` are interpolated linearly in the
branch's mean porosity; valid between the lowest and highest branch porosity
(one branch: its porosity range widened by ``porosity_tolerance``) and within
the fitted stress range.

With ``porosity_at_stress`` (``fit(..., porosity_at_stress=True)``) each branch
also carries its porosity as a line in log sigma,
``phi_b(sigma) = a_b + c_b log sigma`` (least squares over its rungs), and the
interpolation across branches is linear in the branches' porosities *at the
query's stress*: a query at (sigma, phi_b(sigma)) is branch b's own power law,
and the accepted porosity at sigma is the band between the branches there.
A packing compacts with stress (phi falls by ~0.03 from 300 Pa to 3 kPa), so
the branches' mean porosities are not their porosities at any one stress: at
the top of the band a dense branch's mean can equal a loose branch's porosity
at that stress. Laws saved without it load and evaluate as before.

Fit quality per branch: ``r2`` (of log k), ``residuals`` (log k - fit),
``m_stderr`` (standard error of the slope), and ``m_replicates`` /
``m_replicate_std``: the exponent fitted to each replicate ladder separately,
whose spread is the honest uncertainty of ``m``.
"""
from __future__ import annotations

import math
import warnings
from typing import Any, Mapping

import numpy as np

from ._branches import LawRangeWarning, check_range, sym6, unsym6
from ._fit import line_fit, slice_table, table_source
from ._tabulated import TabulatedLaw

__all__ = ["PowerLaw", "fit_power"]


def fit_power(sigma: np.ndarray, k: np.ndarray) -> dict[str, Any]:
    """Least-squares fit of ``log k = log C + m log sigma``; returns C, m, r2, residuals, m_stderr."""
    x = np.log(np.asarray(sigma, dtype=float))
    y = np.log(np.asarray(k, dtype=float))
    if x.size < 2 or np.ptp(x) == 0:
        raise ValueError("a power-law fit needs at least two distinct stresses")
    if not np.all(np.isfinite(y)):
        raise ValueError("a power-law fit needs k > 0 at every stress")
    log_c, m, res, r2 = line_fit(x, y)
    dof = x.size - 2
    stderr = math.sqrt(float(np.sum(res ** 2)) / dof / float(np.sum((x - x.mean()) ** 2))) if dof > 0 else 0.0
    return {"C": math.exp(log_c), "m": m, "r2": r2, "residuals": res.tolist(), "m_stderr": stderr}


class PowerLaw(TabulatedLaw):
    """k = C sigma^m per porosity branch (see the module docstring).

    Args:
        params: per branch ``{"label", "porosity", "porosity_range", "C", "m", "A" (6 comps), "stress_range"}``.
        porosity_tolerance: see the module docstring.
    """

    form = "power"
    extrapolates_stress = True

    def __init__(self, params: list[dict[str, Any]], porosity_tolerance: float = 0.0, **kw: Any) -> None:
        super().__init__(**kw)
        if not params:
            raise ValueError("a power law needs at least one branch")
        self.params = sorted((dict(p) for p in params), key=lambda p: p["porosity"])
        fits = [p.get("porosity_fit") for p in self.params]
        if any(f is not None for f in fits) and not all(f is not None for f in fits):
            raise ValueError("power law: either every branch has a porosity_fit (phi = a + c log sigma) or none")
        self.porosity_tolerance = float(porosity_tolerance)
        self._phi = np.array([p["porosity"] for p in self.params], dtype=float)
        self._logC = np.log(np.array([p["C"] for p in self.params], dtype=float))
        self._m = np.array([p["m"] for p in self.params], dtype=float)
        self._A = np.array([p["A"] for p in self.params], dtype=float).reshape(-1, 6)
        if np.any(np.diff(self._phi) <= 0) and len(self._phi) > 1:
            raise ValueError("power-law branches must have distinct mean porosities")
        self._srange = (max(p["stress_range"][0] for p in self.params),
                        min(p["stress_range"][1] for p in self.params))
        if len(self.params) == 1:
            pr = self.params[0]["porosity_range"]
            self._prange = (pr[0] - self.porosity_tolerance, pr[1] + self.porosity_tolerance)
        else:
            self._prange = (float(self._phi[0]), float(self._phi[-1]))
        #: (B, 2) the branches' porosity lines (a, c): phi_b = a + c log sigma; None: the mean porosities
        self._pfit = None
        if fits[0] is not None and len(self.params) > 1:
            self._pfit = np.array([[float(p["porosity_fit"]["intercept"]), float(p["porosity_fit"]["slope"])]
                                   for p in self.params])
            if not np.all(np.isfinite(self._pfit)):
                raise ValueError("power law: porosity_fit intercept and slope must be finite")
            P = self._branch_porosity(np.log(np.array(self._srange, float)))
            self._prange = (float(P.min()), float(P.max()))

    @property
    def porosity_at_stress(self) -> bool:
        """True: the branches are interpolated by their porosity at the query's stress (``porosity_fit``)."""
        return self._pfit is not None

    def _branch_porosity(self, log_s: np.ndarray) -> np.ndarray:
        """(Q, B) each branch's porosity a_b + c_b log sigma at the (Q,) log stresses."""
        return self._pfit[None, :, 0] + self._pfit[None, :, 1] * np.asarray(log_s, float).reshape(-1, 1)

    def porosity_band(self, stress: Any) -> tuple[np.ndarray, np.ndarray]:
        """(lowest, highest) porosity the law accepts at each stress (Pa): the branches' porosities there
        (``porosity_at_stress``), else the validity range."""
        s = np.asarray(stress, float)
        if self._pfit is None:
            return np.full(s.shape, self._prange[0]), np.full(s.shape, self._prange[1])
        P = self._branch_porosity(np.log(s.reshape(-1)))
        return P.min(axis=1).reshape(s.shape), P.max(axis=1).reshape(s.shape)

    def clip(self, stress: Any, porosity: Any) -> tuple[np.ndarray, np.ndarray]:
        """(stress, porosity) moved into the validity region, silently; with ``porosity_at_stress`` the porosity
        into the band at the given stress (the stress as given: a power law extrapolates in it)."""
        if self._pfit is None:
            return super().clip(stress, porosity)
        s, p = np.broadcast_arrays(np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float))
        lo, hi = self.porosity_band(np.maximum(s, 1e-300))
        return np.clip(s, *self._srange), np.clip(p, lo, hi)

    @property
    def exponents(self) -> dict[str, float]:
        """Stress exponent m per branch label."""
        return {p["label"]: p["m"] for p in self.params}

    @classmethod
    def fit(cls, table: Any, select: Mapping[str, Any] | None = None, *, stress_variable: str = "target",
            porosity_tolerance: float = 0.0, clamp: bool = False, porosity_at_stress: bool = False) -> "PowerLaw":
        """Fit per packing branch of one slice of ``table``; ``porosity_at_stress``: each branch's porosity as a
        line in log sigma too, the branches interpolated by their porosities at the query's stress."""
        if not isinstance(porosity_at_stress, bool):
            raise ValueError(f"porosity_at_stress must be true or false, got {porosity_at_stress!r}")
        mask, c = slice_table(table, select, keep=("packing",), stress_variable=stress_variable)
        rows = np.flatnonzero(mask)
        params, quality = [], {}
        for label in dict.fromkeys(c["packing"].tolist()):
            m = c["packing"] == label
            sig, k = c["sigma"][m], c["k_mean"][m]
            f = fit_power(sig, k)
            A = np.mean(c["K_mean"][m] / k[:, None, None], axis=0)
            # exponent of each replicate ladder on its own: the spread of m
            rv = table.rves
            in_branch = np.isin(rv["point"], rows[m])
            m_rep = []
            for lad in dict.fromkeys(np.asarray(rv["ladder"])[in_branch].tolist()):
                sel = in_branch & (np.asarray(rv["ladder"]) == lad)
                if stress_variable == "target":
                    s_r = np.asarray(table.points["target_stress"])[rv["point"][sel]]
                else:
                    s_r = rv["mean_stress"][sel]
                if np.unique(s_r).size >= 2:
                    m_rep.append(fit_power(s_r, rv["k"][sel])["m"])
            q = {"r2": f["r2"], "residuals": f["residuals"], "m_stderr": f["m_stderr"], "m_replicates": m_rep,
                 "m_replicate_mean": float(np.mean(m_rep)) if m_rep else float("nan"),
                 "m_replicate_std": float(np.std(m_rep, ddof=1)) if len(m_rep) > 1 else float("nan"),
                 "n_points": int(m.sum())}
            quality[str(label)] = q
            params.append({"label": str(label), "porosity": float(np.mean(c["porosity_mean"][m])),
                           "porosity_range": [float(np.min(c["porosity_mean"][m])),
                                              float(np.max(c["porosity_mean"][m]))],
                           "C": f["C"], "m": f["m"], "A": sym6(A).tolist(),
                           "stress_range": [float(sig.min()), float(sig.max())]})
            if porosity_at_stress:
                if np.unique(sig).size < 2:
                    raise ValueError(f"porosity_at_stress needs two distinct stresses on branch {label!r}")
                a, b, res, _ = line_fit(np.log(sig), c["porosity_mean"][m])
                params[-1]["porosity_fit"] = {"intercept": float(a), "slope": float(b),
                                              "rms_residual": float(np.sqrt(np.mean(res ** 2)))}
        return cls(params, porosity_tolerance, clamp=clamp, source=table_source(table, select or {}, stress_variable, c),
                   quality=quality)

    def _values(self, stress, porosity, clamp, **kw):
        if kw:
            raise TypeError(f"unexpected arguments {sorted(kw)}")
        shape = np.broadcast(stress, porosity).shape
        s = np.broadcast_to(stress, shape).reshape(-1)
        p = np.broadcast_to(porosity, shape).reshape(-1)
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(p))):
            raise ValueError("power law: stress and porosity must be finite")
        if clamp == "porosity":  # k = C sigma^m continues past the end rungs; the porosity interpolation does not
            if np.any(s <= 0):
                raise ValueError("power law: stress must be > 0 Pa to extrapolate sigma^m")
            out = (s < self._srange[0]) | (s > self._srange[1])
            if np.any(out):
                warnings.warn(f"power law: stress {s[out][0]:g} Pa is outside the validity range "
                              f"[{self._srange[0]:g}, {self._srange[1]:g}] Pa ({int(out.sum())} of {s.size} points); "
                              "extrapolated", LawRangeWarning, stacklevel=4)
            clamp = True
        else:
            s = check_range(s, *self._srange, what="power law: stress", unit=" Pa", clamp=clamp, stacklevel=4)
        if self._pfit is not None:
            return self._values_at_stress(s, p, clamp, shape)
        p = check_range(p, *self._prange, what="power law: porosity", clamp=clamp, stacklevel=4)
        if len(self._phi) == 1:  # the one branch (weight 0 on its copy)
            zero = np.zeros(s.shape, np.int64)
            return self._blend(s, zero, zero, np.zeros(s.shape), shape)
        j = np.clip(np.searchsorted(self._phi, p, side="right") - 1, 0, len(self._phi) - 2)
        w = (p - self._phi[j]) / (self._phi[j + 1] - self._phi[j])
        return self._blend(s, j, j + 1, w, shape)

    def _blend(self, s: np.ndarray, b0: np.ndarray, b1: np.ndarray, w: np.ndarray, shape: tuple) -> np.ndarray:
        """K at stresses s (Q,) between branches b0 and b1 (Q,) with weight w (Q,) on b1: log C, m and A linear in w."""
        logC = (1 - w) * self._logC[b0] + w * self._logC[b1]
        m = (1 - w) * self._m[b0] + w * self._m[b1]
        A = (1 - w)[:, None] * self._A[b0] + w[:, None] * self._A[b1]
        k = np.exp(logC + m * np.log(s))
        return unsym6(k[:, None] * A).reshape(shape + (3, 3))

    def _values_at_stress(self, s: np.ndarray, p: np.ndarray, clamp: bool, shape: tuple) -> np.ndarray:
        """K with the branches interpolated by their porosities at each query's stress (``porosity_fit``)."""
        P = self._branch_porosity(np.log(s))  # (Q, B)
        lo, hi = P.min(axis=1), P.max(axis=1)
        bad = (p < lo) | (p > hi)
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            msg = (f"power law: porosity {p[i]:g} at stress {s[i]:g} Pa is outside the branches' porosities there "
                   f"[{lo[i]:.6g}, {hi[i]:.6g}] ({int(bad.sum())} of {p.size} points)")
            if not clamp:
                raise ValueError(msg + "; pass clamp=True to clamp with a warning")
            warnings.warn(msg + "; clamped", LawRangeWarning, stacklevel=4)
            p = np.clip(p, lo, hi)
        order = np.argsort(P, axis=1, kind="stable")
        Ps = np.take_along_axis(P, order, axis=1)
        rows = np.arange(p.size)
        j = np.clip(np.sum(Ps <= p[:, None], axis=1) - 1, 0, P.shape[1] - 2)
        b0, b1 = order[rows, j], order[rows, j + 1]
        p0, p1 = Ps[rows, j], Ps[rows, j + 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.clip(np.where(p1 > p0, (p - p0) / (p1 - p0), 0.0), 0.0, 1.0)
        return self._blend(s, b0, b1, w, shape)

    @property
    def validity(self) -> dict[str, tuple[float, float]]:
        return {"stress": self._srange, "porosity": self._prange}

    def to_dict(self) -> dict[str, Any]:
        d = self._base_dict()
        d["params"] = self.params
        d["porosity_tolerance"] = self.porosity_tolerance
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "PowerLaw":
        return cls(d["params"], d.get("porosity_tolerance", 0.0), clamp=d.get("clamp", False),
                   source=d.get("source"), quality=d.get("quality"))

    def describe(self) -> str:
        lines = [super().describe()]
        for p in self.params:
            q = self.quality.get(p["label"], {})
            def num(key: str, fmt: str) -> str:
                v = q.get(key)
                return "n/a" if v is None or not np.isfinite(v) else format(v, fmt)

            lines.append(f"  {p['label']}: phi {p['porosity']:.4f}, k = {p['C']:.6g} sigma^{p['m']:.6f}"
                         f"  (R^2 {num('r2', '.6f')}, m per replicate "
                         f"{num('m_replicate_mean', '.4f')} ± {num('m_replicate_std', '.2g')})")
        return "\n".join(lines)

