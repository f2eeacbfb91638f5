"""Declarative bed problem: frozen dataclasses that map one-to-one onto the bed TOML tables.

A scene file ``kind = "bed"`` has the tables ``[geometry]``, ``[material]``, ``[stress]``,
``[porosity]``, ``[gas]`` (gas-filled beds whose law has a gas-pressure axis), ``[[bc]]`` (one per tagged boundary), ``[source]``, ``[solver]``, ``[time]``
(transient only) and ``[output]``; ``BedConfig.from_mapping(toml_dict)`` builds the whole
problem and rejects unknown keys with a "did you mean" hint. See docs/continuum.md.
All values are SI: m, Pa, K, W/(m K), W/m^2, W/m^3, kg/m^3, J/(kg K), s.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

__all__ = [
    "Geometry", "StressField", "PorosityField", "GasField", "Material", "BoundaryCondition", "Source",
    "SolverSettings", "TimeSettings", "Output", "BedConfig", "STRESS_MEASURES", "PROFILE_COORDINATES",
]

#: how the (vertical, horizontal) stress pair becomes the scalar the law takes (Pa)
STRESS_MEASURES = ("mean", "vertical", "horizontal", "max", "min")

Value = float | str  # a number or an expression in x, y, z, r (see continuum.fields)


def _reject_unknown(where: str, d: Mapping[str, Any], names: Sequence[str]) -> None:
    """The unknown-key check of continuum: ValueError on the first key of ``d`` not in ``names``,
    with a "did you mean" hint (or the valid keys when nothing is close)."""
    for key in d:
        if key not in names:
            hint = difflib.get_close_matches(str(key), list(names), n=1)
            tip = f"; did you mean '{hint[0]}'?" if hint else f"; valid keys: {', '.join(names)}"
            raise ValueError(f"unknown key '{key}' in {where}{tip}")


def _check_choice(what: str, value: str, choices: Sequence[str]) -> None:
    if value not in choices:
        hint = difflib.get_close_matches(str(value), list(choices), n=1)
        tip = f" (did you mean '{hint[0]}'?)" if hint else ""
        raise ValueError(f"{what} must be one of {', '.join(choices)}, got '{value}'{tip}")


def _positive(what: str, value: float | None, unit: str, allow_none: bool = True, strict: bool = True) -> None:
    if value is None:
        if not allow_none:
            raise ValueError(f"{what} is required ({unit})")
        return
    v = float(value)
    if not math.isfinite(v) or (v <= 0 if strict else v < 0):
        raise ValueError(f"{what} must be {'>' if strict else '>='} 0 {unit}, got {value}")


#: coordinates a ``kind = "profile"`` field may be given along: x, y, z (m), r (distance from the tube axis
#: or the box's vertical centre line, m) and wall_distance (to the nearest side wall, m: R - r in a tube,
#: the nearest x/y face in a box)
PROFILE_COORDINATES = ("x", "y", "z", "r", "wall_distance")


def _check_profile(where: str, coordinate: str, at: Any, values: Any, *, what: str, lo: float, hi: float | None,
                   unit: str) -> None:
    """A profile's coordinates (strictly increasing, finite, m) and values (same length, in [lo, hi))."""
    _check_choice(f"{where}.coordinate", coordinate, PROFILE_COORDINATES)
    if at is None or values is None:
        raise ValueError(f"{where}.kind = 'profile' needs {where}.at (coordinates along {where}.coordinate, m) and "
                         f"{where}.{what} (one value per coordinate)")
    try:
        a = [float(v) for v in at]
        b = [float(v) for v in values]
    except (TypeError, ValueError):
        raise ValueError(f"{where}.at and {where}.{what} must be lists of numbers") from None
    if len(a) < 2 or len(a) != len(b):
        raise ValueError(f"{where}.at and {where}.{what} need the same length >= 2, got {len(a)} and {len(b)}")
    if not all(math.isfinite(v) for v in a + b):
        raise ValueError(f"{where}.at and {where}.{what} must be finite")
    if any(y <= x for x, y in zip(a, a[1:])):
        raise ValueError(f"{where}.at must be strictly increasing (m), got {a}")
    bad = [v for v in b if v < lo or (hi is not None and v >= hi)]
    if bad:
        rng = f"[{lo:g}, {hi:g})" if hi is not None else f">= {lo:g}"
        raise ValueError(f"{where}.{what} must be {rng} {unit}, got {bad[0]}")


def _is_value(v: Any) -> bool:
    return isinstance(v, (int, float, str)) and not isinstance(v, bool) or callable(v)


