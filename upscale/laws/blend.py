"""Two laws blended in log sigma: one below a stress band, the other above it.

.. math::  K(\\sigma, \\phi) = (1 - w(\\sigma))\\, K_{low}(\\sigma, \\phi) + w(\\sigma)\\, K_{high}(\\sigma, \\phi)

with :math:`t = \\ln(\\sigma/\\sigma_{lo}) / \\ln(\\sigma_{hi}/\\sigma_{lo})` clipped to [0, 1] and the
smoothstep :math:`w = 3t^2 - 2t^3`: exactly the ``low`` law at sigma <= sigma_lo, exactly the ``high`` law at
sigma >= sigma_hi, w = 1/2 at the band's geometric mean sqrt(sigma_lo sigma_hi), K and dK/d ln sigma continuous
everywhere. The tensor mixture of two symmetric positive definite tensors with weights in [0, 1] is symmetric
positive definite. A quantity known on each side (the RVEs' spread of k, say) is blended with the same weight
(:meth:`BlendLaw.blend`), so it too is defined at every stress.

Each law is evaluated only where its weight is > 0: outside the band, a query outside the other law's validity
is not an error. The use it was made for (docs/scenes.md, round 9): deposited RVEs (``packing = [{kind =
"deposit"}]``) below the band, where a poured bed keeps its deep coordination and an isotropically compressed
periodic RVE does not, and the periodic RVEs' law above it.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from numpy.typing import ArrayLike

from .._mapping import check_keys
from ..store import atomic_write_json

__all__ = ["BlendLaw"]


def _positive(name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ValueError(f"blend law: {name} must be a finite stress > 0 Pa, got {v!r}")
    return float(v)


class BlendLaw:
    """``low`` below ``stress_lo``, ``high`` above ``stress_hi``, a smoothstep in log sigma between (module docstring).

    Args:
        low: the law at low stress (any object with ``K(stress, porosity, **kw)``; an upscale law to be saved).
        high: the law at high stress.
        stress_lo: where the blend begins (Pa; the weight of ``high`` is 0 at and below it).
        stress_hi: where it ends (Pa, > stress_lo; the weight of ``high`` is 1 at and above it).
    """

    form = "blend"

    def __init__(self, low: Any, high: Any, stress_lo: float, stress_hi: float) -> None:
        lo, hi = _positive("stress_lo", stress_lo), _positive("stress_hi", stress_hi)
        if not lo < hi:
            raise ValueError(f"blend law: stress_lo ({lo:g} Pa) must be below stress_hi ({hi:g} Pa)")
        for name, law in (("low", low), ("high", high)):
            if not callable(getattr(law, "K", None)):
                raise ValueError(f"blend law: {name} must be a law (an object with K(stress, porosity))")
        vl, vh = tuple(getattr(low, "variables", ("stress", "porosity"))), \
            tuple(getattr(high, "variables", ("stress", "porosity")))
        if vl != vh:
            raise ValueError(f"blend law: the two laws take different arguments ({', '.join(vl)} against "
                             f"{', '.join(vh)}); blend laws of the same variables")
        self.low, self.high = low, high
        self.stress_lo, self.stress_hi = lo, hi
        self.variables = vl
        self.clamp = bool(getattr(low, "clamp", False)) and bool(getattr(high, "clamp", False))

    @property
    def extrapolates_stress(self) -> bool:
        """Whether ``clamp="porosity"`` is defined: both laws extrapolate in stress (two power laws)."""
        return bool(getattr(self.low, "extrapolates_stress", False)) and \
            bool(getattr(self.high, "extrapolates_stress", False))

    def weight(self, stress: ArrayLike) -> np.ndarray:
        """The high law's weight w(sigma) in [0, 1] at ``stress`` (Pa): 0 at and below stress_lo, 1 at and above
        stress_hi, 3t^2 - 2t^3 of t = ln(sigma/stress_lo) / ln(stress_hi/stress_lo) between."""
        s = np.asarray(stress, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.log(np.maximum(s, 1e-300) / self.stress_lo) / math.log(self.stress_hi / self.stress_lo)
        t = np.clip(t, 0.0, 1.0)
        return t * t * (3.0 - 2.0 * t)

    def blend(self, stress: ArrayLike, low_value: ArrayLike, high_value: ArrayLike) -> np.ndarray:
        """(1 - w) low_value + w high_value at ``stress`` (Pa): any quantity known on both sides (e.g. the RVEs'
        spread of k), blended as K is. Where w is 0 (1) the high (low) value is not read: it may be NaN."""
        w = self.weight(stress)
        a, b = np.broadcast_arrays(np.asarray(low_value, float), np.asarray(high_value, float))
        out = np.where(w >= 1.0, b, np.where(w <= 0.0, a, (1.0 - w) * a + w * b))
        return out

    def K(self, stress: ArrayLike, porosity: ArrayLike, **kw: Any) -> np.ndarray:
        """ETC tensor (..., 3, 3) in W/(m K) at broadcastable ``stress`` (Pa) and ``porosity`` (-); keywords
        (``clamp``, ``temperature``, ``gas_pressure``) go to both laws, each evaluated where its weight is > 0
        (``clamp`` only to the laws that take it: a constant law has no range). ``clamp="porosity"`` needs both
        laws to extrapolate in stress (:attr:`extrapolates_stress`), else ValueError."""
        clamp = kw.pop("clamp", None)
        if clamp == "porosity" and not self.extrapolates_stress:
            raise ValueError("this blend law cannot extrapolate in stress (clamp='porosity'): both of its laws must "
                             "(power laws); use clamp=True to clip the stress too")
        s = np.asarray(stress, dtype=float)
        p = np.asarray(porosity, dtype=float)
        arrays = [s, p] + [np.asarray(v, float) for k, v in kw.items() if k in ("temperature", "gas_pressure")
                           and v is not None]
        shape = np.broadcast(*arrays).shape
        flat = lambda a: np.broadcast_to(np.asarray(a, float), shape).reshape(-1)  # noqa: E731
        sf, pf = flat(s), flat(p)
        if not np.all(np.isfinite(sf)):
            raise ValueError("blend law: stress must be finite")
        state = {k: (flat(v) if k in ("temperature", "gas_pressure") and v is not None else v) for k, v in kw.items()}
        w = self.weight(sf)
        out = np.zeros((sf.size, 3, 3))
        for law, sel, wt in ((self.low, w < 1.0, 1.0 - w), (self.high, w > 0.0, w)):
            if not np.any(sel):
                continue
            sub = {k: (v[sel] if isinstance(v, np.ndarray) and v.shape == sf.shape else v) for k, v in state.items()}
            if clamp is not None and hasattr(law, "extrapolates_stress"):  # an upscale law (a ConstantLaw: no clamp)
                sub["clamp"] = clamp
            out[sel] += wt[sel, None, None] * np.asarray(law.K(sf[sel], pf[sel], **sub), float).reshape(-1, 3, 3)
        return out.reshape(shape + (3, 3))

    def k(self, stress: ArrayLike, porosity: ArrayLike, **kw: Any) -> np.ndarray:
        """Isotropic part trace(K)/3 (...) in W/(m K); same arguments as :meth:`K`."""
        return np.trace(self.K(stress, porosity, **kw), axis1=-2, axis2=-1) / 3.0

    @property
    def validity(self) -> dict[str, tuple[float, float]]:
        """{"stress": the low law's lower bound to the high law's upper bound, "porosity": the union of the two
        laws' ranges (at a given stress the law that governs it sets the band: :meth:`clip`), state axes: the
        intersection}."""
        vl = getattr(self.low, "validity", None) or {}
        vh = getattr(self.high, "validity", None) or {}
        out: dict[str, tuple[float, float]] = {}
        if "stress" in vl and "stress" in vh:
            out["stress"] = (float(vl["stress"][0]), float(vh["stress"][1]))
        if "porosity" in vl and "porosity" in vh:
            out["porosity"] = (float(min(vl["porosity"][0], vh["porosity"][0])),
                               float(max(vl["porosity"][1], vh["porosity"][1])))
        for a in set(vl) & set(vh) - {"stress", "porosity"}:
            out[a] = (float(max(vl[a][0], vh[a][0])), float(min(vl[a][1], vh[a][1])))
        return out

    def clip(self, stress: ArrayLike, porosity: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(stress, porosity) moved into the validity region, silently: the stress into :attr:`validity`'s, the
        porosity into the band of the law that weighs most at that stress (the low law for w < 1/2)."""
        s, p = np.broadcast_arrays(np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float))
        s, p = s.copy(), p.copy()
        lo_first = self.weight(s) < 0.5
        for law, sel in ((self.low, lo_first), (self.high, ~lo_first)):
            if np.any(sel):
                if callable(getattr(law, "clip", None)):
                    _, p[sel] = law.clip(s[sel], p[sel])
                elif "porosity" in (getattr(law, "validity", None) or {}):
                    p[sel] = np.clip(p[sel], *law.validity["porosity"])
        v = self.validity
        if "stress" in v:
            s = np.clip(s, *v["stress"])
        return s, p

    def to_dict(self) -> dict[str, Any]:
        return {"format": "granetc-law", "format_version": 1, "form": self.form,
                "stress_lo": self.stress_lo, "stress_hi": self.stress_hi,
                "low": self.low.to_dict(), "high": self.high.to_dict(),
                "validity": {k: list(v) for k, v in self.validity.items()},
                "units": {"stress": "Pa", "porosity": "1", "K": "W/(m K)"}}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "BlendLaw":
        """From ``to_dict``: ``{"form": "blend", "stress_lo": Pa, "stress_hi": Pa, "low": {law}, "high": {law}}``."""
        from . import law_from_dict

        check_keys("blend law", d, ("format", "format_version", "form", "stress_lo", "stress_hi", "low", "high",
                                    "validity", "units"))
        for key in ("low", "high"):
            if not isinstance(d[key], Mapping):
                raise ValueError(f"blend law: {key!r} must be a law's table (its to_dict), got {type(d[key]).__name__}")
        return cls(law_from_dict(d["low"]), law_from_dict(d["high"]), d["stress_lo"], d["stress_hi"])

    def save(self, path: str) -> None:
        """Write as JSON (atomically); read back with ``upscale.laws.load_law``."""
        atomic_write_json(path, self.to_dict(), nan_as_null=True, sort_keys=False)

    def describe(self) -> str:
        lines = [f"blend law: the low law up to {self.stress_lo:g} Pa, the high law from {self.stress_hi:g} Pa, "
                 "a smoothstep in log sigma between"]
        for name, law in (("low", self.low), ("high", self.high)):
            d = law.describe() if callable(getattr(law, "describe", None)) else repr(law)
            lines += [f"  {name}: " + d.splitlines()[0]] + ["  " + ln for ln in d.splitlines()[1:]]
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"<BlendLaw {self.stress_lo:g}..{self.stress_hi:g} Pa of {self.low!r} and {self.high!r}>"
