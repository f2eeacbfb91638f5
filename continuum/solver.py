r"""Steady and transient bed heat conduction, as a pipeline of small named steps.

.. math::
    \rho c\, \partial_t T = \nabla\cdot(K(\sigma(x), \phi(x)) \nabla T) + Q

with T = T_D (dirichlet), :math:`-K\nabla T\cdot n = q` (neumann, outward flux) and
:math:`-K\nabla T\cdot n = h (T - T_a)` (robin) on tagged boundaries; untagged boundaries are
insulated. Weak form (theta scheme; theta = 1 backward Euler, 1/2 Crank-Nicolson; steady: no
mass term, theta = 1):

.. math::
    \int \frac{\rho c}{\Delta t}(T - T^n) v + \int K\nabla T^\theta\cdot\nabla v
    + \int_{\Gamma_N} q v + \int_{\Gamma_R} h (T^\theta - T_a) v - \int Q v = 0.

Heat flows out of each tagged boundary (W) come from the same residual: on robin/neumann tags the
boundary integral, on dirichlet tags minus the residual tested with the indicator of the tag's
dofs (the consistent, "reaction" flux). Hence heat out + storage - source vanishes to solver
tolerance, which the summary reports as ``energy_balance_error``.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _compat
from .config import BedConfig, BoundaryCondition
from upscale.laws import law_variables

from .fields import (GeometryInfo, conductivity_values, k_multiplier, law_state_axes, porosity, resolve_law,
                     stress_measure, stress_pair, value_function)
from .geometry import MeshData, build_mesh

__all__ = ["SteadyResult", "TransientResult", "solve_steady", "solve_transient", "LinearSolveInfo", "PicardError",
           "conductivity_field", "function_space", "boundary_terms", "solve_linear"]

logger = logging.getLogger(__name__)


class _Timer:
    def __init__(self) -> None:
        self.t: dict[str, float] = {}

    def __call__(self, name: str) -> "_Timer":
        self._name = name
        return self

    def __enter__(self) -> None:
        self._t0 = time.perf_counter()

    def __exit__(self, *exc: Any) -> None:
        self.t[self._name] = self.t.get(self._name, 0.0) + time.perf_counter() - self._t0


@dataclass(frozen=True)
class LinearSolveInfo:
    """What the linear solve did.

    Attributes:
        ksp: Krylov method used ("preonly" for the direct solve).
        pc: preconditioner used.
        iterations: Krylov iterations.
        converged_reason: PETSc KSPConvergedReason (> 0 converged).
        residual_norm: ||b - A x||_2 after the solve.
        relative_residual: residual_norm / ||b||_2.
        fallback_used: the direct fallback replaced a failed iterative solve.
    """

    ksp: str
    pc: str
    iterations: int
    converged_reason: int
    residual_norm: float
    relative_residual: float
    fallback_used: bool

    def to_dict(self) -> dict[str, Any]:
        return dict(ksp=self.ksp, pc=self.pc, iterations=self.iterations, converged_reason=self.converged_reason,
                    residual_norm=self.residual_norm, relative_residual=self.relative_residual,
                    fallback_used=self.fallback_used)


@dataclass(frozen=True)
class SteadyResult:
    """A solved steady problem.

    Attributes:
        config: the problem.
        mesh_data: mesh and tags.
        temperature: T (dolfinx Function, K).
        conductivity: K (DG tensor Function, W/(m K)).
        summary: JSON-ready dict (max_T, min_T, heat_flow_W, energy_balance_error, ...).
        files: written output files (name -> path).
    """

    config: BedConfig
    mesh_data: MeshData
    temperature: Any
    conductivity: Any
    summary: dict[str, Any]
    files: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class TransientResult(SteadyResult):
    """A transient run; ``history`` has arrays t (s), min_T, max_T, mean_T (K) per step (incl. t = 0)."""

    history: dict[str, np.ndarray] = field(default_factory=dict)


# ---------------------------------------------------------------------------------- steps


def function_space(mesh_data: MeshData, degree: int) -> Any:
    """Lagrange space of T."""
    return _compat.functionspace(mesh_data.mesh, "Lagrange", int(degree))


def conductivity_field(mesh_data: MeshData, config: BedConfig, law: Any, temperature: Any = None,
                       out: Any = None) -> tuple[Any, dict[str, Any]]:
    """K(sigma(x), phi(x)[, T(x), p_gas(x)]) in a DG0/DG1 tensor space: one vectorised law call for all points.

    Args:
        temperature: the temperature Function (K) a law of temperature is evaluated at (K
            at the DG0 cell midpoints / DG1 nodes sees T interpolated there); required for such a law.
        out: a K Function of an earlier call to refill in place (Picard iterations), else a new one.

    Returns the Function and diagnostics (ranges of stress, porosity, k and of the state
    variables, and the fraction of points outside ``law.validity``).
    """
    msh = mesh_data.mesh
    gdim = msh.geometry.dim
    degree = 0 if config.material.conductivity_space == "DG0" else 1
    Kf = out if out is not None else _FunctionType()(_compat.tensor_functionspace(msh, "DG", degree))
    info = mesh_data.info
    diag: dict[str, Any] = {}
    axes = law_state_axes(law)
    if "gas_pressure" in axes and config.gas is None:
        raise ValueError("the law depends on the gas pressure: give a [gas] table with pressure = ... (Pa)")
    if config.gas is not None and "gas_pressure" not in axes:
        raise ValueError("[gas] is given but the law has no gas-pressure axis (its arguments: "
                         f"{', '.join(law_variables(law))}); remove [gas] or use a law fitted over gas pressure")
    T_points = None
    if "temperature" in axes:
        if temperature is None:
            raise ValueError("a law of temperature needs the temperature field (the solver's Picard iteration)")
        T_points = _point_values(temperature, msh, degree)
    gas_p = value_function(config.gas.pressure, info) if config.gas is not None else None

    def values(x: np.ndarray) -> np.ndarray:
        sv, sh = stress_pair(config.stress, x, info)
        s = stress_measure(sv, sh, config.stress.measure)
        phi = porosity(config.porosity, x, info)
        if np.any(phi < 0) or np.any(phi >= 1):
            raise ValueError(f"porosity field leaves [0, 1): range {phi.min():.4g} .. {phi.max():.4g}")
        state: dict[str, np.ndarray] = {}
        if T_points is not None:
            if T_points.size != x.shape[1]:
                raise RuntimeError(f"temperature at {T_points.size} points for {x.shape[1]} K points")
            state["temperature"] = T_points
        if gas_p is not None:
            state["gas_pressure"] = gas_p(x)
            if not np.all(state["gas_pressure"] > 0):
                raise ValueError("gas.pressure must be > 0 Pa everywhere (a vacuum bed takes a vacuum law, no [gas])")
        diag.update(stress=s, porosity=phi, **state)
        validity = getattr(law, "validity", None) or {}
        clamp = config.material.clamp_to_validity
        if clamp and callable(getattr(law, "clip", None)):
            # tabulated laws have a stress-dependent porosity band: only the law knows it
            s_clipped, phi = law.clip(s, phi)
            s = s_clipped if clamp is True else s
        elif clamp:
            if "stress" in validity and clamp is True:
                s = np.clip(s, *validity["stress"])
            if "porosity" in validity:
                phi = np.clip(phi, *validity["porosity"])
        if config.material.clamp_to_validity:
            state = {a: (np.clip(v, *validity[a]) if a in validity else v) for a, v in state.items()}
        K = conductivity_values(law, s, phi, gdim, state, extrapolate_stress=clamp == "porosity")
        if config.k_multiplier.kind != "uniform" or config.k_multiplier.value != 1.0:
            K = K * k_multiplier(config.k_multiplier, x, info)[:, None, None]
        eig = np.linalg.eigvalsh(0.5 * (K + np.swapaxes(K, 1, 2))) if K.size else np.ones((0, gdim))
        if eig.size and eig.min() <= 0:
            raise ValueError("the law gives a conductivity tensor that is not positive definite")
        diag.update(k=np.trace(K, axis1=1, axis2=2) / gdim)
        return K.reshape(K.shape[0], gdim * gdim).T.copy()

    _compat.interpolate_callable(Kf, values)
    res = _field_ranges(msh.comm, diag, getattr(law, "validity", None), warn=out is None)
    res["clamped_to_validity"] = bool(config.material.clamp_to_validity)
    res["law_arguments"] = list(law_variables(law))
    return Kf, res


def _point_values(u: Any, msh: Any, degree: int) -> np.ndarray:
    """u at the points dolfinx passes to the callback of a DG``degree`` interpolation, in its order.

    u is interpolated into a scalar DG space of that degree; a second DG function interpolated
    from ``arange(N)`` records which callback point each of its dofs came from (every DG dof
    is one point of one cell), which puts the dof values into callback order.
    """
    VS = _compat.functionspace(msh, "DG", degree)
    F = _FunctionType()
    order = F(VS)
    order.interpolate(lambda x: np.arange(x.shape[1], dtype=np.float64))  # no scatter: local point numbers
    idx = np.rint(order.x.array).astype(np.int64)
    n = idx.size
    if not np.array_equal(np.sort(idx), np.arange(n)):
        raise RuntimeError("DG interpolation points do not map one-to-one onto dofs; cannot place T at the K points")
    uq = F(VS)
    _compat.interpolate_function(uq, u)
    out = np.empty(n)
    out[idx] = uq.x.array
    return out


def _FunctionType() -> Any:
    from dolfinx import fem

    return fem.Function


def _field_ranges(comm: Any, diag: dict[str, np.ndarray], validity: Any, warn: bool = True) -> dict[str, Any]:
    from mpi4py import MPI

    out: dict[str, Any] = {}
    outside = np.zeros(0, bool)
    state = [a for a in ("temperature", "gas_pressure") if a in diag]
    for key in ("stress", "porosity", "k", *state):
        v = diag.get(key, np.zeros(0))
        lo = comm.allreduce(float(v.min()) if v.size else np.inf, op=MPI.MIN)
        hi = comm.allreduce(float(v.max()) if v.size else -np.inf, op=MPI.MAX)
        out[f"{key}_range"] = [lo, hi]
    n = diag.get("stress", np.zeros(0)).size
    if validity:
        outside = np.zeros(n, bool)
        for key in ("stress", "porosity", *state):
            if key in validity:
                lo, hi = validity[key]
                outside |= (diag[key] < lo) | (diag[key] > hi)
    n_out = comm.allreduce(int(outside.sum()), op=MPI.SUM)
    n_all = comm.allreduce(n, op=MPI.SUM)
    out["outside_validity_fraction"] = n_out / max(n_all, 1)
    if n_out and warn:  # once per run, not at every Picard iteration
        logger.warning("%.1f%% of the K evaluation points lie outside the law's validity range",
                       100.0 * n_out / max(n_all, 1))
    return out


@dataclass
class _Boundary:
    ds: Any
    dirichlet: list[Any]
    dirichlet_tags: list[tuple[str, Any]]  # (tag, dofs)
    neumann: list[tuple[str, int, float]]
    robin: list[tuple[str, int, float, float]]
    insulated: list[str]


def boundary_terms(mesh_data: MeshData, V: Any, bcs: tuple[BoundaryCondition, ...]) -> _Boundary:
    """Dirichlet BC objects, ds with subdomain data and the neumann/robin data; checks tags."""
    import ufl
    from dolfinx import fem

    msh, ft = mesh_data.mesh, mesh_data.facet_tags
    fdim = msh.topology.dim - 1
    for bc in bcs:
        if bc.tag not in mesh_data.tags:
            import difflib

            hint = difflib.get_close_matches(bc.tag, list(mesh_data.tags), n=1)
            raise ValueError(f"no boundary named '{bc.tag}' in the mesh" + (f"; did you mean '{hint[0]}'?" if hint
                             else f"; boundaries: {', '.join(mesh_data.tags)}"))
    ds = ufl.Measure("ds", domain=msh, subdomain_data=ft)
    out = _Boundary(ds, [], [], [], [], [])
    claimed = np.zeros(0, np.int32)
    for bc in bcs:
        tid = mesh_data.tags[bc.tag]
        if bc.kind == "dirichlet":
            facets = ft.indices[ft.values == tid]
            dofs = fem.locate_dofs_topological(V, fdim, facets)
            uD = fem.Function(V)
            _compat.interpolate_callable(uD, value_function(bc.temperature, mesh_data.info))
            out.dirichlet.append(fem.dirichletbc(uD, dofs))
            own = np.setdiff1d(dofs, claimed)  # a dof shared by two dirichlet tags counts for the first
            claimed = np.union1d(claimed, dofs)
            out.dirichlet_tags.append((bc.tag, own))
        elif bc.kind == "neumann":
            out.neumann.append((bc.tag, tid, float(bc.flux)))
        else:
            out.robin.append((bc.tag, tid, float(bc.h), float(bc.ambient)))  # type: ignore[arg-type]
    used = {bc.tag for bc in bcs}
    out.insulated = [t for t in mesh_data.tags if t not in used]
    return out


def _source(mesh_data: MeshData, V: Any, config: BedConfig) -> Any:
    from dolfinx import fem

    src = config.source
    if src.is_uniform:
        return fem.Constant(mesh_data.mesh, np.float64(src.value))
    Q = fem.Function(V)
    fn = src.function if src.function is not None else src.expression
    _compat.interpolate_callable(Q, value_function(fn, mesh_data.info))
    return Q


def _residual(Tt: Any, v: Any, K: Any, Q: Any, bnd: _Boundary, msh: Any) -> Any:
    """Steady part of the residual, linear in v: K grad T . grad v + boundary - Q v."""
    import ufl

    dx = ufl.Measure("dx", domain=msh)
    F = ufl.inner(ufl.dot(K, ufl.grad(Tt)), ufl.grad(v)) * dx - Q * v * dx
    for _, tid, q in bnd.neumann:
        F += q * v * bnd.ds(tid)
    for _, tid, h, Ta in bnd.robin:
        F += h * (Tt - Ta) * v * bnd.ds(tid)
    return F


def solve_linear(A: Any, b: Any, x: Any, settings: Any, comm: Any, ksp: Any = None) -> tuple[LinearSolveInfo, Any]:
    """Solve A x = b with ``settings.ksp``/``settings.pc``; LU (MUMPS) fallback; residual checked.

    Returns the info and the KSP (reusable when A does not change).
    """
    PETSc, _ = _compat.petsc_modules()
    fallback = False
    if ksp is None:
        ksp = _make_ksp(A, settings.ksp, settings.pc, settings, comm)
    ksp.solve(b, x)
    reason = ksp.getConvergedReason()
    if reason <= 0 and settings.direct_fallback and settings.pc != "lu":
        logger.warning("iterative solve did not converge (reason %d); retrying with LU", reason)
        ksp = _make_ksp(A, "preonly", "lu", settings, comm)
        ksp.solve(b, x)
        reason = ksp.getConvergedReason()
        fallback = True
    x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
    r = b.duplicate()
    A.mult(x, r)
    r.aypx(-1.0, b)
    rn, bn = r.norm(), b.norm()
    r.destroy()
    info = LinearSolveInfo(ksp.getType(), ksp.getPC().getType(), int(ksp.getIterationNumber()), int(reason),
                           float(rn), float(rn / bn) if bn > 0 else float(rn), fallback)
    if reason <= 0:
        raise ValueError(f"linear solve failed (PETSc reason {reason}, relative residual {info.relative_residual:.3g});"
                         f" try solver.pc = 'lu' or a coarser mesh")
    return info, ksp


def _make_ksp(A: Any, ksp_type: str, pc_type: str, settings: Any, comm: Any) -> Any:
    PETSc, _ = _compat.petsc_modules()
    ksp = PETSc.KSP().create(comm)
    ksp.setOperators(A)
    ksp.setType(ksp_type if pc_type != "lu" else "preonly")
    pc = ksp.getPC()
    pc.setType(pc_type)
    if pc_type == "hypre":
        pc.setHYPREType("boomeramg")
    if pc_type == "lu":
        try:
            pc.setFactorSolverType("mumps")
        except Exception:  # pragma: no cover - PETSc without MUMPS (serial LU still works)
            pass
    ksp.setTolerances(rtol=settings.rtol, atol=settings.atol, max_it=int(settings.max_iterations))
    ksp.setNormType(PETSc.KSP.NormType.UNPRECONDITIONED) if ksp_type == "cg" and pc_type != "lu" else None
    ksp.setFromOptions()
    return ksp


def _assemble_system(a_form: Any, L_form: Any, dirichlet: list[Any]) -> tuple[Any, Any]:
    return _compat.assemble_matrix(a_form, dirichlet), _compat.create_vector(L_form)


def _assemble_rhs(b: Any, a_form: Any, L_form: Any, dirichlet: list[Any]) -> None:
    _compat.assemble_vector_into(b, L_form)
    _compat.apply_lifting(b, a_form, dirichlet)
    _compat.ghost_update_reverse_add(b)
    _compat.set_bc(b, dirichlet)


def _scalar(form: Any, comm: Any) -> float:
    from dolfinx import fem
    from mpi4py import MPI

    return float(comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM))


def heat_flows(mesh_data: MeshData, V: Any, residual_of: Any, T_flux: Any, bnd: _Boundary,
               extra: Any = None) -> dict[str, float]:
    """Heat leaving through each tag (W); dirichlet tags from the consistent residual (``extra(dofs)``: this
    rank's part of a residual term kept outside the forms, the lumped heat capacity, on those dofs)."""
    from dolfinx import fem
    from mpi4py import MPI

    comm = mesh_data.mesh.comm
    flows: dict[str, float] = {}
    for tag, dofs in bnd.dirichlet_tags:
        w = fem.Function(V)
        w.x.array[dofs] = 1.0
        w.x.scatter_forward()
        flows[tag] = -_scalar(residual_of(w), comm)
        if extra is not None:
            flows[tag] -= float(comm.allreduce(extra(dofs), op=MPI.SUM))
    for tag, tid, q in bnd.neumann:
        flows[tag] = _scalar(q * _one(mesh_data) * bnd.ds(tid), comm)
    for tag, tid, h, Ta in bnd.robin:
        flows[tag] = _scalar(h * (T_flux - Ta) * bnd.ds(tid), comm)
    for tag in bnd.insulated:
        flows[tag] = 0.0
    return flows


class _LumpedMass:
    """The row-sum lumped heat-capacity matrix diag(m_i) / dt, m_i = int rho c phi_i dx (J/K), added to the
    assembled system outside the forms (zero on Dirichlet rows, which keep their identity row)."""

    def __init__(self, V: Any, rc: Any, dt: float, bnd: _Boundary) -> None:
        import ufl
        from dolfinx import fem

        form = fem.form(rc * ufl.TestFunction(V) * ufl.dx)
        vec = _compat.create_vector(form)
        _compat.assemble_vector_into(vec, form)
        _compat.ghost_update_reverse_add(vec)
        _compat.ghost_update_forward(vec)
        self.n_owned = V.dofmap.index_map.size_local
        with vec.localForm() as loc:
            self.m = np.array(loc.array, dtype=float)  # owned + ghosts
        self.dt = float(dt)
        self.diag = vec  # m / dt with the Dirichlet rows zeroed
        with vec.localForm() as loc:
            loc.array[:] = self.m / self.dt
            for _, dofs in bnd.dirichlet_tags:
                loc.array[dofs] = 0.0

    def add_to_matrix(self, A: Any) -> None:
        PETSc, _ = _compat.petsc_modules()
        A.setDiagonal(self.diag, addv=PETSc.InsertMode.ADD_VALUES)

    def add_to_rhs(self, b: Any, Tn: Any) -> None:
        tmp = self.diag.duplicate()
        tmp.pointwiseMult(self.diag, _compat.petsc_vec(Tn))
        b.axpy(1.0, tmp)
        tmp.destroy()

    def rate(self, T: Any, Tn: Any, dofs: np.ndarray) -> float:
        """This rank's sum of m_i (T_i - T_i^n) / dt over its owned ``dofs`` (W)."""
        d = np.asarray(dofs)
        d = d[d < self.n_owned]
        return float(np.sum(self.m[d] * (T.x.array[d] - Tn.x.array[d]))) / self.dt

    def storage(self, T: Any, Tn: Any, comm: Any) -> float:
        """Heat stored per unit time, sum_i m_i (T_i - T_i^n) / dt over all dofs (W)."""
        from mpi4py import MPI

        n = self.n_owned
        local = float(np.sum(self.m[:n] * (T.x.array[:n] - Tn.x.array[:n]))) / self.dt
        return float(comm.allreduce(local, op=MPI.SUM))


def _one(mesh_data: MeshData) -> Any:
    from dolfinx import fem

    return fem.Constant(mesh_data.mesh, np.float64(1.0))


def _energy_error(flows: dict[str, float], source_W: float, storage_W: float, natural_W: float = 0.0) -> float:
    """|heat out + storage - source| relative to the largest term, or to the natural heat scale
    k (T_max - T_min) V^((d-2)/d) when every term is tiny (a bed in equilibrium)."""
    out = sum(flows.values())
    scale = max(abs(source_W), abs(storage_W), sum(abs(v) for v in flows.values()), 1e-300)
    if scale < 1e-9 * natural_W:
        scale = natural_W
    return abs(out + storage_W - source_W) / scale


def _natural_heat(summary: dict[str, Any], volume: float, tdim: int) -> float:
    """k_max * max(T range, 1 K) * V^((d-2)/d) (W; W/m^2 in 1-D)."""
    k_hi = float(summary.get("k_range", [1.0, 1.0])[1])
    dT = max(float(summary["max_T"] - summary["min_T"]), 1.0)
    return k_hi * dT * volume ** ((tdim - 2.0) / tdim)


def _common_summary(config: BedConfig, mesh_data: MeshData, T: Any, law: Any, kinfo: dict[str, Any],
                    V: Any, timer: _Timer) -> dict[str, Any]:
    from mpi4py import MPI

    comm = mesh_data.mesh.comm
    import dolfinx

    n_owned = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
    vals = T.x.array[:n_owned]
    tdim = mesh_data.mesh.topology.dim
    summary: dict[str, Any] = {
        "name": config.name,
        "max_T": comm.allreduce(float(vals.max()) if vals.size else -np.inf, op=MPI.MAX),
        "min_T": comm.allreduce(float(vals.min()) if vals.size else np.inf, op=MPI.MIN),
        "n_dofs": int(V.dofmap.index_map.size_global * V.dofmap.index_map_bs),
        "n_cells": int(mesh_data.mesh.topology.index_map(tdim).size_global),
        "n_ranks": int(comm.size),
        "degree": int(config.solver.degree),
        "stress_measure": config.stress.measure,
        "law": _law_dict(law),
        "dolfinx_version": dolfinx.__version__,
    }
    summary.update(kinfo)
    return summary


def _law_dict(law: Any) -> Any:
    try:
        return law.to_dict()
    except Exception:  # a user law without to_dict
        return {"form": type(law).__name__}


# ---------------------------------------------------------------------------------- drivers


def _setup(config: BedConfig, comm: Any, timer: _Timer, initial: Any = None
           ) -> tuple[MeshData, Any, Any, Any, Any, _Boundary, Any, dict, Any]:
    """Mesh, law, space, K, source and boundary terms; for a law of temperature also the Picard
    iterate T_it (initialised from ``initial``, a number or expression, K evaluated at it), else None."""
    with timer("mesh"):
        mesh_data = build_mesh(config.geometry, comm)
    with timer("law"):
        law = resolve_law(config.material.law)
    with timer("function_space"):
        V = function_space(mesh_data, config.solver.degree)
    T_it = None
    if "temperature" in law_state_axes(law):
        from dolfinx import fem

        T_it = fem.Function(V, name="T_picard")
        _compat.interpolate_callable(T_it, value_function(config.initial_temperature() if initial is None
                                                          else initial, mesh_data.info))
    with timer("conductivity"):
        K, kinfo = conductivity_field(mesh_data, config, law, temperature=T_it)
    with timer("boundary_conditions"):
        bnd = boundary_terms(mesh_data, V, config.bcs)
        Q = _source(mesh_data, V, config)
    return mesh_data, law, V, K, Q, bnd, comm, kinfo, T_it


class PicardError(ValueError):
    """The Picard iteration of a temperature-dependent law did not converge."""


@dataclass
class _Picard:
    """Bookkeeping of the Picard iteration (K at the previous iterate, then a linear solve)."""

    nonlinear: bool
    tol: float
    max_iter: int
    changes: list[float] = field(default_factory=list)
    n_solves: int = 0

    def change(self, T: Any, T_prev: Any, comm: Any) -> float:
        """||T - T_prev||_2 / ||T||_2 over the owned dofs of all ranks."""
        from mpi4py import MPI

        n = T.function_space.dofmap.index_map.size_local * T.function_space.dofmap.index_map_bs
        a, b = T.x.array[:n], T_prev.x.array[:n]
        num = comm.allreduce(float(np.sum((a - b) ** 2)), op=MPI.SUM)
        den = comm.allreduce(float(np.sum(a ** 2)), op=MPI.SUM)
        c = float(np.sqrt(num / den)) if den > 0 else float(np.sqrt(num))
        self.changes.append(c)
        return c

    def fail(self, where: str) -> None:
        raise PicardError(f"Picard iteration did not converge{where}: ||dT||/||T|| = {self.changes[-1]:.3g} after "
                          f"{len(self.changes)} iterations (solver.picard_tol = {self.tol:g}); raise "
                          "solver.picard_max_iter, relax picard_tol, or check the law's temperature dependence")

    def summary(self, **extra: Any) -> dict[str, Any]:
        out = {"nonlinear": self.nonlinear, "converged": True, "tol": self.tol,
               "iterations": len(self.changes) if self.nonlinear else 1,
               "final_change": self.changes[-1] if self.changes else 0.0,
               "changes": list(self.changes), "linear_solves": self.n_solves}
        out.update(extra)
        return out


def _default_comm(comm: Any) -> Any:
    from mpi4py import MPI

    return MPI.COMM_WORLD if comm is None else comm


def solve_steady(config: BedConfig, comm: Any = None, write: bool = True) -> SteadyResult:
    """Solve the steady problem; writes outputs (``config.output``) unless ``write`` is False."""
    import ufl
    from dolfinx import fem

    timer = _Timer()
    t0 = time.perf_counter()
    comm = _default_comm(comm)
    if not any(bc.kind == "dirichlet" or (bc.kind == "robin" and (bc.h or 0) > 0) for bc in config.bcs):
        raise ValueError("a steady problem needs a dirichlet or robin (h > 0) condition on some boundary; "
                         "with only fluxes the temperature is undetermined")
    mesh_data, law, V, K, Q, bnd, comm, kinfo, T_it = _setup(config, comm, timer)
    msh = mesh_data.mesh
    with timer("forms"):
        u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
        F = _residual(u, v, K, Q, bnd, msh)
        a_form, L_form = fem.form(ufl.lhs(F)), fem.form(ufl.rhs(F))
    T = fem.Function(V, name="T")
    picard = _Picard(T_it is not None, float(config.solver.picard_tol), int(config.solver.picard_max_iter))
    while True:
        with timer("assemble"):
            A, b = _assemble_system(a_form, L_form, bnd.dirichlet)
            _assemble_rhs(b, a_form, L_form, bnd.dirichlet)
        with timer("solve"):
            sinfo, ksp = solve_linear(A, b, _compat.petsc_vec(T), config.solver, comm)
            T.x.scatter_forward()
        picard.n_solves += 1
        if not picard.nonlinear or picard.change(T, T_it, comm) < picard.tol:
            break
        if picard.n_solves >= picard.max_iter:
            picard.fail("")
        ksp.destroy()
        A.destroy()
        b.destroy()
        T_it.x.array[:] = T.x.array
        with timer("conductivity"):
            K, kinfo = conductivity_field(mesh_data, config, law, temperature=T_it, out=K)
    with timer("heat_flows"):
        flows = heat_flows(mesh_data, V, lambda w: _residual(T, w, K, Q, bnd, msh), T, bnd)
        source_W = _scalar(Q * ufl.dx(domain=msh), comm)
    summary = _common_summary(config, mesh_data, T, law, kinfo, V, timer)
    natural = _natural_heat(summary, _scalar(_one(mesh_data) * ufl.dx(domain=msh), comm), msh.topology.dim)
    summary.update(kind="steady", heat_flow_W=flows, source_W=source_W, storage_W=0.0,
                   energy_imbalance_W=sum(flows.values()) - source_W,
                   energy_balance_error=_energy_error(flows, source_W, 0.0, natural), solver=sinfo.to_dict(),
                   solver_iterations=sinfo.iterations, picard=picard.summary())
    ksp.destroy()
    A.destroy()
    b.destroy()
    result = SteadyResult(config, mesh_data, T, K, summary, {})
    summary["timings"] = dict(timer.t)
    if write:
        from .output import write_outputs

        with timer("output"):
            files = write_outputs(result)
        result.files.update(files)
    summary["timings"] = dict(timer.t, total=time.perf_counter() - t0)
    if write and config.output.summary:
        from .output import write_summary

        write_summary(result)
    return result


def solve_transient(config: BedConfig, comm: Any = None, write: bool = True, progress=None) -> TransientResult:
    """Theta-scheme time stepping from ``config.time``; A is assembled and preconditioned once.

    ``progress``: optional ``progress(step, info)`` after every time step; info has ``t`` (s), ``n_steps``
    and ``mean_T`` (K)."""
    import ufl
    from dolfinx import fem

    if config.time is None:
        raise ValueError("a transient run needs a [time] table (dt, t_end, scheme, initial_temperature)")
    ts = config.time
    timer = _Timer()
    t0 = time.perf_counter()
    comm = _default_comm(comm)
    mesh_data, law, V, K, Q, bnd, comm, kinfo, T_it = _setup(config, comm, timer, initial=ts.initial_temperature)
    msh = mesh_data.mesh
    rc = fem.Constant(msh, np.float64(config.material.volumetric_heat_capacity))
    idt = fem.Constant(msh, np.float64(1.0 / ts.dt))
    theta = ts.theta
    dx = ufl.Measure("dx", domain=msh)
    lumped = ts.lumped(_compat.element_degree(V))
    Tn = fem.Function(V, name="T")
    _compat.interpolate_callable(Tn, value_function(ts.initial_temperature, mesh_data.info))
    T = fem.Function(V, name="T")

    def residual(Tnew: Any, w: Any) -> Any:
        Tth = theta * Tnew + (1.0 - theta) * Tn
        if lumped:  # the heat-capacity term is the diagonal m_i (T_i - T_i^n) / dt, added outside the forms
            return _residual(Tth, w, K, Q, bnd, msh)
        return rc * idt * (Tnew - Tn) * w * dx + _residual(Tth, w, K, Q, bnd, msh)

    # row-sum lumping: m_i = int rho c phi_i dx (for P1 the vertex rule; FFCx 0.5 mis-groups a vertex-rule
    # integral with a default one of the same degree, so the diagonal is kept out of the forms)
    mass = _LumpedMass(V, rc, ts.dt, bnd) if lumped else None

    with timer("forms"):
        u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
        F = residual(u, v)
        a_form, L_form = fem.form(ufl.lhs(F)), fem.form(ufl.rhs(F))
    with timer("assemble"):
        A, b = _assemble_system(a_form, L_form, bnd.dirichlet)
        if mass is not None:
            mass.add_to_matrix(A)
    writer = None
    if write and config.output.xdmf:
        from .output import TransientWriter

        writer = TransientWriter(config, mesh_data, K)
        writer.write(Tn, 0.0)
    n_owned = V.dofmap.index_map.size_local
    hist: dict[str, list[float]] = {"t": [], "min_T": [], "max_T": [], "mean_T": []}
    vol = _scalar(_one(mesh_data) * dx, comm)

    def record(Tf: Any, t: float) -> None:
        from mpi4py import MPI

        vals = Tf.x.array[:n_owned]
        hist["t"].append(t)
        hist["min_T"].append(comm.allreduce(float(vals.min()) if vals.size else np.inf, op=MPI.MIN))
        hist["max_T"].append(comm.allreduce(float(vals.max()) if vals.size else -np.inf, op=MPI.MAX))
        hist["mean_T"].append(_scalar(Tf * dx, comm) / vol)

    record(Tn, 0.0)
    ksp, iters, step_times = None, [], []
    picard = _Picard(T_it is not None, float(config.solver.picard_tol), int(config.solver.picard_max_iter))
    picard_steps: list[int] = []
    last_step_changes: list[float] = []
    sinfo = None
    t = 0.0
    for step in range(1, ts.n_steps + 1):
        ts0 = time.perf_counter()
        t = step * ts.dt
        n_it = 0
        step_start = len(picard.changes)
        if picard.nonlinear and step > 1:  # K at the previous step's T (step 1: already at the initial T)
            T_it.x.array[:] = Tn.x.array
            with timer("conductivity"):
                K, kinfo = conductivity_field(mesh_data, config, law, temperature=T_it, out=K)
        while True:
            if picard.nonlinear and (step > 1 or n_it > 0):  # K changed: new matrix and preconditioner
                with timer("assemble"):
                    A.destroy()
                    A = _compat.assemble_matrix(a_form, bnd.dirichlet)
                    if mass is not None:
                        mass.add_to_matrix(A)
                if ksp is not None:
                    ksp.destroy()
                ksp = None
            with timer("assemble"):
                _assemble_rhs(b, a_form, L_form, bnd.dirichlet)
                if mass is not None:
                    mass.add_to_rhs(b, Tn)
            with timer("solve"):
                sinfo, ksp = solve_linear(A, b, _compat.petsc_vec(T), config.solver, comm, ksp)
                T.x.scatter_forward()
            iters.append(sinfo.iterations)
            n_it += 1
            picard.n_solves += 1
            if not picard.nonlinear:
                break
            c = picard.change(T, T_it, comm)
            if c < picard.tol:
                break
            if n_it >= picard.max_iter:
                picard.fail(f" in time step {step} (t = {t:g} s)")
            T_it.x.array[:] = T.x.array
            with timer("conductivity"):
                K, kinfo = conductivity_field(mesh_data, config, law, temperature=T_it, out=K)
        picard_steps.append(n_it)
        last_step_changes = picard.changes[step_start:]
        if progress is not None:
            progress(step, {"t": t, "n_steps": ts.n_steps, "picard_iterations": n_it})
        if step == ts.n_steps:
            with timer("heat_flows"):
                flows = heat_flows(mesh_data, V, lambda w: residual(T, w), theta * T + (1 - theta) * Tn, bnd,
                                   extra=None if mass is None else lambda dofs: mass.rate(T, Tn, dofs))
                storage_W = _scalar(rc * idt * (T - Tn) * dx, comm) if mass is None else mass.storage(T, Tn, comm)
                source_W = _scalar(Q * dx, comm)
        Tn.x.array[:] = T.x.array
        record(Tn, t)
        step_times.append(time.perf_counter() - ts0)
        if writer is not None and ts.output_every and step % ts.output_every == 0 and step != ts.n_steps:
            writer.write(Tn, t)
    if writer is not None:
        writer.write(Tn, t)
        writer.close()
    summary = _common_summary(config, mesh_data, Tn, law, kinfo, V, timer)
    summary.update(kind="transient", scheme=ts.scheme, mass="lumped" if lumped else "consistent", dt=ts.dt,
                   n_steps=ts.n_steps, t_end=t,
                   heat_flow_W=flows, source_W=source_W, storage_W=storage_W,
                   energy_imbalance_W=sum(flows.values()) + storage_W - source_W,
                   energy_balance_error=_energy_error(flows, source_W, storage_W,
                                                      _natural_heat(summary, vol, msh.topology.dim)),
                   solver=sinfo.to_dict() if sinfo else {}, solver_iterations=int(sum(iters)),
                   mean_step_time_s=float(np.mean(step_times)), max_iterations_per_step=int(max(iters)),
                   picard=picard.summary(iterations_per_step_max=int(max(picard_steps)),
                                         iterations_total=int(sum(picard_steps)),
                                         changes=list(last_step_changes)))  # the last step's only
    if ksp is not None:
        ksp.destroy()
    A.destroy()
    b.destroy()
    history = {k: np.asarray(v) for k, v in hist.items()}
    result = TransientResult(config, mesh_data, Tn, K, summary, {}, history)
    if write:
        from .output import write_outputs

        with timer("output"):
            result.files.update(write_outputs(result, xdmf=False))
        if writer is not None:
            result.files["xdmf"] = writer.path
    summary["timings"] = dict(timer.t, total=time.perf_counter() - t0)
    if write and config.output.summary:
        from .output import write_summary

        write_summary(result)
    return result
