"""Steady and transient solvers of the particle heat network, Eq. (8).

The network has one unknown temperature per free particle. Particles exchange
heat over edges ``q_ij = h_ij (T_j - T_i)``; boundary couplings connect a free
particle to a fixed temperature (a hot/cold wall, or a particle of the border
shell). Free particles in connected components without any coupling are
*floating*: their temperature is undetermined at steady state, so they are
excluded and reported.

Steady state: ``(L_UU + diag(h_b)) T = sum h_b T_b (+ source)`` with ``L`` the weighted graph
Laplacian, solved by a sparse LU factorisation that is reused for every set of
boundary values (small networks) or by Jacobi-preconditioned CG on all sets at once (large ones). Transient: forward Euler on ``m_i c_i dT_i/dt = b_i - (A T)_i``
with the Gershgorin-stable step ``dt = f min_i m_i c_i / sum_j h_ij``, stopped by
Eq. (21) ``|q_out - q_in| / q_in < zeta``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import splu

__all__ = ["HeatNetwork", "TransientRecord", "explicit_step_bound"]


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
    """Jacobi-preconditioned CG on one right-hand side; A = diag + off-diagonal CSR (int32 indices).

    Stops when ||r|| <= tol ||b||; returns (iterations, converged). x holds the initial guess and the result.
    """
    n = b.shape[0]
    r = np.empty(n)
    p = np.empty(n)
    q = np.empty(n)
    bn = 0.0
    rz = 0.0
    rn = 0.0
    for i in range(n):
        s = b[i] - diag[i] * x[i]
        for e in range(indptr[i], indptr[i + 1]):
            s -= offdiag[e] * x[indices[e]]
        r[i] = s
        p[i] = s / diag[i]
        rz += s * p[i]
        bn += b[i] * b[i]
        rn += s * s
    thr = tol * tol * bn
    if rn <= thr:
        return 0, True
    for it in range(maxiter):
        pq = 0.0
        for i in range(n):
            s = diag[i] * p[i]
            for e in range(indptr[i], indptr[i + 1]):
                s += offdiag[e] * p[indices[e]]
            q[i] = s
            pq += p[i] * s
        if pq <= 0.0:
            return it, False
        alpha = rz / pq
        rn = 0.0
        rzn = 0.0
        for i in range(n):
            x[i] += alpha * p[i]
            ri = r[i] - alpha * q[i]
            r[i] = ri
            rn += ri * ri
            rzn += ri * ri / diag[i]
        if rn <= thr:
            return it + 1, True
        beta = rzn / rz
        rz = rzn
        for i in range(n):
            p[i] = r[i] / diag[i] + beta * p[i]
    return maxiter, False


@njit(cache=True, fastmath=True)
def _jacobi_pcg_block(indptr, indices, offdiag, diag, b, x, tol, maxiter):  # pragma: no cover - compiled
    """:func:`_jacobi_pcg` on the k columns of b, x at once: one pass over the matrix per iteration serves
    every column (0.8x the time of k separate solves at k = 3). A column stops when ||r|| <= tol ||b||."""
    n, k = b.shape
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
            r[i, c] = b[i, c] - diag[i] * x[i, c]
        for e in range(indptr[i], indptr[i + 1]):
            v = offdiag[e]
            j = indices[e]
            for c in range(k):
                r[i, c] -= v * x[j, c]
        for c in range(k):
            p[i, c] = r[i, c] / diag[i]
            rz[c] += r[i, c] * p[i, c]
            bn[c] += b[i, c] * b[i, c]
            rn[c] += r[i, c] * r[i, c]
    done = rn <= tol * tol * bn
    for it in range(maxiter):
        if np.all(done):
            return it, True
        pq[:] = 0.0
        for i in range(n):
            di = diag[i]
            for c in range(k):
                q[i, c] = di * p[i, c]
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
            di = 1.0 / diag[i]
            for c in range(k):
                x[i, c] += alpha[c] * p[i, c]
                ri = r[i, c] - alpha[c] * q[i, c]
                r[i, c] = ri
                rn[c] += ri * ri
                rzn[c] += ri * ri * di
        for c in range(k):
            if not done[c]:
                done[c] = rn[c] <= tol * tol * bn[c]
            beta[c] = rzn[c] / rz[c] if rz[c] > 0.0 else 0.0
            rz[c] = rzn[c]
        for i in range(n):
            di = 1.0 / diag[i]
            for c in range(k):
                p[i, c] = di * r[i, c] + beta[c] * p[i, c]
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
        diag = np.zeros(nu)
        np.add.at(diag, ui, uh)
        np.add.at(diag, uj, uh)
        np.add.at(diag, self._cp_u, self._ch_u)
        self.diag = diag
        rows = np.concatenate([ui, uj, np.arange(nu)])
        cols = np.concatenate([uj, ui, np.arange(nu)])
        vals = np.concatenate([-uh, -uh, diag])
        self.matrix = sp.csr_matrix((vals, (rows, cols)), shape=(nu, nu))
        self._lu = None
        self._offdiag = None
        self.last_method = None
        self.last_iterations = 0

    def rhs(self, coupling_temperature, source=None) -> np.ndarray:
        """b = sum over couplings of h_b T_b per unknown, plus the heat ``source`` ((N,), W) if given (W)."""
        t = np.asarray(coupling_temperature, dtype=float)[self._coupling_used]
        b = np.zeros(self.n_unknowns)
        np.add.at(b, self._cp_u, self._ch_u * t)
        if source is not None:
            b += np.asarray(source, dtype=float)[self.solved]
        return b

    def factorize(self) -> None:
        """Sparse LU of the system matrix (done once; reused by every :meth:`solve_steady`)."""
        if self._lu is None and self.n_unknowns:
            # the matrix is symmetric positive definite (a weighted Laplacian plus positive boundary
            # couplings): symmetric mode with a minimum-degree ordering on A + A^T and no pivoting
            # keeps the fill ~10x lower than the default COLAMD (0.2 s vs 1.2 s for 18k spheres)
            self._lu = splu(self.matrix.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                            options=dict(SymmetricMode=True))

    def solve_steady(self, coupling_temperature, *, source=None, method: str = "auto", tol: float = 1e-12,
                     direct_max: int = 4000) -> np.ndarray:
        """Steady temperatures of the solved particles, in index order (K).

        Args:
            coupling_temperature: (B,) fixed temperatures, or (k, B) for k right-hand sides
                (returned as (k, n_unknowns)).
            source: heat injected into each particle (W), (N,) or (k, N) like ``coupling_temperature``;
                None for none (a periodic mode's G.shift terms enter here).
            method: ``"direct"`` (sparse LU, reused), ``"cg"`` (Jacobi-preconditioned CG, all
                right-hand sides in one pass over the matrix, falling back to LU if it does not converge), or
                ``"auto"``: direct up to ``direct_max`` unknowns, else CG. Sparse LU of 3-D
                networks fills in badly (a 27^3 cubic lattice: 7e6 factor entries, ~3 s), while CG
                needs a few hundred iterations there. Jacobi beat IC(0) (0.83x the CPU time on the 18k
                stand-in, IC(0) needs 2.5x fewer iterations but its triangular solves cost two matrix
                passes and its factorisation more), as did scipy's Jacobi-CG (1.0x IC(0)) and
                PETSc/hypre BoomerAMG (11 iterations, but its set-up costs more than it saves here);
                see docs/thermal.md.
            tol: CG relative residual.
        """
        tb = np.atleast_2d(np.asarray(coupling_temperature, dtype=float))
        many = np.ndim(coupling_temperature) == 2
        if not self.n_unknowns:
            return np.zeros((tb.shape[0], 0)) if many else np.zeros(0)
        if method not in ("auto", "direct", "cg"):
            raise ValueError(f"linear solver must be 'auto', 'direct' or 'cg', got {method!r}")
        src = [None] * tb.shape[0] if source is None else np.atleast_2d(np.asarray(source, dtype=float))
        if len(src) != tb.shape[0]:
            raise ValueError(f"{len(src)} source vectors for {tb.shape[0]} sets of coupling temperatures")
        b = np.stack([self.rhs(t, q) for t, q in zip(tb, src)], axis=1)
        use_cg = method == "cg" or (method == "auto" and self.n_unknowns > direct_max)
        x = None
        self.last_method = "direct"
        if use_cg:
            if self._offdiag is None:  # the off-diagonal part once, int32 indices (half the index traffic)
                off = (self.matrix - sp.diags(self.matrix.diagonal())).tocsr()
                off.eliminate_zeros()
                off.sort_indices()
                self._offdiag = (off.indptr.astype(np.int32), off.indices.astype(np.int32),
                                 np.ascontiguousarray(off.data), np.ascontiguousarray(self.matrix.diagonal()))
            maxit = 10 * self.n_unknowns + 100
            if b.shape[1] == 1:
                x1 = np.zeros(self.n_unknowns)
                its, ok = _jacobi_pcg(*self._offdiag, np.ascontiguousarray(b[:, 0]), x1, tol, maxit)
                x = x1[:, None]
            else:
                x = np.zeros_like(b)
                its, ok = _jacobi_pcg_block(*self._offdiag, np.ascontiguousarray(b), x, tol, maxit)
            self.last_iterations = int(its)
            if ok:
                self.last_method = "cg"
            else:
                x = None
        if x is None:
            self.factorize()
            x = np.stack([self._lu.solve(b[:, c]) for c in range(b.shape[1])], axis=1)
            # one step of iterative refinement keeps high conductance contrasts accurate
            r = b - self.matrix @ x
            x = x + np.stack([self._lu.solve(r[:, c]) for c in range(b.shape[1])], axis=1)
        return x.T if many else x[:, 0]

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
