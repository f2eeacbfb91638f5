"""RVE averages and the effective thermal conductivity tensor (paper section 3).

Average heat flux in two discrete forms that agree exactly at steady state, the
best-fit average temperature gradient (the paper's missing section 3.2), Fourier's
law ``<q> = -K g`` per imposed gradient, and the full tensor from three gradients.
See docs/thermal.md for the derivation of which volume and which contacts enter.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from ..effects import validate_effects
from .conductance import ContactConductances, as_materials, contact_conductances
from .settings import ThermalSettings
from .solver import HeatNetwork, TransientRecord

__all__ = ["DirectionResult", "EtcResult", "compute_etc", "best_fit_gradient", "fabric_estimate"]


def best_fit_gradient(positions, temperatures) -> np.ndarray:
    """Best-fit gradient g minimising sum_i (T_i - Tbar - g.(x_i - xbar))^2 (K/m).

    Relative positions and temperatures are taken about their means (Eqs. 22-25), so the
    result does not depend on the origin or on T0. Axes with no spread (a chain) get 0
    (minimum-norm least squares).
    """
    x = np.asarray(positions, dtype=float)
    t = np.asarray(temperatures, dtype=float)
    if x.shape[0] < 2:
        return np.full(3, np.nan)
    xc = x - x.mean(axis=0)
    tc = t - t.mean()
    scale = float(np.max(np.abs(xc))) or 1.0
    g, *_ = np.linalg.lstsq(xc / scale, tc, rcond=1e-10)
    return g / scale


def fabric_estimate(h, branch, volume) -> np.ndarray:
    """Affine (fabric-tensor) estimate K = (1/V) sum_c h_c l_c (x) l_c (W/m/K), Jagota & Hui (1990)."""
    l = np.asarray(branch, dtype=float)
    return np.einsum("c,ca,cb->ab", np.asarray(h, dtype=float), l, l) / volume


@dataclass(frozen=True)
class DirectionResult:
    """The steady (or converged transient) solution for one imposed gradient direction.

    Attributes:
        axis: 0, 1 or 2.
        temperatures ((N,) ndarray): particle temperatures (K); NaN for floating particles.
        contact_heat_flow ((M,) ndarray): heat flowing along each contact from its first
            particle i to its second j, h (T_i - T_j) (W); 0 if an end is floating.
        wall_heat_flow ((W,) ndarray): heat flowing from the particle into the wall (W);
            0 for adiabatic walls and in border mode.
        flux_contact ((3,) ndarray): <q> = (1/V) sum_c q_c l_c (W/m^2).
        flux_boundary ((3,) ndarray): <q> = -(1/V) sum_b x_b q_b (W/m^2).
        gradient ((3,) ndarray): best-fit temperature gradient (K/m).
        imposed_gradient ((3,) ndarray): nominal gradient -delta_t/L e_axis (K/m).
        k_e: -<q>_axis / g_axis (W/m/K), the paper's scalar ETC.
        heat_in: heat entering from the hot side (W).
        heat_out: heat leaving to the cold side (W).
        floating ((N,) bool ndarray): particles excluded as floating.
        transient: record of the explicit run, or None for the steady solver.
    """

    axis: int
    temperatures: np.ndarray = field(repr=False)
    contact_heat_flow: np.ndarray = field(repr=False)
    wall_heat_flow: np.ndarray = field(repr=False)
    flux_contact: np.ndarray
    flux_boundary: np.ndarray
    gradient: np.ndarray
    imposed_gradient: np.ndarray
    k_e: float
    heat_in: float
    heat_out: float
    floating: np.ndarray = field(repr=False)
    transient: TransientRecord | None = field(default=None, repr=False)


@dataclass(frozen=True)
class EtcResult:
    """Effective thermal conductivity of an RVE.

    Attributes:
        tensor ((3, 3) ndarray): K = -[q1 q2 q3][g1 g2 g3]^-1 (W/m/K) with three directions; with
            fewer, the minimum-norm estimate -Q pinv(G) (only the columns along the measured
            gradients are meaningful).
        symmetric ((3, 3) ndarray): (K + K^T)/2.
        eigenvalues ((3,) ndarray): eigenvalues of the symmetric part, descending (NaN unless 3 directions).
        axes ((3, 3) ndarray): unit eigenvectors as columns.
        asymmetry: ||K - K^T|| / ||K + K^T|| (Frobenius), a quality figure (NaN unless 3 directions).
        k_e (Mapping[str, float]): the paper's scalar -<q>_a/g_a per direction (W/m/K).
        fabric ((3, 3) ndarray): affine estimate (1/V) sum h l (x) l (W/m/K).
        directions (Mapping[str, DirectionResult]): per-direction solutions.
        volume: averaging volume V (m^3).
        n_particles, n_contacts, n_wall_contacts: sizes of the network.
        n_floating: particles excluded as floating in at least one direction.
        n_inner: particles in the averaging region (all solved ones for walls, the inner box for border).
        bc, solver, modulus_form, border_thickness, effects: how it was computed (``solver`` is
            ``"explicit"``, ``"steady-direct"`` or ``"steady-cg"``).
        timings (Mapping[str, float]): wall-clock seconds per stage.
        conductances: the per-contact conductances used.
    """

    tensor: np.ndarray
    symmetric: np.ndarray
    eigenvalues: np.ndarray
    axes: np.ndarray
    asymmetry: float
    k_e: Mapping[str, float]
    fabric: np.ndarray
    directions: Mapping[str, DirectionResult] = field(repr=False)
    volume: float
    n_particles: int
    n_contacts: int
    n_wall_contacts: int
    n_floating: int
    n_inner: int
    bc: str
    solver: str
    modulus_form: str
    border_thickness: float | None
    effects: tuple[str, ...]
    timings: Mapping[str, float]
    conductances: ContactConductances = field(repr=False)

    @property
    def heat_in(self) -> dict:
        """Heat entering from the hot side per direction (W)."""
        return {k: r.heat_in for k, r in self.directions.items()}

    @property
    def heat_out(self) -> dict:
        """Heat leaving to the cold side per direction (W)."""
        return {k: r.heat_out for k, r in self.directions.items()}

    def summary(self) -> dict:
        """JSON-ready dict of the results (no per-particle arrays)."""
        def lst(a):
            return [[_f(v) for v in row] for row in np.asarray(a)] if np.ndim(a) == 2 else [_f(v) for v in a]

        d = {
            "etc_tensor": lst(self.tensor), "etc_symmetric": lst(self.symmetric),
            "etc_eigenvalues": lst(self.eigenvalues), "etc_axes": lst(self.axes),
            "etc_asymmetry": _f(self.asymmetry), "k_e": {k: _f(v) for k, v in self.k_e.items()},
            "fabric_estimate": lst(self.fabric), "volume": self.volume,
            "n_particles": self.n_particles, "n_contacts": self.n_contacts,
            "n_wall_contacts": self.n_wall_contacts, "n_floating": self.n_floating, "n_inner": self.n_inner,
            "bc": self.bc, "solver": self.solver, "modulus_form": self.modulus_form,
            "border_thickness": self.border_thickness, "effects": list(self.effects),
            "timings": dict(self.timings), "heat_in": {k: _f(v) for k, v in self.heat_in.items()},
            "heat_out": {k: _f(v) for k, v in self.heat_out.items()}, "directions": {},
        }
        for name, r in self.directions.items():
            dd = {"k_e": _f(r.k_e), "flux_contact": lst(r.flux_contact), "flux_boundary": lst(r.flux_boundary),
                  "gradient": lst(r.gradient), "imposed_gradient": lst(r.imposed_gradient),
                  "heat_in": _f(r.heat_in), "heat_out": _f(r.heat_out), "n_floating": int(r.floating.sum())}
            if r.transient is not None:
                tr = r.transient
                dd.update(steps=tr.steps, dt=tr.dt, converged=tr.converged, simulated_time=tr.steps * tr.dt)
            d["directions"][name] = dd
        return d


def _f(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def _shell_crossing(x_in, d, lo, hi) -> np.ndarray:
    """Fraction s in [0, 1] along x_in + s d where each segment leaves the box [lo, hi]."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t_hi = np.where(d > 0, (hi - x_in) / d, np.inf)
        t_lo = np.where(d < 0, (lo - x_in) / d, np.inf)
    s = np.minimum(t_hi, t_lo).min(axis=1)
    return np.clip(s, 0.0, 1.0)


