"""Stress and porosity fields on numpy points, and the law -> K tensor evaluation.

Everything works on points ``x`` of shape (3, N) (m), the layout dolfinx passes to
``Function.interpolate``; no dolfinx import here, so the fields are unit-testable alone.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np
from upscale.laws import ConstantLaw, law_from_dict, law_variables, load_law

from .expressions import parse_expression

from .config import Geometry, KMultiplier, PorosityField, StressField

__all__ = [
    "GeometryInfo", "evaluate_expression", "janssen_stress", "stress_pair", "stress_measure",
    "mueller1992_porosity", "exponential_porosity", "porosity", "resolve_law", "conductivity_values",
    "law_state_axes", "profile_coordinate", "profile_values", "k_multiplier",
]



@dataclass(frozen=True, slots=True)
class GeometryInfo:
    """What the fields need to know about the domain (m).

    Attributes:
        kind: geometry kind ("cylinder", "box", "interval", "file").
        lower: (3,) lower corner of the bounding box (m).
        upper: (3,) upper corner of the bounding box (m).
        radius: tube radius (m) for the cylinder (else the half-width in x/y).
        axis: (2,) x, y of the tube axis (m).
    """

    kind: str
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    radius: float
    axis: tuple[float, float]

    @classmethod
    def from_bounds(cls, geometry: Geometry, lower: np.ndarray, upper: np.ndarray) -> "GeometryInfo":
        lo, up = tuple(float(v) for v in lower), tuple(float(v) for v in upper)
        if geometry.kind == "cylinder":
            return cls("cylinder", lo, up, float(geometry.radius), (0.0, 0.0))  # type: ignore[arg-type]
        axis = (0.5 * (lo[0] + up[0]), 0.5 * (lo[1] + up[1]))
        radius = 0.5 * min(up[0] - lo[0], up[1] - lo[1]) if up[1] > lo[1] else 0.5 * (up[0] - lo[0])
        return cls(geometry.kind, lo, up, radius, axis)  # type: ignore[arg-type]

    def radial(self, x: np.ndarray) -> np.ndarray:
        """Distance from the tube axis (m)."""
        return np.hypot(x[0] - self.axis[0], x[1] - self.axis[1])

    def wall_distance(self, x: np.ndarray) -> np.ndarray:
        """Distance to the side wall (m): R - r in a tube, nearest x/y face in a box."""
        if self.kind == "cylinder":
            return np.maximum(self.radius - self.radial(x), 0.0)
        d = np.minimum(x[0] - self.lower[0], self.upper[0] - x[0])
        if self.upper[1] > self.lower[1]:
            d = np.minimum(d, np.minimum(x[1] - self.lower[1], self.upper[1] - x[1]))
        return np.maximum(d, 0.0)

    @property
    def hydraulic_radius(self) -> float:
        """A/P of the cross-section (m): R/2 for a tube, ab/(2(a+b)) for a box."""
        if self.kind == "cylinder":
            return 0.5 * self.radius
        a, b = self.upper[0] - self.lower[0], self.upper[1] - self.lower[1]
        if b <= 0:
            return 0.5 * a
        return a * b / (2.0 * (a + b))


def _check_expression(expr: str) -> Any:
    return parse_expression(expr)


def evaluate_expression(expr: str, x: np.ndarray, info: GeometryInfo | None = None, t: float = 0.0) -> np.ndarray:
    """Evaluate a user expression in x, y, z, r (m) and t (s) on points (3, N); returns (N,).

    Parsed and evaluated by :mod:`continuum.expressions` (a whitelist; nothing runs as Python).
    """
    expression = parse_expression(expr)
    r = info.radial(x) if info is not None else np.hypot(x[0], x[1])
    val = expression({"x": x[0], "y": x[1], "z": x[2], "r": r, "t": t})
    return np.broadcast_to(val, x.shape[1:]).copy()


def value_function(value: Any, info: GeometryInfo | None = None) -> Callable[[np.ndarray], np.ndarray]:
    """A number, expression string or callable f(x) as a function of points (3, N) -> (N,)."""
    if callable(value):
        return lambda x: np.broadcast_to(np.asarray(value(x), dtype=np.float64), x.shape[1:]).copy()
    if isinstance(value, str):
        _check_expression(value)
        return lambda x: evaluate_expression(value, x, info)
    v = float(value)
    return lambda x: np.full(x.shape[1], v)


def profile_coordinate(coordinate: str, x: np.ndarray, info: GeometryInfo) -> np.ndarray:
    """The coordinate (m) a ``kind = "profile"`` field is given along, at points x (3, N)."""
    if coordinate in ("x", "y", "z"):
        return np.asarray(x["xyz".index(coordinate)], dtype=np.float64)
    if coordinate == "r":
        return info.radial(x)
    if coordinate == "wall_distance":
        return info.wall_distance(x)
    raise ValueError(f"unknown profile coordinate {coordinate!r}")


def profile_values(at: Any, values: Any, coord: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation of (at, values) at ``coord``, constant (the end values) outside."""
    return np.interp(coord, np.asarray(at, dtype=np.float64), np.asarray(values, dtype=np.float64))