class _FromMapping:
    """``from_mapping(d)``: keyword construction that rejects unknown keys; lists become tuples."""

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> Any:
        if not isinstance(d, Mapping):
            raise ValueError(f"[{cls.__name__}] must be a table, got {type(d).__name__}")
        _reject_unknown(f"[{cls.__name__}]", d, [f.name for f in dataclasses.fields(cls)])
        kw = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()}
        return cls(**kw)


@dataclass(frozen=True, slots=True)
class Geometry(_FromMapping):
    """Where the bed is and how it is meshed.

    Attributes:
        kind: "cylinder" (packed-bed tube along z from 0 to ``height``; tags bottom, top, wall),
            "box" (``lower`` .. ``upper``; tags xmin, xmax, ymin, ymax, bottom, top),
            "interval" (1-D slab ``lower[0]`` .. ``upper[0]``; tags xmin, xmax) or
            "file" (a gmsh .msh/.geo with physical names, or any meshio format; see docs).
        radius: cylinder radius (m).
        height: cylinder height (m).
        lower: box/interval lower corner (m).
        upper: box/interval upper corner (m).
        mesh_size: target element size (m); default radius/4 (cylinder) or extent/8.
        cells: cells per direction for the structured (builtin) box/interval mesher.
        mesher: "builtin" (structured dolfinx mesh) or "gmsh" for box/interval; the cylinder and
            files always go through gmsh.
        path: mesh file for kind "file" (relative to the scene file).
    """

    kind: str = "cylinder"
    radius: float = 0.05
    height: float = 0.2
    lower: tuple[float, ...] = (0.0, 0.0, 0.0)
    upper: tuple[float, ...] = (1.0, 1.0, 1.0)
    mesh_size: float | None = None
    cells: tuple[int, ...] | None = None
    mesher: str = "builtin"
    path: str | None = None

    def __post_init__(self) -> None:
        _check_choice("geometry.kind", self.kind, ("cylinder", "box", "interval", "file"))
        _check_choice("geometry.mesher", self.mesher, ("builtin", "gmsh"))
        _positive("geometry.radius", self.radius, "m")
        _positive("geometry.height", self.height, "m")
        _positive("geometry.mesh_size", self.mesh_size, "m")
        if self.kind == "file" and not self.path:
            raise ValueError("geometry.kind = 'file' needs geometry.path (a .msh, .geo or meshio-readable file)")
        if self.kind in ("box", "interval"):
            n = 1 if self.kind == "interval" else 3
            if len(self.lower) < n or len(self.upper) < n:
                raise ValueError(f"geometry.lower/upper need {n} coordinates (m) for a {self.kind}")
            if any(self.upper[i] <= self.lower[i] for i in range(n)):
                raise ValueError(f"geometry.upper must exceed geometry.lower in every direction, got "
                                 f"{self.lower} .. {self.upper}")
        if self.cells is not None:
            if any(int(c) < 1 for c in self.cells):
                raise ValueError(f"geometry.cells must be >= 1 per direction, got {self.cells}")

    @property
    def dim(self) -> int:
        """Topological dimension (1 for an interval, else 3; files: 3)."""
        return 1 if self.kind == "interval" else 3

    def with_mesh_size(self, h: float) -> "Geometry":
        """A copy with another mesh size (m); clears ``cells`` so the size is used."""
        return dataclasses.replace(self, mesh_size=float(h), cells=None)