def compute_etc(packing, contacts, materials=None, settings: ThermalSettings | None = None, *,
                effects=frozenset({"contact-conduction"}), roughness=None, wall_material=None) -> EtcResult:
    """The ETC tensor of a packing with a known contact network.

    Args:
        packing: ``dem.Packing``.
        contacts: ``dem.ContactNetwork`` with normal forces.
        materials: a ``Material`` or a sequence indexed by ``packing.material_ids`` (default zhang2011).
        settings: ``ThermalSettings`` (default: walls, x, steady).
        effects: enabled effects; ``contact-conduction`` is required, ``rough-contact`` adds Eqs. (16)-(19).
            ``bc="walls"`` implies ``wall-conduction`` on the two walls normal to each gradient.
        roughness: optional per-contact ``ContactRoughness`` overriding the materials' roughness.
        wall_material: material of the walls (default: the particle's own).

    Returns:
        EtcResult.

    Raises:
        ValueError: inconsistent inputs (no walls on a gradient axis with ``bc="walls"``, an empty
            inner region, no conducting path, ...).
    """
    t_start = time.perf_counter()
    s = settings or ThermalSettings()
    eff = set(validate_effects(effects))
    if s.bc == "walls":
        eff.add("wall-conduction")
    if s.solver == "explicit":
        eff.add("transient")
    mats = as_materials(materials)
    n = packing.n
    if contacts.n_contacts and int(max(contacts.j.max(), contacts.i.max())) >= n:
        raise ValueError(f"contact network refers to particle {int(contacts.j.max())} but the packing has {n}")
    t0 = time.perf_counter()
    cond = contact_conductances(packing, contacts, mats, effects=eff - {"wall-conduction", "transient"},
                                modulus_form=s.modulus_form, roughness=roughness, wall_material=wall_material)
    timings = {"conductance": time.perf_counter() - t0}
    X = packing.positions
    lo, hi = packing.box_lo, packing.box_hi
    centre = 0.5 * (lo + hi)
    L = hi - lo
    ci, cj = contacts.i, contacts.j
    br = contacts.branch
    rho = np.array([m.density for m in mats])[packing.material_ids]
    cap = rho * np.array([m.specific_heat for m in mats])[packing.material_ids] * (4.0 / 3.0) * np.pi * packing.radii ** 3
    border = s.bc == "border"
    thickness = None
    if border:
        thickness = float(s.border_thickness) if s.border_thickness is not None else 4.0 * float(packing.radii.mean())
        ilo, ihi = lo + thickness, hi - thickness
        if np.any(ihi <= ilo):
            raise ValueError(f"border_thickness {thickness:g} m leaves no inner region in a box of "
                             f"{L.tolist()} m; use a thinner border (< {0.5 * L.min():g} m)")
        inner = np.all((X >= ilo) & (X <= ihi), axis=1)
        if inner.sum() < 2:
            raise ValueError(f"only {int(inner.sum())} particle(s) lie in the inner region of the border "
                             f"(thickness {thickness:g} m); use a thinner border or a larger RVE")
        volume = float(np.prod(ihi - ilo))
        ii, jj = inner[ci], inner[cj]
        both = ii & jj
        cross = ii ^ jj
        if np.any(both) and not np.allclose(X[cj[both]] - X[ci[both]], br[both], rtol=0, atol=1e-9 * L.max()):
            raise ValueError("inner contacts cross a periodic seam: border_thickness must exceed the longest "
                             "contact on periodic axes")
        kc = np.flatnonzero(cross)
        # orient every cross contact from its inner particle p to its shell particle b
        first_inner = ii[kc]
        p = np.where(first_inner, ci[kc], cj[kc])
        b = np.where(first_inner, cj[kc], ci[kc])
        d = np.where(first_inner[:, None], br[kc], -br[kc])
        s_clip = _shell_crossing(X[p], d, ilo, ihi)
        cross_point = X[p] + s_clip[:, None] * d
        net = HeatNetwork(n, ci[both], cj[both], cond.h[both], inner, p, cond.h[kc])
        _require_3d_span(X[net.solved], thickness)
        nets = {a: net for a in s.axes}
    else:
        volume = packing.volume
        for a in s.axes:
            if packing.periodic[a]:
                raise ValueError(f"bc='walls' needs walls normal to {'xyz'[a]}, but that axis is periodic; "
                                 "use bc='border'")
        nets = {}
        for a in s.axes:
            sel = np.flatnonzero((contacts.wall_id == 2 * a) | (contacts.wall_id == 2 * a + 1))
            nets[a] = (HeatNetwork(n, ci, cj, cond.h, np.ones(n, bool), contacts.wall_particle[sel],
                                   cond.wall_h[sel]), sel)
    timings["assemble"] = time.perf_counter() - t0 - timings["conductance"]
    t_solve = time.perf_counter()
    results: dict[str, DirectionResult] = {}
    floating_any = np.zeros(n, dtype=bool)
    solver_kw = dict(method=s.linear_solver, tol=s.cg_tol)
    batch = {}
    if border and s.solver == "steady":  # one matrix: all directions in one solve
        fixed = np.array([((X[b] - centre) @ (-s.delta_t / L[a] * np.eye(3)[a])) for a in s.axes])
        batch = dict(zip(s.axes, net.solve_steady(fixed, **solver_kw)))
    linear_methods = []
    for a in s.axes:
        g_imp = np.zeros(3)
        g_imp[a] = -s.delta_t / L[a]
        # solve for relative temperatures T - T0 (Eqs. 24-25): keeps the digits of small
        # temperature differences across highly conducting contacts
        linear = (X - centre) @ g_imp
        if border:
            hn = net
            t_fixed = linear[b]
        else:
            hn, sel = nets[a]
            side = contacts.wall_id[sel] - 2 * a
            t_fixed = np.where(side == 0, 0.5 * s.delta_t, -0.5 * s.delta_t)
        if hn.n_unknowns == 0:
            raise ValueError(f"no particle is connected to the boundary along {'xyz'[a]}: the network does not "
                             "conduct (all forces zero?)")
        transient = None
        if s.solver == "steady":
            t_u = batch[a] if a in batch else hn.solve_steady(t_fixed, **solver_kw)
            linear_methods.append(hn.last_method)
        else:
            # "uniform": the whole assembly starts at the cold temperature (the paper's set-up; starting
            # at T0 would make q_in = q_out by symmetry at t = 0 and meet Eq. (21) at once)
            init = linear if s.explicit_initial == "linear" else np.full(n, -0.5 * s.delta_t)
            t_u, transient = hn.solve_explicit(t_fixed, cap, init, zeta=s.zeta, dt_factor=s.dt_factor,
                                               max_steps=s.max_steps)
            snaps = np.array([_fill(hn.scatter(sn), border, inner if border else None, linear) + s.t0
                              for sn in transient.snapshots])
            transient = dataclasses.replace(transient, snapshots=snaps)
        temp = _fill(hn.scatter(t_u), border, inner if border else None, linear)
        floating_any |= hn.floating
        tq = np.where(np.isnan(temp), 0.0, temp)
        q = cond.h * (tq[ci] - tq[cj])
        q[np.isnan(temp[ci]) | np.isnan(temp[cj])] = 0.0
        qw = np.zeros(contacts.n_wall_contacts)
        solved = hn.solved
        if border:
            x0 = X[solved].mean(axis=0)
            q_bp = cond.h[kc] * (tq[b] - tq[p])  # heat from shell into inner particle
            q_bp[~solved[p]] = 0.0
            flux_c = (q[both] @ br[both] + (-q_bp * s_clip) @ d) / volume
            flux_b = -((cross_point - x0).T @ q_bp) / volume
            heat_in, heat_out = float(q_bp[q_bp > 0].sum()), float(-q_bp[q_bp < 0].sum())
        else:
            wp = contacts.wall_particle[sel]
            qw_sel = cond.wall_h[sel] * (tq[wp] - t_fixed)
            qw_sel[~solved[wp]] = 0.0
            qw[sel] = qw_sel
            x0 = X[solved].mean(axis=0)
            flux_c = (q @ br + qw @ contacts.wall_branch) / volume
            flux_b = ((X[contacts.wall_particle] + contacts.wall_branch - x0).T @ qw) / volume
            heat_in, heat_out = float(-qw[qw < 0].sum()), float(qw[qw > 0].sum())
        g = best_fit_gradient(X[solved], temp[solved])
        temp = temp + s.t0
        k_e = -flux_c[a] / g[a] if g[a] != 0 else math.nan
        results["xyz"[a]] = DirectionResult(a, temp, q, qw, flux_c, flux_b, g, g_imp, float(k_e), heat_in, heat_out,
                                            hn.floating.copy(), transient)
    timings["solve"] = time.perf_counter() - t_solve
    solver_name = s.solver if s.solver == "explicit" else f"steady-{'+'.join(sorted(set(linear_methods)))}"
    t_av = time.perf_counter()
    Q = np.array([r.flux_contact for r in results.values()]).T
    G = np.array([r.gradient for r in results.values()]).T
    full = len(results) == 3
    if full and np.all(np.isfinite(G)) and abs(np.linalg.det(G)) > 0:
        K = -Q @ np.linalg.inv(G)
    else:
        K = -Q @ np.linalg.pinv(G) if np.all(np.isfinite(G)) else np.full((3, 3), np.nan)
    sym = 0.5 * (K + K.T)
    if full and np.all(np.isfinite(sym)):
        w, v = np.linalg.eigh(sym)
        order = np.argsort(w)[::-1]
        eig, axes = w[order], v[:, order]
        asym = float(np.linalg.norm(K - K.T) / np.linalg.norm(K + K.T))
    else:
        eig, axes, asym = np.full(3, np.nan), np.full((3, 3), np.nan), math.nan
    ok_c = ~(floating_any[ci] | floating_any[cj])
    if border:
        ok_c &= inner[ci] | inner[cj]
        fab = fabric_estimate(cond.h[ok_c], br[ok_c], volume)
    else:
        wsel = np.isin(contacts.wall_id, [2 * a + sd for a in s.axes for sd in (0, 1)])
        wsel &= ~floating_any[contacts.wall_particle]
        fab = fabric_estimate(np.concatenate([cond.h[ok_c], cond.wall_h[wsel]]),
                              np.concatenate([br[ok_c], contacts.wall_branch[wsel]]), volume)
    timings["averages"] = time.perf_counter() - t_av
    timings["total"] = time.perf_counter() - t_start
    n_inner = int((inner & ~floating_any).sum()) if border else int((~floating_any).sum())
    return EtcResult(tensor=K, symmetric=sym, eigenvalues=eig, axes=axes, asymmetry=asym,
                     k_e=MappingProxyType({k: r.k_e for k, r in results.items()}), fabric=fab,
                     directions=MappingProxyType(results), volume=volume, n_particles=n,
                     n_contacts=contacts.n_contacts, n_wall_contacts=contacts.n_wall_contacts,
                     n_floating=int(floating_any.sum()), n_inner=n_inner, bc=s.bc, solver=solver_name,
                     modulus_form=s.modulus_form, border_thickness=thickness, effects=tuple(sorted(eff)),
                     timings=MappingProxyType(timings), conductances=cond)


def _require_3d_span(x: np.ndarray, thickness: float) -> None:
    """The best-fit gradient needs inner particles that span three dimensions.

    Three inner particles (or any coplanar set) leave sum x (x) x singular, and the fitted gradient
    along the missing axis, hence K, is rounding noise (seen: eigenvalues of 1e16 W/(m K)).
    """
    xc = x - x.mean(axis=0) if x.shape[0] else x
    w = np.linalg.eigvalsh(xc.T @ xc) if x.shape[0] >= 4 else np.zeros(3)
    if w[-1] <= 0 or w[0] < 1e-8 * w[-1]:
        raise ValueError(f"the border region (thickness {thickness:g} m) leaves {x.shape[0]} connected inner "
                         "particle(s) that do not span three dimensions, so the temperature gradient is "
                         "undefined; use a larger RVE or a thinner border_thickness")


def _fill(temp, border, inner, linear):
    """Put the imposed values on the border shell (fixed particles)."""
    if border:
        temp = temp.copy()
        temp[~inner] = linear[~inner]
    return temp
