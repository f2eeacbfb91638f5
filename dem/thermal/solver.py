"""Steady and transient solvers of the particle heat network, Eq. (8).

The network has one unknown temperature per free particle. Particles exchange
heat over edges ``q_ij = h_ij (T_j - T_i)``; boundary couplings connect a free
particle to a fixed temperature (a hot/cold wall, or a particle of the border
shell). Free particles in connected components without any coupling are
*floating*: their temperature is undetermined at steady state, so they are
excluded and reported.

Steady state: ``(L_UU + diag(h_b)) T = sum h_b T_b (+ source)`` with ``L`` the weighted graph Laplacian,
solved for every direction in one :func:`solve_steady_systems` call: a sparse LU reused for every set of
boundary values (small networks), a Jacobi-preconditioned CG kernel on all directions in one pass (large
ones), or PETSc CG + hypre BoomerAMG (``"amg"``, optional; see docs/thermal.md for which wins where).
Transient: forward Euler on ``m_i c_i dT_i/dt = b_i - (A T)_i`` with the Gershgorin-stable step
``dt = f min_i m_i c_i / sum_j h_ij``, stopped by Eq. (21) ``|q_out - q_in| / q_in < zeta``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import splu

__all__ = ["DIRECT_MAX", "HeatNetwork", "LINEAR_SOLVERS", "SolveInfo", "TransientRecord", "explicit_step_bound",
           "petsc_or_reason", "solve_steady_systems"]


@dataclass(frozen=True)
class TransientRecord:
    """History of an explicit run.

    Attributes:
        dt: time step (s).
        steps: number of steps taken.
        converged: whether Eq. (21) was met before ``max_steps``.
        times ((K,) ndarray): sample times (s).
        heat_in ((K,) ndarray): heat entering from the hot boundary at those times (W).
        heat_out ((K,) ndarray): heat leaving to the cold boundary (W).
        snapshot_times ((S,) ndarray): times of the temperature snapshots (s).
        snapshots ((S, N) ndarray): particle temperatures (K) at those times; from
            ``HeatNetwork.solve_explicit`` in solved-particle order, from ``compute_etc`` scattered to
            all N particles (NaN for floating ones, imposed values on the border shell).
    """

    dt: float
    steps: int
    converged: bool
    times: np.ndarray
    heat_in: np.ndarray
    heat_out: np.ndarray
    snapshot_times: np.ndarray
    snapshots: np.ndarray = field(repr=False)


#: ``ThermalSettings.linear_solver`` choices (see :func:`solve_steady_systems`)
LINEAR_SOLVERS = ("auto", "direct", "cg", "amg")
#: ``"auto"`` factorises (sparse LU) up to this many unknowns
DIRECT_MAX = 4000


@dataclass(frozen=True)
class SolveInfo:
    """How one :func:`solve_steady_systems` call solved its systems.

    Attributes:
        requested: the ``method`` asked for (a key of ``LINEAR_SOLVERS``).
        method: what solved them: ``"direct"`` (sparse LU), ``"cg"`` (Jacobi-preconditioned CG, the
            Numba kernel) or ``"amg"`` (PETSc CG preconditioned by hypre BoomerAMG).
        iterations ((k,) tuple of int): iterations per right-hand side (0 for direct).
        preconditioner_seconds: building the preconditioners / factorisations (s).
        solve_seconds: the solves (s).
        note: why ``method`` differs from the request, or "" (e.g. petsc4py missing, CG not converged).
    """

    requested: str
    method: str
    iterations: tuple
    preconditioner_seconds: float
    solve_seconds: float
    note: str = ""


_PETSC = None  # (module, None) or (None, reason), set on first use


def petsc_or_reason():
    """(petsc4py.PETSc, None) if importable with hypre, else (None, why not). Imported lazily: dem needs no PETSc."""
    global _PETSC
    if _PETSC is None:
        try:
            from petsc4py import PETSc  # optional third-party part (installed with dolfinx)
        except ImportError as e:
            _PETSC = (None, f"petsc4py is not importable ({e})")
        else:
            if np.dtype(PETSc.ScalarType) != np.float64:
                _PETSC = (None, f"petsc4py has scalar type {np.dtype(PETSc.ScalarType)}, not float64")
            elif not PETSc.Sys.hasExternalPackage("hypre"):
                _PETSC = (None, "PETSc was built without hypre")
            else:
                _PETSC = (PETSc, None)
    return _PETSC


def solve_steady_systems(systems, rhs, x0=None, *, method: str = "auto", tol: float = 1e-8,
                         direct_max: int = DIRECT_MAX) -> tuple[list, SolveInfo]:
    """Solve ``systems[c].matrix x_c = rhs[c]`` for every c; the systems may repeat (same object) or differ.

    Right-hand sides of the same system object are solved together: one LU, one batched Jacobi-CG pass
    or one AMG hierarchy. Distinct systems over the same edges and free particles that differ only in their
    couplings (``bc="walls"``: the hot/cold walls change with the direction) are padded onto the union of
    their unknowns (:func:`_padded_group`) so that one pass of the CG kernel serves them all (per-column
    diagonals; 0.58-0.74x the CPU time of three separate solves on the 18k packing). AMG builds one
    hierarchy per distinct matrix: one hierarchy of the padded union with every coupling preconditions
    each walls system too, but CG then needs 24-27 iterations instead of 6, which costs 1.6-2.1x the
    three set-ups.

    Args:
        systems: sequence of ``HeatNetwork``.
        rhs: one (n_unknowns,) right-hand side per entry of ``systems``.
        x0: one initial guess (or None for zero) per entry, or None.
        method: ``"direct"`` (sparse LU, iterative refinement once), ``"cg"`` (the Numba Jacobi-PCG kernel),
            ``"amg"`` (PETSc CG + hypre BoomerAMG; falls back to ``"cg"`` with a note if petsc4py is not
            importable) or ``"auto"``: direct up to ``direct_max`` unknowns, else ``"cg"``.
            An iterative solve that does not converge falls back to LU (noted).
        tol: relative residual ||b - A x|| <= tol ||b|| of the iterative methods.

    Returns:
        (solutions in the order of ``systems``, SolveInfo).
    """
    if method not in LINEAR_SOLVERS:
        raise ValueError(f"linear solver must be one of {', '.join(map(repr, LINEAR_SOLVERS))}, got {method!r}")
    k = len(systems)
    if len(rhs) != k or (x0 is not None and len(x0) != k):
        raise ValueError(f"{k} systems need {k} right-hand sides and initial guesses")
    x0 = [None] * k if x0 is None else list(x0)
    chosen, note = method, ""
    if method == "auto":
        chosen = "direct" if max(hn.n_unknowns for hn in systems) <= direct_max else "cg"
    if chosen == "amg":
        petsc, why = petsc_or_reason()
        if petsc is None:
            chosen, note = "cg", f"amg requested but {why}: used the Jacobi-CG kernel"
    groups: dict[int, list[int]] = {}
    for c, hn in enumerate(systems):
        groups.setdefault(id(hn), []).append(c)
    out = [None] * k
    iters = [0] * k
    t_pc = t_sol = 0.0
    failed = []
    if chosen == "amg":
        for members in groups.values():  # one hierarchy per distinct matrix (a padded shared one costs more)
            xs, its, tp, ts = _solve_amg(systems, rhs, x0, members, tol)
            t_pc, t_sol = t_pc + tp, t_sol + ts
            for c, x, it in zip(members, xs, its):
                out[c], iters[c] = x, it
                if x is None:
                    failed.append(c)
    elif chosen == "cg":
        t0 = time.perf_counter()
        batches = _batches(systems, groups)
        t_pc += time.perf_counter() - t0
        for members, padded in batches:
            xs, its, tp, ts = _solve_cg(systems, rhs, x0, members, padded, tol)
            t_pc, t_sol = t_pc + tp, t_sol + ts
            for c, x in zip(members, xs):
                out[c], iters[c] = x, its
                if x is None:
                    failed.append(c)
    if failed:
        note = (note + "; " if note else "") + f"{chosen} did not converge to tol {tol:g}: sparse LU instead"
    for members in groups.values():
        todo = [c for c in members if out[c] is None]
        if not todo:
            continue
        hn = systems[todo[0]]
        t0 = time.perf_counter()
        hn.factorize()
        t1 = time.perf_counter()
        b = np.stack([rhs[c] for c in todo], axis=1)
        x = np.stack([hn._lu.solve(b[:, col]) for col in range(b.shape[1])], axis=1)
        r = b - hn.matrix @ x  # one step of iterative refinement keeps high conductance contrasts accurate
        x = x + np.stack([hn._lu.solve(r[:, col]) for col in range(b.shape[1])], axis=1)
        t_pc, t_sol = t_pc + t1 - t0, t_sol + time.perf_counter() - t1
        for col, c in enumerate(todo):
            out[c], iters[c] = x[:, col], 0
    used = "direct" if chosen == "direct" or len(failed) == k else chosen
    info = SolveInfo(method, used, tuple(int(i) for i in iters), t_pc, t_sol, note)
    for hn in systems:
        hn.last_method, hn.last_iterations, hn.last_info = used, max(iters), info
    return out, info


def _batches(systems, groups):
    """[(members, padded)]: one batch per group of right-hand sides solved in one pass of the CG kernel.

    Distinct systems whose kept edges are equal (they differ in couplings only) form one batch with
    ``padded = _padded_group(...)``; a system on its own has ``padded = None``.
    """
    reps = [systems[m[0]] for m in groups.values()]
    members = list(groups.values())
    if len(reps) > 1 and all(_same_edges(reps[0], hn) for hn in reps[1:]):
        return [([c for m in members for c in m], _padded_group(reps))]
    return [(m, None) for m in members]


def _same_edges(a, b) -> bool:
    return a.n == b.n and all(x is y or np.array_equal(x, y) for x, y in zip(a._edges, b._edges))


def _padded_group(reps):
    """One matrix layout for systems that differ only in their couplings (one pass of the CG kernel).

    U is the union of their solved particles; P = L_U + diag(all couplings of all systems) (SPD: every
    component in U has a coupling in some system). System s becomes ``A_s`` on its own unknowns and
    ``P`` on the particles of U it leaves floating (F_s): those are whole components, disconnected from its
    unknowns, so the padded matrix is block-diagonal, SPD, and its solution on the unknowns is exactly that
    of ``A_s`` (0 on F_s for a zero load there). All padded matrices share the off-diagonal part.

    Returns (off-diagonal CSR on U, {id(system): (diagonal of padded A_s, map)}), map giving the U index of
    each of the system's unknowns.
    """
    n = reps[0].n
    union = np.zeros(n, dtype=bool)
    cdiag = np.zeros(n)
    for hn in reps:
        union |= hn.solved
        cdiag += np.bincount(hn._coupling_particle, hn._ch_u, minlength=n)
    uidx = np.full(n, -1, dtype=np.int64)
    uidx[union] = np.arange(int(union.sum()))
    nu = int(union.sum())
    ei, ej, eh = reps[0]._edges
    ok = union[ei]
    ui, uj, uh = uidx[ei[ok]], uidx[ej[ok]], eh[ok]
    lap_diag = np.bincount(ui, uh, minlength=nu) + np.bincount(uj, uh, minlength=nu)
    off = sp.csr_matrix((np.concatenate([-uh, -uh]), (np.concatenate([ui, uj]), np.concatenate([uj, ui]))),
                        shape=(nu, nu))
    c_all = cdiag[union]
    padded = {}
    for hn in reps:
        own = np.bincount(hn._coupling_particle, hn._ch_u, minlength=n)[union]
        floating = ~hn.solved[union]
        padded[id(hn)] = (lap_diag + own + np.where(floating, c_all, 0.0), uidx[np.flatnonzero(hn.solved)])
    return off, padded


def _solve_cg(systems, rhs, x0, members, padded, tol):
    """The Jacobi-CG kernel on the right-hand sides ``members`` in one pass (one system, or a padded group).

    Returns (solutions or None if not converged, iterations, set-up s, solve s)."""
    t0 = time.perf_counter()
    if padded is None:
        hn = systems[members[0]]
        indptr, indices, data, d = hn.jacobi_arrays()
        diag = np.repeat(d[:, None], len(members), axis=1)
        maps = [None] * len(members)
        size = hn.n_unknowns
    else:
        off, pa = padded
        off = off.tocsr()
        off.sort_indices()
        indptr, indices = off.indptr.astype(np.int32), off.indices.astype(np.int32)
        data = np.ascontiguousarray(off.data)
        diag = np.ascontiguousarray(np.stack([pa[id(systems[c])][0] for c in members], axis=1))
        maps = [pa[id(systems[c])][1] for c in members]
        size = off.shape[0]
    b = np.zeros((size, len(members)))
    x = np.zeros((size, len(members)))
    for col, (c, umap) in enumerate(zip(members, maps)):
        sel = slice(None) if umap is None else umap
        b[sel, col] = rhs[c]
        if x0[c] is not None and np.any(rhs[c]):  # a zero load has the zero solution
            x[sel, col] = x0[c]
    t1 = time.perf_counter()
    its, ok = _jacobi_pcg(indptr, indices, data, diag, b, x, tol, 10 * size + 100)
    xs = [(x[:, col].copy() if umap is None else x[umap, col]) if ok else None for col, umap in enumerate(maps)]
    return xs, int(its), t1 - t0, time.perf_counter() - t1


#: BoomerAMG options (prefix-local): HMIS coarsening with ext+i interpolation (P_max 4) set up in 0.75x the
#: time of the defaults for the same iterations on the 18k networks; one V-cycle per CG iteration
_AMG_OPTIONS = {"pc_hypre_type": "boomeramg", "pc_hypre_boomeramg_coarsen_type": "HMIS",
                "pc_hypre_boomeramg_interp_type": "ext+i", "pc_hypre_boomeramg_P_max": "4"}


def _petsc_mat(PETSc, A):
    A = A.tocsr()
    A.sort_indices()
    return PETSc.Mat().createAIJ(size=A.shape, csr=(A.indptr.astype(PETSc.IntType), A.indices.astype(PETSc.IntType),
                                                    np.ascontiguousarray(A.data)), comm=PETSc.COMM_SELF)


def _solve_amg(systems, rhs, x0, members, tol):
    """CG + BoomerAMG on the right-hand sides ``members`` (all of one system): one hierarchy for them.

    Returns (solutions or None where not converged, iterations, preconditioner s, solve s)."""
    PETSc, _ = petsc_or_reason()
    t0 = time.perf_counter()
    hn = systems[members[0]]
    mat = _petsc_mat(PETSc, hn.matrix)
    ksp = PETSc.KSP().create(comm=PETSc.COMM_SELF)
    prefix = "granetc_thermal_"
    ksp.setOptionsPrefix(prefix)
    opts = PETSc.Options()
    for key, v in _AMG_OPTIONS.items():
        opts[prefix + key] = v
    ksp.setType("cg")
    ksp.getPC().setType("hypre")
    ksp.setFromOptions()
    for key in _AMG_OPTIONS:
        opts.delValue(prefix + key)
    ksp.setNormType(PETSc.KSP.NormType.UNPRECONDITIONED)  # stop on ||b - A x|| <= tol ||b||, as the kernel
    ksp.setTolerances(rtol=tol, atol=0.0, max_it=max(1000, hn.n_unknowns))
    ksp.setInitialGuessNonzero(True)
    ksp.setOperators(mat, mat)
    ksp.setUp()
    t_pc = time.perf_counter() - t0
    t1 = time.perf_counter()
    xs, its = [], []
    bv, xv = mat.createVecRight(), mat.createVecLeft()
    for c in members:
        b = np.ascontiguousarray(rhs[c], dtype=float)
        x = np.zeros(hn.n_unknowns) if x0[c] is None or not np.any(b) else np.array(x0[c], dtype=float)
        bv.setArray(b)
        xv.setArray(x)
        ksp.solve(bv, xv)
        xs.append(xv.getArray().copy() if ksp.getConvergedReason() > 0 else None)
        its.append(int(ksp.getIterationNumber()))
    ksp.destroy()
    mat.destroy()
    return xs, its, t_pc, time.perf_counter() - t1


@njit(cache=True)
def _euler_chunk(indptr, indices, data, b, dt_over_c, temp, cp, ch, ct, nsteps, zeta, q_in, q_out,
                 src_in, src_out):  # pragma: no cover
    n = temp.shape[0]
    new = np.empty(n)
    for step in range(nsteps):
        for r in range(n):
            s = b[r]
            for k in range(indptr[r], indptr[r + 1]):
                s -= data[k] * temp[indices[k]]
            new[r] = temp[r] + dt_over_c[r] * s
        for r in range(n):
            temp[r] = new[r]
        qi = src_in
        qo = src_out
        for k in range(cp.shape[0]):
            f = ch[k] * (ct[k] - temp[cp[k]])
            if f > 0.0:
                qi += f
            else:
                qo -= f
        q_in[step] = qi
        q_out[step] = qo
        if qi > 0.0 and abs(qo - qi) < zeta * qi:
            return step + 1, True
    return nsteps, False


@njit(cache=True, fastmath=True)
def _jacobi_pcg(indptr, indices, offdiag, diag, b, x, tol, maxiter):  # pragma: no cover - compiled
    """Jacobi-preconditioned CG on the k columns of b, x at once: A_c = diag(diag[:, c]) + one off-diagonal CSR
    (int32 indices) shared by every column.

    One pass over the off-diagonal matrix per iteration serves every column (k = 3: 0.8x the time of three
    separate solves); k = 1 is the single right-hand side. Columns may have their own diagonal (the walls
    systems differ in their couplings only). x holds the initial guesses and the results. A column stops
    when ||r|| <= tol ||b|| (||b|| > 0 expected). Returns (iterations, converged).
    """
    n, k = b.shape
    inv = np.empty((n, k))
    r = np.empty((n, k))
    p = np.empty((n, k))
    q = np.empty((n, k))
    bn = np.zeros(k)
    rz = np.zeros(k)
    rn = np.zeros(k)
    pq = np.zeros(k)
    rzn = np.zeros(k)
    alpha = np.zeros(k)
    beta = np.zeros(k)
    for i in range(n):
        for c in range(k):
            inv[i, c] = 1.0 / diag[i, c]
            r[i, c] = b[i, c] - diag[i, c] * x[i, c]
        for e in range(indptr[i], indptr[i + 1]):
            v = offdiag[e]
            j = indices[e]
            for c in range(k):
                r[i, c] -= v * x[j, c]
        for c in range(k):
            p[i, c] = r[i, c] * inv[i, c]
            rz[c] += r[i, c] * p[i, c]
            bn[c] += b[i, c] * b[i, c]
            rn[c] += r[i, c] * r[i, c]
    done = rn <= tol * tol * bn
    for it in range(maxiter):
        if np.all(done):
            return it, True
        pq[:] = 0.0
        for i in range(n):
            for c in range(k):
                q[i, c] = diag[i, c] * p[i, c]
            for e in range(indptr[i], indptr[i + 1]):
                v = offdiag[e]
                j = indices[e]
                for c in range(k):
                    q[i, c] += v * p[j, c]
            for c in range(k):
                pq[c] += p[i, c] * q[i, c]
        for c in range(k):
            alpha[c] = rz[c] / pq[c] if (not done[c] and pq[c] > 0.0) else 0.0
        rn[:] = 0.0
        rzn[:] = 0.0
        for i in range(n):
            for c in range(k):
                x[i, c] += alpha[c] * p[i, c]
                ri = r[i, c] - alpha[c] * q[i, c]
                r[i, c] = ri
                rn[c] += ri * ri
                rzn[c] += ri * ri * inv[i, c]
        for c in range(k):
            if not done[c]:
                done[c] = rn[c] <= tol * tol * bn[c]
            beta[c] = rzn[c] / rz[c] if rz[c] > 0.0 else 0.0
            rz[c] = rzn[c]
        for i in range(n):
            for c in range(k):
                p[i, c] = inv[i, c] * r[i, c] + beta[c] * p[i, c]
    return maxiter, bool(np.all(done))


def explicit_step_bound(diag: np.ndarray, heat_capacity: np.ndarray) -> float:
    """Gershgorin bound min_i C_i / sum_j h_ij (s) below which forward Euler is stable."""
    d = np.asarray(diag)
    ok = d > 0
    if not np.any(ok):
        raise ValueError("the heat network has no conducting contacts")
    return float(np.min(np.asarray(heat_capacity)[ok] / d[ok]))


class HeatNetwork:
    """A particle heat network with fixed-temperature couplings.

    Args:
        n: number of particles.
        edge_i, edge_j ((E,) int): particle pairs exchanging heat (free-free or any; pairs
            touching a fixed particle must be given as couplings instead).
        edge_h ((E,) float): conductances (W/K), >= 0 (zeros are dropped).
        free ((N,) bool): particles whose temperature is unknown.
        coupling_particle ((B,) int): free particle of each boundary coupling.
        coupling_h ((B,) float): conductance of each coupling (W/K).
    """

    def __init__(self, n, edge_i, edge_j, edge_h, free, coupling_particle, coupling_h):
        edge_i = np.asarray(edge_i, dtype=np.int64)
        edge_j = np.asarray(edge_j, dtype=np.int64)
        edge_h = np.asarray(edge_h, dtype=float)
        free = np.asarray(free, dtype=bool)
        cp = np.asarray(coupling_particle, dtype=np.int64)
        ch = np.asarray(coupling_h, dtype=float)
        keep = (edge_h > 0) & free[edge_i] & free[edge_j]
        ei, ej, eh = edge_i[keep], edge_j[keep], edge_h[keep]
        kc = (ch > 0) & free[cp]
        self._coupling_keep = kc
        cp_k, ch_k = cp[kc], ch[kc]
        # floating clusters: components of the free subgraph without a coupling
        adj = sp.coo_matrix((np.ones(ei.shape[0]), (ei, ej)), shape=(n, n)).tocsr()
        ncomp, label = connected_components(adj, directed=False)
        anchored = np.zeros(ncomp, dtype=bool)
        anchored[label[cp_k]] = True
        solve = free & anchored[label]
        self.n = int(n)
        self.floating = free & ~solve
        self.solved = solve
        idx = np.full(n, -1, dtype=np.int64)
        idx[solve] = np.arange(int(solve.sum()))
        self.index = idx
        nu = int(solve.sum())
        self.n_unknowns = nu
        ok = solve[ei]  # both ends are in the same component, so both solved
        ui, uj, uh = idx[ei[ok]], idx[ej[ok]], eh[ok]
        ok_c = solve[cp_k]
        self._cp_u = np.ascontiguousarray(idx[cp_k[ok_c]])
        self._ch_u = np.ascontiguousarray(ch_k[ok_c])
        self._coupling_used = np.flatnonzero(kc)[ok_c]  # indices into the original coupling list
        # one bincount over the concatenation sums each entry in the order the former np.add.at calls did
        # (i ends, j ends, couplings), so LU results stay bit-identical (sweep tables are compared at 1e-12)
        self.diag = np.bincount(np.concatenate([ui, uj, self._cp_u]), np.concatenate([uh, uh, self._ch_u]),
                                minlength=nu).astype(float)
        self._uedges = (ui, uj, uh)
        self._matrix = None  # built on first use (a padded walls solve never needs it)
        self._edges = (ei, ej, eh)  # kept edges (particle indices): a shared preconditioner compares them
        self._coupling_particle = np.ascontiguousarray(cp_k[ok_c])
        self._lu = None
        self._offdiag = None
        self.last_method = None
        self.last_iterations = 0
        self.last_info: SolveInfo | None = None

    def rhs(self, coupling_temperature, source=None) -> np.ndarray:
        """b = sum over couplings of h_b T_b per unknown, plus the heat ``source`` ((N,), W) if given (W)."""
        t = np.asarray(coupling_temperature, dtype=float)[self._coupling_used]
        b = np.bincount(self._cp_u, self._ch_u * t, minlength=self.n_unknowns).astype(float)
        if source is not None:
            b += np.asarray(source, dtype=float)[self.solved]
        return b

    @property
    def matrix(self) -> sp.csr_matrix:
        """The (n_unknowns, n_unknowns) SPD system matrix L_UU + diag(h_b) (W/K), CSR."""
        if self._matrix is None:
            ui, uj, uh = self._uedges
            nu = self.n_unknowns
            self._matrix = sp.csr_matrix((np.concatenate([-uh, -uh, self.diag]),
                                          (np.concatenate([ui, uj, np.arange(nu)]),
                                           np.concatenate([uj, ui, np.arange(nu)]))), shape=(nu, nu))
        return self._matrix

    def factorize(self) -> None:
        """Sparse LU of the system matrix (done once; reused by every :meth:`solve_steady`)."""
        if self._lu is None and self.n_unknowns:
            # the matrix is symmetric positive definite (a weighted Laplacian plus positive boundary
            # couplings): symmetric mode with a minimum-degree ordering on A + A^T and no pivoting
            # keeps the fill ~10x lower than the default COLAMD (0.2 s vs 1.2 s for 18k spheres)
            self._lu = splu(self.matrix.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                            options=dict(SymmetricMode=True))

    def jacobi_arrays(self) -> tuple:
        """(indptr, indices, off-diagonal values, diagonal) of the matrix for the Jacobi-CG kernel (built once;
        int32 indices halve the index traffic)."""
        if self._offdiag is None:
            ui, uj, uh = self._uedges
            nu = self.n_unknowns
            off = sp.csr_matrix((np.concatenate([-uh, -uh]), (np.concatenate([ui, uj]), np.concatenate([uj, ui]))),
                                shape=(nu, nu))
            off.sum_duplicates()  # sorted, no duplicates
            self._offdiag = (off.indptr.astype(np.int32), off.indices.astype(np.int32),
                             np.ascontiguousarray(off.data), np.ascontiguousarray(self.diag))
        return self._offdiag

    def solve_steady(self, coupling_temperature, *, source=None, method: str = "auto", tol: float = 1e-8,
                     direct_max: int = DIRECT_MAX, x0=None) -> np.ndarray:
        """Steady temperatures of the solved particles, in index order (K).

        Args:
            coupling_temperature: (B,) fixed temperatures, or (k, B) for k right-hand sides
                (returned as (k, n_unknowns)).
            source: heat injected into each particle (W), (N,) or (k, N) like ``coupling_temperature``;
                None for none (a periodic mode's G.shift terms enter here).
            method: a key of ``LINEAR_SOLVERS`` (see :func:`solve_steady_systems`).
            tol: relative residual ||b - A x|| <= tol ||b|| of the iterative solvers.
            x0: initial guess, (n_unknowns,) or (k, n_unknowns); None for zero.

        The method used, its iterations and the stage seconds are in ``last_info`` (``last_method``,
        ``last_iterations``).
        """
        tb = np.atleast_2d(np.asarray(coupling_temperature, dtype=float))
        many = np.ndim(coupling_temperature) == 2
        if not self.n_unknowns:
            return np.zeros((tb.shape[0], 0)) if many else np.zeros(0)
        src = [None] * tb.shape[0] if source is None else np.atleast_2d(np.asarray(source, dtype=float))
        if len(src) != tb.shape[0]:
            raise ValueError(f"{len(src)} source vectors for {tb.shape[0]} sets of coupling temperatures")
        guesses = [None] * tb.shape[0] if x0 is None else list(np.atleast_2d(np.asarray(x0, dtype=float)))
        xs, _ = solve_steady_systems([self] * tb.shape[0], [self.rhs(t, q) for t, q in zip(tb, src)], guesses,
                                     method=method, tol=tol, direct_max=direct_max)
        x = np.stack(xs)
        return x if many else x[0]

    def scatter(self, values, fill=np.nan) -> np.ndarray:
        """(N,) array with ``values`` on the solved particles and ``fill`` elsewhere."""
        out = np.full(self.n, fill, dtype=float)
        out[self.solved] = values
        return out

    def solve_explicit(self, coupling_temperature, heat_capacity, initial, *, zeta: float, dt_factor: float,
                       max_steps: int, source=None, chunk: int = 4096, n_snapshots: int = 6,
                       samples_per_chunk: int = 64, progress=None) -> tuple[np.ndarray, TransientRecord]:
        """Integrate Eq. (8) from ``initial`` until Eq. (21) holds.

        Args:
            coupling_temperature ((B,) ndarray): fixed temperatures of the couplings (K).
            heat_capacity ((N,) ndarray): m_i c_i per particle (J/K).
            initial ((N,) ndarray): initial particle temperatures (K).
            zeta: Eq. (21) tolerance.
            dt_factor: fraction of the Gershgorin step bound, in (0, 1].
            max_steps: step limit.
            source ((N,) ndarray | None): heat injected into each particle (W); its positive part counts
                as heat in and its negative part as heat out in Eq. (21).
            progress: optional ``progress(steps, info)`` after every chunk; info has ``imbalance``
                (|q_out - q_in| / q_in, the quantity Eq. (21) compares with ``zeta``), ``zeta``, ``max_steps``.

        Returns:
            (temperatures of solved particles in index order, TransientRecord).
        """
        cap = np.asarray(heat_capacity, dtype=float)[self.solved]
        dt = dt_factor * explicit_step_bound(self.diag, cap)
        m = self.matrix
        indptr = np.ascontiguousarray(m.indptr, dtype=np.int64)
        indices = np.ascontiguousarray(m.indices, dtype=np.int64)
        data = np.ascontiguousarray(m.data, dtype=float)
        b = self.rhs(coupling_temperature, source)
        src = np.zeros(0) if source is None else np.asarray(source, dtype=float)[self.solved]
        src_in, src_out = float(src[src > 0].sum()), float(-src[src < 0].sum())
        ct = np.ascontiguousarray(np.asarray(coupling_temperature, dtype=float)[self._coupling_used])
        dt_c = np.ascontiguousarray(dt / cap)
        temp = np.ascontiguousarray(np.asarray(initial, dtype=float)[self.solved]).copy()
        qi_buf = np.empty(chunk)
        qo_buf = np.empty(chunk)
        times, hin, hout = [0.0], [np.nan], [np.nan]
        snaps, snap_t = [temp.copy()], [0.0]
        next_snap = chunk
        steps, converged = 0, False
        while steps < max_steps and not converged:
            nst = min(chunk, max_steps - steps)
            done, converged = _euler_chunk(indptr, indices, data, b, dt_c, temp, self._cp_u, self._ch_u, ct,
                                           nst, zeta, qi_buf, qo_buf, src_in, src_out)
            stride = max(1, done // samples_per_chunk)
            sel = np.arange(stride - 1, done, stride)
            if sel.size == 0 or sel[-1] != done - 1:
                sel = np.append(sel, done - 1)
            times.extend(((steps + sel + 1) * dt).tolist())
            hin.extend(qi_buf[sel].tolist())
            hout.extend(qo_buf[sel].tolist())
            steps += int(done)
            if progress is not None and done > 0:
                qi, qo = float(qi_buf[done - 1]), float(qo_buf[done - 1])
                progress(steps, {"imbalance": abs(qo - qi) / qi if qi > 0 else math.inf, "zeta": zeta,
                                 "max_steps": max_steps})
            if steps >= next_snap or converged or steps >= max_steps:
                snaps.append(temp.copy())
                snap_t.append(steps * dt)
                next_snap *= 2
        if len(snaps) > n_snapshots:  # keep first, last and a log-spread of the rest
            keep = np.unique(np.round(np.geomspace(1, len(snaps) - 1, n_snapshots - 1)).astype(int))
            keep = np.concatenate([[0], keep])
            snaps = [snaps[k] for k in keep]
            snap_t = [snap_t[k] for k in keep]
        rec = TransientRecord(dt=float(dt), steps=steps, converged=bool(converged), times=np.asarray(times),
                              heat_in=np.asarray(hin), heat_out=np.asarray(hout), snapshot_times=np.asarray(snap_t),
                              snapshots=np.asarray(snaps))
        return temp, rec