@dataclass(frozen=True, slots=True)
class StressField(_FromMapping):
    r"""The stress the law sees, sigma(x) (Pa, compressive positive).

    ``kind = "janssen"`` is Janssen's (1895) silo solution for a bed under gravity with wall
    friction. At depth :math:`d = z_{top} - z` below the free surface,

    .. math::
        \sigma_v(d) = \frac{\rho_b g R_h}{\mu_w K}\left(1 - e^{-\mu_w K d / R_h}\right)
                    + q\, e^{-\mu_w K d / R_h}, \qquad \sigma_h = K \sigma_v,

    with bulk density :math:`\rho_b` (kg/m^3), gravity g (m/s^2), wall friction coefficient
    :math:`\mu_w` (-), Janssen ratio :math:`K = \sigma_h/\sigma_v` (-), hydraulic radius
    :math:`R_h = A/P` (m; D/4 for a tube) and top surcharge q (Pa). Janssen, H.A. (1895)
    "Versuche über Getreidedruck in Silozellen", Z. Ver. Dtsch. Ing. 39, 1045-1049.

    ``kind = "profile"`` is data: sigma_v (``values``) and sigma_h (``horizontal_values``, default the
    same) given at the coordinates ``at`` along one ``coordinate`` (x, y, z, r or wall_distance, m),
    linearly interpolated between them and held constant (the end values) outside them; e.g. the binned
    stress of a DEM bed (granetc's compare kind).

    Attributes:
        kind: "uniform", "janssen", "profile" or "expression"/"function" (user-given).
        value: uniform stress (Pa), used as both sigma_v and sigma_h.
        bulk_density: rho_b (kg/m^3).
        gravity: g (m/s^2).
        wall_friction: mu_w (-).
        lateral_ratio: Janssen K (-), e.g. Jaky 1 - sin(phi_internal).
        surcharge: q at the free surface (Pa).
        hydraulic_radius: A/P (m); default from the geometry (R/2 for the cylinder).
        top: z of the free surface (m); default the top of the mesh.
        vertical: sigma_v(x, y, z, r) expression (Pa) for kind "expression".
        horizontal: sigma_h expression (Pa); default = vertical.
        function: Python callable f(x) with x (3, N) returning sigma (N,) or (sigma_v, sigma_h).
        coordinate: the profile's coordinate: "x", "y", "z" (default), "r" or "wall_distance".
        at: the profile's coordinates (m), strictly increasing.
        values: sigma_v (Pa) at ``at``.
        horizontal_values: sigma_h (Pa) at ``at``; default ``values``.
        measure: scalar fed to the law: "mean" (sigma_v + 2 sigma_h)/3 (default), "vertical",
            "horizontal", "max" or "min".
    """

    kind: str = "uniform"
    value: float = 0.0
    bulk_density: float = 1600.0
    gravity: float = 9.81
    wall_friction: float = 0.3
    lateral_ratio: float = 0.4
    surcharge: float = 0.0
    hydraulic_radius: float | None = None
    top: float | None = None
    vertical: str | None = None
    horizontal: str | None = None
    function: Callable[..., Any] | None = None
    coordinate: str = "z"
    at: tuple[float, ...] | None = None
    values: tuple[float, ...] | None = None
    horizontal_values: tuple[float, ...] | None = None
    measure: str = "mean"

    def __post_init__(self) -> None:
        _check_choice("stress.kind", self.kind, ("uniform", "janssen", "profile", "expression", "function"))
        if self.kind == "profile":
            _check_profile("stress", self.coordinate, self.at, self.values, what="values", lo=0.0, hi=None, unit="Pa")
            if self.horizontal_values is not None:
                _check_profile("stress", self.coordinate, self.at, self.horizontal_values, what="horizontal_values",
                               lo=0.0, hi=None, unit="Pa")
        elif self.at is not None or self.values is not None or self.horizontal_values is not None:
            raise ValueError("stress.at, stress.values and stress.horizontal_values are read only by "
                             "stress.kind = 'profile'")
        _check_choice("stress.measure", self.measure, STRESS_MEASURES)
        _positive("stress.value", self.value, "Pa", strict=False)
        _positive("stress.bulk_density", self.bulk_density, "kg/m^3", strict=False)
        _positive("stress.gravity", self.gravity, "m/s^2", strict=False)
        _positive("stress.wall_friction", self.wall_friction, "(-)", strict=False)
        _positive("stress.lateral_ratio", self.lateral_ratio, "(-)")
        _positive("stress.surcharge", self.surcharge, "Pa", strict=False)
        _positive("stress.hydraulic_radius", self.hydraulic_radius, "m")
        if self.kind == "expression" and not self.vertical:
            raise ValueError("stress.kind = 'expression' needs stress.vertical, e.g. '1600*9.81*(0.2 - z)'")
        if self.kind == "function" and not callable(self.function):
            raise ValueError("stress.kind = 'function' needs stress.function, a callable f(x) -> sigma (Pa)")