def janssen_stress(depth: np.ndarray, *, bulk_density: float, gravity: float, wall_friction: float,
                   lateral_ratio: float, hydraulic_radius: float, surcharge: float = 0.0
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Janssen (1895) vertical and horizontal stress (Pa) at ``depth`` (m) below the free surface.

    sigma_v = rho g R_h/(mu K) (1 - exp(-mu K d/R_h)) + q exp(-mu K d/R_h), sigma_h = K sigma_v;
    the frictionless limit mu -> 0 gives the hydrostatic rho g d + q.
    """
    d = np.maximum(np.asarray(depth, dtype=np.float64), 0.0)
    lam = wall_friction * lateral_ratio / hydraulic_radius  # 1/m
    if lam * float(np.max(d, initial=0.0)) < 1e-12:
        sv = bulk_density * gravity * d + surcharge
    else:
        decay = np.exp(-lam * d)
        sv = bulk_density * gravity / lam * (-np.expm1(-lam * d)) + surcharge * decay
    return sv, lateral_ratio * sv


def stress_pair(field: StressField, x: np.ndarray, info: GeometryInfo) -> tuple[np.ndarray, np.ndarray]:
    """(sigma_v, sigma_h) (Pa) at points x (3, N)."""
    n = x.shape[1]
    if field.kind == "uniform":
        s = np.full(n, float(field.value))
        return s, s.copy()
    if field.kind == "janssen":
        top = info.upper[2] if field.top is None else float(field.top)
        rh = info.hydraulic_radius if field.hydraulic_radius is None else float(field.hydraulic_radius)
        return janssen_stress(top - x[2], bulk_density=field.bulk_density, gravity=field.gravity,
                              wall_friction=field.wall_friction, lateral_ratio=field.lateral_ratio,
                              hydraulic_radius=rh, surcharge=field.surcharge)
    if field.kind == "profile":
        c = profile_coordinate(field.coordinate, x, info)
        sv = profile_values(field.at, field.values, c)
        sh = sv.copy() if field.horizontal_values is None else profile_values(field.at, field.horizontal_values, c)
        return sv, sh
    if field.kind == "expression":
        sv = evaluate_expression(field.vertical or "0", x, info)
        sh = evaluate_expression(field.horizontal, x, info) if field.horizontal else sv.copy()
        return sv, sh
    out = field.function(x)  # type: ignore[misc]
    if isinstance(out, tuple):
        sv, sh = (np.broadcast_to(np.asarray(o, dtype=np.float64), (n,)).copy() for o in out)
        return sv, sh
    s = np.broadcast_to(np.asarray(out, dtype=np.float64), (n,)).copy()
    return s, s.copy()


def stress_measure(sigma_v: np.ndarray, sigma_h: np.ndarray, measure: str) -> np.ndarray:
    """The scalar stress the law takes (Pa): mean = (sigma_v + 2 sigma_h)/3 (trace/3 of the
    axisymmetric stress diag(sigma_h, sigma_h, sigma_v)), or vertical, horizontal, max, min."""
    if measure == "mean":
        return (sigma_v + 2.0 * sigma_h) / 3.0
    if measure == "vertical":
        return np.asarray(sigma_v, dtype=np.float64)
    if measure == "horizontal":
        return np.asarray(sigma_h, dtype=np.float64)
    if measure == "max":
        return np.maximum(sigma_v, sigma_h)
    if measure == "min":
        return np.minimum(sigma_v, sigma_h)
    raise ValueError(f"unknown stress measure '{measure}'")


def mueller1992_porosity(wall_distance: np.ndarray, tube_diameter: float, particle_diameter: float,
                         bulk: float | None = None) -> np.ndarray:
    """Mueller (1992) radial porosity (-) at ``wall_distance`` (m) from the tube wall.

    phi = phi_b + (1 - phi_b) J0(a s) exp(-b s), s = wall_distance/d; phi_b defaults to
    0.365 + 0.220 d/D. Stated range D/d >= 2.61 (a ValueError below).
    """
    from scipy.special import j0

    ratio = tube_diameter / particle_diameter
    if ratio < 2.61:
        raise ValueError(f"Mueller (1992) needs tube/particle diameter ratio D/d >= 2.61, got {ratio:.3g}")
    a = 8.243 - 12.98 / (ratio - 3.156) if ratio <= 13.0 else 7.383 - 2.932 / (ratio - 9.864)
    b = 0.304 - 0.724 / ratio
    phib = 0.365 + 0.220 / ratio if bulk is None else float(bulk)
    s = np.maximum(np.asarray(wall_distance, dtype=np.float64), 0.0) / particle_diameter
    return phib + (1.0 - phib) * j0(a * s) * np.exp(-b * s)


def exponential_porosity(wall_distance: np.ndarray, particle_diameter: float, bulk: float,
                         decay: float = 6.0) -> np.ndarray:
    """Vortmeyer & Schuster (1983): phi = phi_b (1 + (1 - phi_b)/phi_b exp(-N s)), s = wall_distance/d."""
    s = np.maximum(np.asarray(wall_distance, dtype=np.float64), 0.0) / particle_diameter
    return bulk + (1.0 - bulk) * np.exp(-decay * s)


def porosity(field: PorosityField, x: np.ndarray, info: GeometryInfo) -> np.ndarray:
    """phi (-) at points x (3, N)."""
    n = x.shape[1]
    if field.kind == "uniform":
        return np.full(n, float(field.value))  # type: ignore[arg-type]
    if field.kind == "mueller1992":
        return mueller1992_porosity(info.wall_distance(x), 2.0 * info.radius, float(field.particle_diameter),  # type: ignore[arg-type]
                                    field.bulk)
    if field.kind == "exponential":
        return exponential_porosity(info.wall_distance(x), float(field.particle_diameter),  # type: ignore[arg-type]
                                    float(field.bulk if field.bulk is not None else field.value),  # type: ignore[arg-type]
                                    field.decay)
    if field.kind == "profile":
        return profile_values(field.at, field.values, profile_coordinate(field.coordinate, x, info))
    if field.kind == "expression":
        return evaluate_expression(field.expression or "0", x, info)
    return np.broadcast_to(np.asarray(field.function(x), dtype=np.float64), (n,)).copy()  # type: ignore[misc]


def k_multiplier(field: KMultiplier, x: np.ndarray, info: GeometryInfo) -> np.ndarray:
    """m (-) of :class:`KMultiplier` at points x (3, N): uniform, linear between ``at`` (``"profile"``) or
    piecewise constant on [edges[i], edges[i+1]) (``"steps"``); the end values outside; ``"product"``: the
    product of its factors."""
    n = x.shape[1]
    if field.kind == "product":
        out = np.ones(n)
        for f in field.factors:
            out = out * k_multiplier(f, x, info)
        return out
    if field.kind == "uniform":
        return np.full(n, float(field.value))
    c = profile_coordinate(field.coordinate, x, info)
    if field.kind == "profile":
        return profile_values(field.at, field.values, c)
    edges = np.asarray(field.edges, dtype=np.float64)
    i = np.clip(np.searchsorted(edges, c, side="right") - 1, 0, edges.size - 2)
    return np.asarray(field.values, dtype=np.float64)[i]


def resolve_law(spec: Any) -> Any:
    """Turn a material.law spec into an object with ``K(stress, porosity)``.

    Accepts a law object, a 3x3 nested list or a number (constant), an inline table (any
    ``upscale.laws.law_from_dict`` form; ``form`` defaults to "constant", which takes ``k`` or
    ``tensor`` in W/(m K)) or a law file path (``upscale.laws.load_law``).
    """
    if hasattr(spec, "K") and callable(spec.K):  # any object with K(stress, porosity)
        return spec
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return ConstantLaw(float(spec))
    if isinstance(spec, (list, tuple)):
        return ConstantLaw(np.asarray(spec, dtype=np.float64))
    if isinstance(spec, Mapping):
        return law_from_dict({"form": "constant", **spec})
    if isinstance(spec, (str, os.PathLike)):
        return load_law(spec)
    raise ValueError(f"material.law must be a law object, file path, table or 3x3 tensor, got {type(spec).__name__}")


def law_state_axes(law: Any) -> tuple[str, ...]:
    """The state arguments of ``law.K`` besides stress and porosity: "temperature" (K), "gas_pressure" (Pa)."""
    return tuple(a for a in ("temperature", "gas_pressure") if a in law_variables(law))


def conductivity_values(law: Any, stress: np.ndarray, phi: np.ndarray, gdim: int,
                        state: Mapping[str, np.ndarray] | None = None, *, extrapolate_stress: bool = False
                        ) -> np.ndarray:
    """K (N, gdim, gdim) (W/(m K)) from one vectorised law call on (N,) stress (Pa) and porosity (-)
    and, for a law of the gas state, ``state`` = {"temperature": (N,) K, "gas_pressure": (N,) Pa}.
    ``extrapolate_stress``: an upscale law is asked to extrapolate in stress (``clamp="porosity"``; the
    porosity is already in its band); any other law object is called as it is."""
    kw = dict(state or {})
    if extrapolate_stress and getattr(law, "extrapolates_stress", None) is not None:
        kw["clamp"] = "porosity"  # upscale's tabulated laws: a power law extrapolates, the others refuse
    K = np.asarray(law.K(stress, phi, **kw), dtype=np.float64)
    n = stress.shape[0]
    if K.shape != (n, 3, 3):
        try:
            K = np.broadcast_to(K, (n, 3, 3))
        except ValueError:
            raise ValueError(f"law.K returned shape {K.shape}, expected ({n}, 3, 3)") from None
    if not np.all(np.isfinite(K)):
        raise ValueError("law.K returned non-finite conductivities; check the stress/porosity/temperature ranges")
    return np.ascontiguousarray(K[:, :gdim, :gdim])
