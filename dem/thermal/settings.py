"""Settings of an RVE thermal computation (one frozen dataclass, TOML/JSON friendly)."""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping

from .._mapping import reject_unknown_keys
from .boundary import BOUNDARY_MODES
from .rough_resistance import SLOPE_CONVENTIONS
from .smooth_conductance import MODULUS_FORMS
from .solver import LINEAR_SOLVERS

__all__ = ["ThermalSettings", "BOUNDARY_CONDITIONS", "SOLVERS", "EXPLICIT_INITIAL"]

#: the keys of ``dem.thermal.boundary.BOUNDARY_MODES`` (kept for callers of the old name)
BOUNDARY_CONDITIONS = tuple(BOUNDARY_MODES)
SOLVERS = ("steady", "explicit")
EXPLICIT_INITIAL = ("uniform", "linear")


@dataclass(frozen=True)
class ThermalSettings:
    """How the ETC of an RVE is computed.

    Attributes:
        bc: a key of ``dem.thermal.boundary.BOUNDARY_MODES``.
            ``"walls"``: the two walls normal to the gradient direction are held at
            T0 + delta_t/2 (lower wall) and T0 - delta_t/2 (upper wall), the other
            walls are adiabatic (the paper's section 4 set-up; needs walls on that axis).
            ``"border"``: a linear field T = T0 + G.(X - X_c), G = -(delta_t / L) e_axis,
            is imposed on the particles whose centres lie in an outer shell of thickness
            ``border_thickness`` (Wen, Durlofsky & Edwards 2003); averages use the inner
            box only.
            ``"periodic"``: T periodic up to the mean gradient G on a periodic cell (every
            gradient axis periodic); all particles count, V is the cell volume; steady solver only.
        border_thickness: shell thickness (m) for ``bc="border"``; None means two mean
            particle diameters.
        directions: gradient directions, a subset of "xyz" ("xyz" gives the full tensor).
        solver: ``"steady"`` (sparse direct solve of the weighted graph Laplacian) or
            ``"explicit"`` (forward-Euler integration of Eq. (8) to the Eq. (21) criterion).
        modulus_form: ``"standard"`` (1 - nu^2) or ``"paper"`` (1 - nu) in Eq. (15b).
        slope_convention: how Eq. (17) gives the RMS slope from the roughness eta when the material
            has no ``slope`` (``rough-contact`` only): ``"physical"`` (s = 0.152 (eta/1 um)^0.4,
            Bahrami's correlation) or ``"paper"`` (eta in metres inside the power law: s is
            1e6^0.4 = 251x smaller and R_s 251x larger; this reproduces the paper's Table 2 rough
            column).
        zeta: Eq. (21) stopping tolerance |q_out - q_in| / q_in < zeta (explicit solver).
        delta_t: temperature difference across the RVE along each direction (K), > 0.
        t0: reference temperature T0 (K).
        dt_factor: explicit time step as a fraction of the Gershgorin bound
            min_i m_i c_i / sum_j h_ij, in (0, 1].
        max_steps: step limit of the explicit solver; reaching it is reported, not an error.
        linear_solver: steady solver for the sparse systems, a key of ``dem.thermal.solver.LINEAR_SOLVERS``:
            ``"auto"`` (sparse LU up to 4,000 unknowns, else the Jacobi-CG kernel), ``"direct"`` (sparse LU),
            ``"cg"`` (Jacobi-preconditioned CG, a Numba kernel, all directions sharing a system in one
            pass) or ``"amg"`` (PETSc CG + hypre BoomerAMG, one hierarchy for all directions; needs
            petsc4py, else the CG kernel is used and ``EtcResult.linear_solve.note`` says so). Iterative
            solves that do not converge fall back to LU. See docs/thermal.md (Steady solver).
        cg_tol: relative residual ||b - A x|| / ||b|| of the iterative solvers; the default 1e-8 keeps the ETC
            tensor within ~2e-8 (of its largest entry) of a direct solve on the 18k packing, 50x inside the
            1e-6 the averages need (docs/thermal.md, tests/dem/thermal/test_solver_choices.py).
        explicit_initial: initial field of the explicit solver: ``"uniform"`` (the cold
            temperature T0 - delta_t/2 everywhere, the paper's procedure) or ``"linear"`` (the imposed linear field; converges faster).
    """

    bc: str = "walls"
    border_thickness: float | None = None
    directions: str = "x"
    solver: str = "steady"
    modulus_form: str = "standard"
    slope_convention: str = "physical"
    zeta: float = 1.0e-4
    delta_t: float = 1.0
    t0: float = 273.0
    dt_factor: float = 0.9
    max_steps: int = 10_000_000
    explicit_initial: str = "uniform"
    linear_solver: str = "auto"
    cg_tol: float = 1e-8

    def __post_init__(self) -> None:
        def choice(field: str, options) -> None:
            v = getattr(self, field)
            if v not in options:
                raise ValueError(f"thermal {field} must be one of {', '.join(map(repr, options))}, got {v!r}")

        choice("bc", tuple(BOUNDARY_MODES))
        choice("solver", SOLVERS)
        if self.solver == "explicit" and not BOUNDARY_MODES[self.bc].explicit_solver:
            raise ValueError(f"thermal solver 'explicit' does not work with bc={self.bc!r}: its Eq. (21) stop balances "
                             "heat through boundary couplings, which this mode has none of; use solver = 'steady'")
        choice("modulus_form", MODULUS_FORMS)
        choice("slope_convention", tuple(SLOPE_CONVENTIONS))
        choice("explicit_initial", EXPLICIT_INITIAL)
        choice("linear_solver", LINEAR_SOLVERS)
        if not (isinstance(self.cg_tol, float) and 0 < self.cg_tol < 1e-3):
            raise ValueError(f"thermal cg_tol must be a float in (0, 1e-3), got {self.cg_tol!r}")
        d = self.directions
        if d == "all":
            object.__setattr__(self, "directions", "xyz")
            d = "xyz"
        if not isinstance(d, str) or not d or any(c not in "xyz" for c in d) or len(set(d)) != len(d):
            raise ValueError(f"thermal directions must be a non-empty subset of 'xyz' (or 'all'), got {d!r}")
        object.__setattr__(self, "directions", "".join(sorted(d)))
        if self.border_thickness is not None and not (
                isinstance(self.border_thickness, (int, float)) and math.isfinite(self.border_thickness)
                and self.border_thickness > 0):
            raise ValueError(f"thermal border_thickness must be > 0 m (or None for two mean diameters), "
                             f"got {self.border_thickness!r}")
        for field, lo_open, hi in (("zeta", 0.0, 1.0), ("dt_factor", 0.0, 1.0)):
            v = getattr(self, field)
            if not (isinstance(v, (int, float)) and lo_open < v <= hi):
                raise ValueError(f"thermal {field} must be in ({lo_open:g}, {hi:g}], got {v!r}")
        for field, unit in (("delta_t", "K"), ("t0", "K")):
            v = getattr(self, field)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"thermal {field} must be a finite number > 0 {unit}, got {v!r}")
        if not (isinstance(self.max_steps, int) and self.max_steps >= 1):
            raise ValueError(f"thermal max_steps must be an integer >= 1, got {self.max_steps!r}")

    @property
    def axes(self) -> tuple[int, ...]:
        """Gradient axes as integers (0, 1, 2)."""
        return tuple("xyz".index(c) for c in self.directions)

    def replace(self, **changes: Any) -> "ThermalSettings":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> "ThermalSettings":
        """Build from a TOML/JSON table; unknown keys are an error with a "did you mean" hint."""
        reject_unknown_keys(d, cls, "thermal")
        return cls(**dict(d))