@dataclass(frozen=True, slots=True)
class PorosityField(_FromMapping):
    r"""Porosity phi(x) (-).

    ``kind = "mueller1992"`` is the near-wall oscillation of Mueller (1992), Powder Technol. 72,
    269-275, for spheres of diameter d in a tube of diameter D (2.61 <= D/d; the bulk value is
    the correlation's unless ``value`` is given):

    .. math::
        \phi = \phi_b + (1 - \phi_b)\, J_0(a s)\, e^{-b s},\quad s = (R - r)/d,\quad
        \phi_b = 0.365 + 0.220\,\frac{d}{D},\quad b = 0.304 - 0.724\,\frac{d}{D},

    with a = 8.243 - 12.98/(D/d - 3.156) for D/d <= 13 and a = 7.383 - 2.932/(D/d - 9.864) above.
    ``kind = "exponential"`` is Vortmeyer & Schuster (1983), Chem. Eng. Sci. 38, 1691:
    :math:`\phi = \phi_b [1 + \frac{1-\phi_b}{\phi_b} e^{-N s}]` with N = ``decay`` (6), so phi = 1
    at the wall. For a box the wall distance is to the nearest side (x/y) face.
    ``kind = "profile"`` is data: phi given at the coordinates ``at`` along one ``coordinate``
    (x, y, z, r or wall_distance, m), linearly interpolated and held constant (the end values) outside.

    Attributes:
        kind: "uniform", "mueller1992", "exponential", "profile", "expression" or "function".
        value: uniform porosity (-); the exponential profile's bulk value unless ``bulk`` is set.
        bulk: bulk porosity far from the wall (-); for mueller1992 None means the correlation's.
        particle_diameter: d (m) for the near-wall profiles.
        decay: N (-) of the exponential profile.
        expression: phi(x, y, z, r) for kind "expression".
        function: callable f(x) with x (3, N) returning phi (N,).
        coordinate: the profile's coordinate: "x", "y", "z" (default), "r" or "wall_distance".
        at: the profile's coordinates (m), strictly increasing.
        values: phi (-) at ``at``, each in [0, 1).
    """

    kind: str = "uniform"
    value: float | None = 0.4
    bulk: float | None = None
    particle_diameter: float | None = None
    decay: float = 6.0
    expression: str | None = None
    function: Callable[..., Any] | None = None
    coordinate: str = "z"
    at: tuple[float, ...] | None = None
    values: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        _check_choice("porosity.kind", self.kind,
                      ("uniform", "mueller1992", "exponential", "profile", "expression", "function"))
        if self.kind == "profile":
            _check_profile("porosity", self.coordinate, self.at, self.values, what="values", lo=0.0, hi=1.0,
                           unit="(-)")
        elif self.at is not None or self.values is not None:
            raise ValueError("porosity.at and porosity.values are read only by porosity.kind = 'profile'")
        if self.value is not None and not 0.0 <= float(self.value) < 1.0:
            raise ValueError(f"porosity.value must be in [0, 1), got {self.value}")
        if self.kind == "uniform" and self.value is None:
            raise ValueError("porosity.kind = 'uniform' needs porosity.value in [0, 1)")
        if self.kind in ("mueller1992", "exponential"):
            _positive("porosity.particle_diameter", self.particle_diameter, "m", allow_none=False)
        if self.bulk is not None and not 0.0 < float(self.bulk) < 1.0:
            raise ValueError(f"porosity.bulk must be in (0, 1), got {self.bulk}")
        if self.kind == "exponential" and self.value is None and self.bulk is None:
            raise ValueError("porosity.kind = 'exponential' needs the bulk porosity porosity.bulk")
        _positive("porosity.decay", self.decay, "(-)")
        if self.kind == "expression" and not self.expression:
            raise ValueError("porosity.kind = 'expression' needs porosity.expression, e.g. '0.4 + 0.1*exp(-r)'")
        if self.kind == "function" and not callable(self.function):
            raise ValueError("porosity.kind = 'function' needs porosity.function, a callable f(x) -> phi")


@dataclass(frozen=True, slots=True)
class KMultiplier(_FromMapping):
    """A dimensionless multiplier m(x) > 0 on the law's tensor: K(x) = m(x) K_law(sigma(x), phi(x)).

    For what a law of (sigma, phi) does not carry, e.g. a measured near-wall layer (the wall-zone model of
    packed beds, an effective conductivity that varies near the wall: Tsotsas & Schluender 1990, Winterberg &
    Tsotsas 2000). ``kind = "profile"`` is linear between the points ``at`` and held at the end values outside
    (as the porosity profile); ``kind = "steps"`` is piecewise constant: ``values[i]`` on
    [``edges[i]``, ``edges[i+1]``), the end values outside; ``kind = "product"`` is the product of the
    ``factors`` (each a multiplier table of its own, e.g. steps along x times steps along y: a near-wall layer
    at the heated walls and one along the side walls; a product m_x(x) m_y(y) keeps a 1-D field along x
    exact, the side layers conducting in parallel). m is evaluated where K is (the DG0 cell midpoints, or
    the DG1 nodes).

    Attributes:
        kind: "uniform", "profile", "steps" or "product".
        value: the uniform multiplier (-).
        coordinate: the profile's coordinate: "x", "y", "z" (default), "r" or "wall_distance".
        at: the profile's coordinates (m), strictly increasing (kind "profile").
        edges: the steps' edges (m), strictly increasing, one more than ``values`` (kind "steps").
        values: m (-) at ``at``, or on each step; each > 0.
        factors: the multipliers (tables or :class:`KMultiplier`) whose product is m (kind "product", at least
            one; a factor may not be a product itself).
    """

    kind: str = "uniform"
    value: float = 1.0
    coordinate: str = "z"
    at: tuple[float, ...] | None = None
    edges: tuple[float, ...] | None = None
    values: tuple[float, ...] | None = None
    factors: tuple["KMultiplier", ...] | None = None

    def __post_init__(self) -> None:
        _check_choice("k_multiplier.kind", self.kind, ("uniform", "profile", "steps", "product"))
        if self.kind == "product":
            if self.at is not None or self.edges is not None or self.values is not None:
                raise ValueError("k_multiplier.kind = 'product' takes factors (multiplier tables), not at/edges/values")
            if not self.factors or isinstance(self.factors, (str, Mapping)):
                raise ValueError("k_multiplier.kind = 'product' needs factors: a list of multiplier tables, e.g. "
                                 "[{kind = 'steps', coordinate = 'x', ...}, {kind = 'steps', coordinate = 'y', ...}]")
            fs = tuple(f if isinstance(f, KMultiplier) else KMultiplier.from_mapping(f) for f in self.factors)
            if any(f.kind == "product" for f in fs):
                raise ValueError("k_multiplier.factors may not be products themselves (list their factors instead)")
            object.__setattr__(self, "factors", fs)
        elif self.factors is not None:
            raise ValueError("k_multiplier.factors is read only by kind = 'product'")
        if isinstance(self.value, bool) or not isinstance(self.value, (int, float)) \
                or not (math.isfinite(self.value) and self.value > 0):
            raise ValueError(f"k_multiplier.value must be a finite number > 0 (-), got {self.value!r}")
        if self.kind == "profile":
            if self.edges is not None:
                raise ValueError("k_multiplier.edges is read only by kind = 'steps' (a profile takes 'at')")
            _check_profile("k_multiplier", self.coordinate, self.at, self.values, what="values", lo=0.0, hi=None,
                           unit="(-)")
        elif self.kind == "steps":
            if self.at is not None:
                raise ValueError("k_multiplier.at is read only by kind = 'profile' (steps take 'edges')")
            if self.edges is None or self.values is None or len(self.edges) != len(self.values) + 1:
                raise ValueError("k_multiplier.kind = 'steps' needs edges (m, strictly increasing) and values (-), "
                                 "one value per step: len(edges) = len(values) + 1")
            _check_choice("k_multiplier.coordinate", self.coordinate, PROFILE_COORDINATES)
            e = self.edges
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in e) \
                    or any(b <= a for a, b in zip(e, e[1:])):
                raise ValueError(f"k_multiplier.edges must be finite and strictly increasing (m), got {list(e)}")
        elif self.kind != "product" and (self.at is not None or self.edges is not None or self.values is not None):
            raise ValueError("k_multiplier.at, edges and values are read only by kind = 'profile' / 'steps'")
        if self.values is not None and not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                               and math.isfinite(v) and v > 0 for v in self.values):
            raise ValueError(f"k_multiplier.values must be finite numbers > 0 (-), got {list(self.values)}")


@dataclass(frozen=True, slots=True)
class GasField(_FromMapping):
    """The gas in the pores, for a law K(sigma, phi, T, p_gas) with a gas-pressure axis.

    The temperature the law sees is the solution T itself (the problem is then nonlinear,
    see :class:`SolverSettings` picard_*); the gas pressure is given here.

    Attributes:
        pressure: gas pressure p_gas (Pa): a number (uniform), an expression in x, y, z, r
            (e.g. a pressure drop along the bed, ``"1e5 + 2e3*z"``) or a callable f(x), x (3, N).
    """

    pressure: Any = None

    def __post_init__(self) -> None:
        if self.pressure is None or not _is_value(self.pressure):
            raise ValueError("gas.pressure is required: a number (Pa), an expression in x, y, z, r or a callable")
        if isinstance(self.pressure, (int, float)):
            _positive("gas.pressure", self.pressure, "Pa")


@dataclass(frozen=True, slots=True)
class Material(_FromMapping):
    """The bed as a continuum: conductivity law and heat capacity.

    Attributes:
        law: a ConductivityLaw object, a law file path (from ``upscale``; relative to the scene
            file), an inline table ``{form = "constant", k = 1.2}`` / ``{form = "constant",
            tensor = [[...]]}`` (W/(m K)) or any table ``upscale.laws`` can load, or a 3x3 list.
        density: bulk density rho (kg/m^3), for rho c dT/dt.
        heat_capacity: specific heat c (J/(kg K)).
        conductivity_space: where K is evaluated: "DG0" (cell midpoints) or "DG1".
        clamp_to_validity: True: clip stress and porosity into ``law.validity`` before calling the law
            (the clipped fraction is reported); ``"porosity"``: clip the porosity only (into the band the
            law has at the clipped stress) and let the law extrapolate in stress (a power law's sigma^m
            continues past its end rungs; its porosity interpolation does not); False passes both through,
            and a law that refuses out-of-range queries then stops the run with its message.
    """

    law: Any = dataclasses.field(default_factory=lambda: {"form": "constant", "k": 1.0})
    density: float = 1600.0
    heat_capacity: float = 800.0
    conductivity_space: str = "DG0"
    clamp_to_validity: bool | str = False

    def __post_init__(self) -> None:
        if not (isinstance(self.clamp_to_validity, bool) or self.clamp_to_validity == "porosity"):
            raise ValueError(f"material.clamp_to_validity must be true, false or \"porosity\", got "
                             f"{self.clamp_to_validity!r}")
        _positive("material.density", self.density, "kg/m^3")
        _positive("material.heat_capacity", self.heat_capacity, "J/(kg K)")
        _check_choice("material.conductivity_space", self.conductivity_space, ("DG0", "DG1"))
        if self.law is None:
            raise ValueError("material.law is required: a law file, {form = 'constant', k = ...} or a law object")

    @property
    def volumetric_heat_capacity(self) -> float:
        """rho c (J/(m^3 K))."""
        return self.density * self.heat_capacity


@dataclass(frozen=True, slots=True)
class BoundaryCondition(_FromMapping):
    """A condition on one tagged boundary (the paper's Eq. 5 forms).

    Attributes:
        tag: boundary name (cylinder: bottom, top, wall; box: xmin ... top; file: physical names).
        kind: "dirichlet" (T = temperature), "neumann" (-K grad T . n = flux, outward positive) or
            "robin" (-K grad T . n = h (T - ambient)).
        temperature: T (K) for dirichlet: a number or an expression in x, y, z, r.
        flux: outward heat flux density (W/m^2) for neumann; negative heats the bed.
        h: heat transfer coefficient (W/(m^2 K)) for robin.
        ambient: T_a (K) for robin.
    """

    tag: str
    kind: str = "dirichlet"
    temperature: Any = None
    flux: float = 0.0
    h: float | None = None
    ambient: float | None = None

    def __post_init__(self) -> None:
        _check_choice("bc.kind", self.kind, ("dirichlet", "neumann", "robin"))
        if self.kind == "dirichlet" and (self.temperature is None or not _is_value(self.temperature)):
            raise ValueError(f"bc on '{self.tag}': dirichlet needs temperature (K), a number or expression")
        if self.kind == "robin":
            _positive(f"bc on '{self.tag}': h", self.h, "W/(m^2 K)", allow_none=False, strict=False)
            if self.ambient is None:
                raise ValueError(f"bc on '{self.tag}': robin needs ambient (K)")
        if not math.isfinite(float(self.flux)):
            raise ValueError(f"bc on '{self.tag}': flux must be finite (W/m^2)")


@dataclass(frozen=True, slots=True)
class Source(_FromMapping):
    """Volumetric heat source Q (W/m^3), e.g. an exothermic reaction.

    Attributes:
        value: uniform Q (W/m^3).
        expression: Q(x, y, z, r) (W/m^3); replaces value.
        function: callable f(x), x (3, N) -> Q (N,) (W/m^3); replaces value.
    """

    value: float = 0.0
    expression: str | None = None
    function: Callable[..., Any] | None = None

    def __post_init__(self) -> None:
        if not math.isfinite(float(self.value)):
            raise ValueError(f"source.value must be finite (W/m^3), got {self.value}")
        if self.function is not None and not callable(self.function):
            raise ValueError("source.function must be callable f(x) -> Q (W/m^3)")

    @property
    def is_uniform(self) -> bool:
        return self.expression is None and self.function is None


@dataclass(frozen=True, slots=True)
class SolverSettings(_FromMapping):
    """Discretisation and linear solver.

    Attributes:
        degree: Lagrange degree of T (1 or 2).
        ksp: PETSc Krylov method ("cg"; "gmres", "preonly" also accepted).
        pc: preconditioner: "hypre" (BoomerAMG), "gamg", "jacobi", "lu" (direct).
        rtol: relative residual tolerance.
        atol: absolute residual tolerance.
        max_iterations: Krylov iteration cap.
        direct_fallback: retry with LU (MUMPS) if the iterative solve does not converge.
        picard_tol: a law of temperature makes the problem nonlinear; Picard iteration (K at the
            previous iterate's T, then a linear solve) stops when ||T_k - T_(k-1)||_2 / ||T_k||_2
            (dof vectors) falls below this.
        picard_max_iter: Picard iterations allowed (steady: in all; transient: per time step);
            not converging within them is an error.
        picard_initial_temperature: the first iterate T_0 (K), uniform; default the mean of the
            numeric dirichlet temperatures and robin ambients (transient: the previous step).
    """

    degree: int = 1
    ksp: str = "cg"
    pc: str = "hypre"
    rtol: float = 1e-12
    atol: float = 1e-50
    max_iterations: int = 2000
    direct_fallback: bool = True
    picard_tol: float = 1e-8
    picard_max_iter: int = 50
    picard_initial_temperature: float | None = None

    def __post_init__(self) -> None:
        _positive("solver.picard_tol", self.picard_tol, "(-)", allow_none=False)
        if isinstance(self.picard_max_iter, bool) or int(self.picard_max_iter) != self.picard_max_iter \
                or int(self.picard_max_iter) < 1:
            raise ValueError(f"solver.picard_max_iter must be an integer >= 1, got {self.picard_max_iter}")
        _positive("solver.picard_initial_temperature", self.picard_initial_temperature, "K")
        if int(self.degree) not in (1, 2, 3):
            raise ValueError(f"solver.degree must be 1, 2 or 3, got {self.degree}")
        _check_choice("solver.ksp", self.ksp, ("cg", "gmres", "preonly", "minres", "bcgs"))
        _check_choice("solver.pc", self.pc, ("hypre", "gamg", "jacobi", "lu", "ilu", "none"))
        _positive("solver.rtol", self.rtol, "(-)")
        _positive("solver.atol", self.atol, "(-)")
        if int(self.max_iterations) < 1:
            raise ValueError(f"solver.max_iterations must be >= 1, got {self.max_iterations}")


@dataclass(frozen=True, slots=True)
class TimeSettings(_FromMapping):
    """Transient run rho c dT/dt = div(K grad T) + Q.

    Attributes:
        dt: time step (s).
        t_end: end time (s).
        scheme: "backward_euler" (theta = 1) or "crank_nicolson" (theta = 1/2).
        initial_temperature: T(x, 0) (K): a number or an expression in x, y, z, r.
        output_every: write XDMF every this many steps (0: only the last).
        mass: the heat-capacity (mass) matrix: "lumped" (diagonal, vertex quadrature: with backward Euler on a
            mesh without obtuse angles no new extremum can appear, e.g. no dip below the initial temperature next
            to a suddenly heated wall), "consistent" (the exact integral: more accurate for smooth fields, but a
            step in a boundary temperature undershoots when dt is small against h^2 rho c / k), or "auto" (lumped
            for degree 1, consistent for degree 2, where vertex lumping gives zero masses).
    """

    dt: float = 1.0
    t_end: float = 10.0
    scheme: str = "backward_euler"
    initial_temperature: Any = 293.15
    output_every: int = 0
    mass: str = "auto"

    def __post_init__(self) -> None:
        _positive("time.dt", self.dt, "s", allow_none=False)
        _positive("time.t_end", self.t_end, "s", allow_none=False)
        _check_choice("time.scheme", self.scheme, ("backward_euler", "crank_nicolson"))
        _check_choice("time.mass", self.mass, ("auto", "lumped", "consistent"))
        if not _is_value(self.initial_temperature):
            raise ValueError("time.initial_temperature must be a number (K) or an expression")
        if int(self.output_every) < 0:
            raise ValueError("time.output_every must be >= 0")

    @property
    def theta(self) -> float:
        return 1.0 if self.scheme == "backward_euler" else 0.5

    @property
    def n_steps(self) -> int:
        return max(1, int(round(self.t_end / self.dt)))

    def lumped(self, degree: int) -> bool:
        """Whether the mass matrix is lumped for elements of ``degree``."""
        return self.mass == "lumped" or (self.mass == "auto" and int(degree) == 1)


@dataclass(frozen=True, slots=True)
class Output(_FromMapping):
    """What to write (rank 0 writes PNG/JSON; XDMF is collective).

    Attributes:
        directory: output directory (relative paths are relative to the working directory).
        prefix: file name stem ("bed" -> bed.xdmf, bed_summary.json, bed_profiles.png).
        xdmf: write mesh + T + K for ParaView.
        plots: write PNG axial and radial temperature profiles.
        summary: write the JSON summary.
    """

    directory: str = "out_bed"
    prefix: str = "bed"
    xdmf: bool = True
    plots: bool = True
    summary: bool = True


@dataclass(frozen=True, slots=True)
class BedConfig:
    """A whole bed problem; ``from_mapping`` reads a ``kind = "bed"`` scene table.

    Attributes:
        geometry: see :class:`Geometry`.
        material: see :class:`Material`.
        stress: see :class:`StressField`.
        porosity: see :class:`PorosityField`.
        k_multiplier: see :class:`KMultiplier` (default 1: K is the law's).
        gas: see :class:`GasField`; None for a law without a gas-pressure axis.
        bcs: boundary conditions, at most one per tag; untagged boundaries are insulated.
        source: see :class:`Source`.
        solver: see :class:`SolverSettings`.
        time: see :class:`TimeSettings`; None for steady problems.
        output: see :class:`Output`.
        name: label for the summary.
    """

    geometry: Geometry = field(default_factory=Geometry)
    material: Material = field(default_factory=Material)
    stress: StressField = field(default_factory=StressField)
    porosity: PorosityField = field(default_factory=PorosityField)
    k_multiplier: KMultiplier = field(default_factory=KMultiplier)
    gas: GasField | None = None
    bcs: tuple[BoundaryCondition, ...] = ()
    source: Source = field(default_factory=Source)
    solver: SolverSettings = field(default_factory=SolverSettings)
    time: TimeSettings | None = None
    output: Output = field(default_factory=Output)
    name: str = "bed"

    def __post_init__(self) -> None:
        tags = [bc.tag for bc in self.bcs]
        dup = sorted({t for t in tags if tags.count(t) > 1})
        if dup:
            raise ValueError(f"more than one boundary condition on tag(s) {', '.join(dup)}; give one [[bc]] per tag")
        if self.time is not None and self.time.mass == "lumped" and int(self.solver.degree) != 1:
            raise ValueError(f"time.mass = 'lumped' needs solver.degree = 1 (vertex lumping of degree "
                             f"{self.solver.degree} elements gives zero masses); use 'consistent' or 'auto'")

    #: TOML table name -> field (``[[bc]]`` is the list ``bcs``)
    _TABLES = {"geometry": Geometry, "material": Material, "stress": StressField, "porosity": PorosityField,
               "k_multiplier": KMultiplier, "gas": GasField, "source": Source, "solver": SolverSettings,
               "time": TimeSettings, "output": Output}

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] | None = None) -> "BedConfig":
        """Build from a scene mapping; relative law/mesh paths are resolved against ``base_dir``."""
        if not isinstance(d, Mapping):
            raise ValueError("a bed scene must be a table")
        _reject_unknown("bed scene", d, list(cls._TABLES) + ["bc", "kind", "name"])
        if d.get("kind", "bed") != "bed":
            raise ValueError(f"scene kind must be 'bed' for the continuum solver, got '{d['kind']}'")
        kw: dict[str, Any] = {}
        for key, klass in cls._TABLES.items():
            if key in d:
                kw[key] = klass.from_mapping(d[key])
        bc_list = d.get("bc", [])
        if isinstance(bc_list, Mapping):
            bc_list = [bc_list]
        kw["bcs"] = tuple(BoundaryCondition.from_mapping(b) for b in bc_list)
        if "name" in d:
            kw["name"] = str(d["name"])
        cfg = cls(**kw)
        if base_dir is not None:
            cfg = cfg.resolve_paths(base_dir)
        return cfg

    def resolve_paths(self, base_dir: str | os.PathLike[str]) -> "BedConfig":
        """Make relative mesh and law file paths absolute against ``base_dir``."""
        def absolute(p: str) -> str:
            return p if os.path.isabs(p) else os.path.normpath(os.path.join(os.fspath(base_dir), p))

        geo, mat = self.geometry, self.material
        if geo.path:
            geo = dataclasses.replace(geo, path=absolute(geo.path))
        if isinstance(mat.law, (str, os.PathLike)):
            mat = dataclasses.replace(mat, law=absolute(os.fspath(mat.law)))
        return dataclasses.replace(self, geometry=geo, material=mat)

    def initial_temperature(self) -> float:
        """T_0 (K) of the Picard iteration: solver.picard_initial_temperature, else the mean of the
        numeric dirichlet temperatures and robin ambients."""
        if self.solver.picard_initial_temperature is not None:
            return float(self.solver.picard_initial_temperature)
        vals = [float(bc.temperature) for bc in self.bcs if bc.kind == "dirichlet"
                and isinstance(bc.temperature, (int, float)) and not isinstance(bc.temperature, bool)]
        vals += [float(bc.ambient) for bc in self.bcs if bc.kind == "robin" and bc.ambient is not None]
        if not vals:
            raise ValueError("a law of temperature needs a first Picard iterate: set solver.picard_initial_temperature "
                             "(K) (no numeric dirichlet temperature or robin ambient to start from)")
        return sum(vals) / len(vals)

    def replace(self, **changes: Any) -> "BedConfig":
        """``dataclasses.replace`` on the config (handy for parameter studies)."""
        return dataclasses.replace(self, **changes)
