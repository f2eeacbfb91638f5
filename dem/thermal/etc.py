"""RVE averages and the effective thermal conductivity tensor (paper section 3).

Average heat flux in two discrete forms that agree exactly at steady state, the
best-fit average temperature gradient (the paper's missing section 3.2), Fourier's
law ``<q> = -K g`` per imposed gradient, and the full tensor from three gradients.
``compute_etc`` is mode- and path-agnostic: heat paths (``dem.thermal.paths``) -> network
(``dem.thermal.assembly``) -> boundary mode (``dem.thermal.boundary``) -> per-direction solves ->
averages. See docs/thermal.md for which volume and which edges enter.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from ..effects import validate_effects
from .assembly import assemble_network
from .averages import best_fit_gradient, fabric_estimate
from .boundary import BOUNDARY_MODES
from .conductance import ContactConductances, as_materials
from .paths import HEAT_PATHS, PathContext
from .settings import ThermalSettings
from .solver import SolveInfo, TransientRecord, solve_steady_systems

__all__ = ["DirectionResult", "EtcResult", "compute_etc", "best_fit_gradient", "fabric_estimate"]


@dataclass(frozen=True)
class DirectionResult:
    """The steady (or converged transient) solution for one imposed gradient direction.

    Attributes:
        axis: 0, 1 or 2.
        temperatures ((N,) ndarray): particle temperatures (K); NaN for floating particles.
        contact_heat_flow ((M,) ndarray): heat flowing along each contact from its first
            particle i to its second j through the solid contact path, h (T_i - T_j) (W); 0 if an
            end is floating. Other heat paths on the same pair (and non-contact edges) are not in
            it, but they are in the flux averages.
        wall_heat_flow ((W,) ndarray): heat flowing from the particle into the wall through the
            solid contact path (W); 0 for adiabatic walls and in border mode.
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
        fabric ((3, 3) ndarray): affine estimate (1/V) sum h l (x) l (W/m/K) over the network edges
            (all heat paths) and couplings the boundary mode selects.
        directions (Mapping[str, DirectionResult]): per-direction solutions.
        volume: averaging volume V (m^3).
        n_particles, n_contacts, n_wall_contacts: sizes of the network.
        n_floating: particles excluded as floating in at least one direction.
        n_inner: particles in the averaging region (all solved ones for walls and periodic, the inner box for
            border).
        bc, solver, modulus_form, border_thickness, effects: how it was computed (``solver`` is
            ``"explicit"``, ``"steady-direct"``, ``"steady-cg"`` or ``"steady-amg"``: the linear solver
            that solved, which ``linear_solve`` details).
        timings (Mapping[str, float]): wall-clock seconds per stage: ``contacts``, ``conductances``,
            ``assembly``, ``preconditioner``, ``solves``, ``averages`` and ``total``.
        conductances: the per-contact conductances of the solid contact path.
        linear_solve (SolveInfo | None): the steady linear solve: method requested and used, iterations per
            direction, preconditioner and solve seconds, and a note when the method differs from the request
            (e.g. ``"amg"`` without petsc4py); None for the explicit solver.
        iterations (Mapping[str, int]): iterations of the steady solver per direction (0 for LU).
        path_settings (Mapping[str, Any]): the settings each enabled heat path with settings used
            (``GasSettings``, ``RadiationSettings``; the defaults where none were given); empty when
            those paths are off. ``summary()`` reports them under ``"gas"`` and ``"radiation"``.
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
    linear_solve: SolveInfo | None = None
    iterations: Mapping[str, int] = field(default_factory=lambda: MappingProxyType({}))
    path_settings: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}), repr=False)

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
            "timings": dict(self.timings), "iterations": dict(self.iterations),
            "linear_solve": None if self.linear_solve is None else {
                "requested": self.linear_solve.requested, "method": self.linear_solve.method,
                "note": self.linear_solve.note},
            "heat_in": {k: _f(v) for k, v in self.heat_in.items()},
            "heat_out": {k: _f(v) for k, v in self.heat_out.items()}, "directions": {},
        }
        gas = self.path_settings.get("gas-conduction")
        if gas is not None:  # the gas state the lens conductances used (SI: W/(m K), Pa, K, m)
            d["gas"] = {"species": gas.species, "k_f": _f(gas.k_f), "pressure": _f(gas.pressure),
                        "temperature": _f(gas.temperature),
                        "accommodation": None if gas.alpha is None else _f(gas.alpha),
                        "jump_length": _f(gas.jump_length), "cutoff": _f(gas.cutoff)}
        rad = self.path_settings.get("radiation")
        if rad is not None:  # W/(m^2 K) for the linearised exchange coefficient
            d["radiation"] = {"emissivity": _f(rad.emissivity), "temperature": _f(rad.temperature),
                              "exchange": _f(rad.exchange), "cutoff": _f(rad.cutoff)}
        for name, r in self.directions.items():
            dd = {"k_e": _f(r.k_e), "flux_contact": lst(r.flux_contact), "flux_boundary": lst(r.flux_boundary),
                  "gradient": lst(r.gradient), "imposed_gradient": lst(r.imposed_gradient),
                  "heat_in": _f(r.heat_in), "heat_out": _f(r.heat_out), "n_floating": int(r.floating.sum())}
            if r.transient is not None:
                tr = r.transient
                dd.update(steps=tr.steps, dt=tr.dt, converged=tr.converged, simulated_time=tr.steps * tr.dt)
            d["directions"][name] = dd
        return d


def _path_settings(given: Mapping[str, Any] | None, effects) -> Mapping[str, Any]:
    """Validated ``path_settings``: keys are enabled heat paths with a ``settings_class``; mappings are built."""
    out = {}
    for name, obj in (given or {}).items():
        path = HEAT_PATHS.get(name)
        if path is None or path.settings_class is None:
            takes = sorted(k for k, p in HEAT_PATHS.items() if p.settings_class is not None)
            raise ValueError(f"path_settings: {name!r} is not a heat path with settings; those are {', '.join(takes)}")
        if name not in effects:
            raise ValueError(f"path_settings: heat path {name!r} is off; add it to effects or drop its settings")
        cls = path.settings_class
        if isinstance(obj, Mapping):
            obj = cls.from_mapping(obj)
        elif not isinstance(obj, cls):
            raise ValueError(f"path_settings[{name!r}] must be a {cls.__name__} or a mapping, got {type(obj).__name__}")
        out[name] = obj
    return MappingProxyType(out)


def _f(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def compute_etc(packing, contacts, materials=None, settings: ThermalSettings | None = None, *,
                effects=frozenset({"contact-conduction"}), roughness=None, wall_material=None,
                path_settings: Mapping[str, Any] | None = None, progress=None) -> EtcResult:
    """The ETC tensor of a packing with a known contact network.

    Args:
        packing: ``dem.Packing``.
        contacts: ``dem.ContactNetwork`` with normal forces.
        materials: a ``Material`` or a sequence indexed by ``packing.material_ids`` (default zhang2011).
        settings: ``ThermalSettings`` (default: walls, x, steady).
        effects: enabled effects; ``contact-conduction`` is required, ``rough-contact`` adds Eqs. (16)-(19),
            every effect in ``dem.thermal.paths.HEAT_PATHS`` adds its heat path. The boundary mode adds
            its implied effects (``bc="walls"``: ``wall-conduction`` on the two walls normal to each gradient).
        roughness: optional per-contact ``ContactRoughness`` overriding the materials' roughness.
        wall_material: material of the walls (default: the particle's own).
        path_settings: effect name -> settings of that heat path (an instance of its
            ``HEAT_PATHS[name].settings_class``, e.g. ``{"gas-conduction": GasSettings(pressure=1e3)}``, or a
            mapping for its ``from_mapping``); an enabled path without an entry uses its defaults.
        progress: optional ``progress(direction, steps, info)`` of the explicit solver (see
            ``HeatNetwork.solve_explicit``); the steady solver does not call it.

    Returns:
        EtcResult.

    Raises:
        ValueError: inconsistent inputs (no walls on a gradient axis with ``bc="walls"``, an empty
            inner region, no conducting path, ...).
    """
    t_start = time.perf_counter()
    s = settings or ThermalSettings()
    mode_cls = BOUNDARY_MODES[s.bc]
    eff = set(validate_effects(effects)) | mode_cls.implied_effects
    if s.solver == "explicit":
        eff.add("transient")
    mats = as_materials(materials)
    n = packing.n
    if contacts.n_contacts and int(max(contacts.j.max(), contacts.i.max())) >= n:
        raise ValueError(f"contact network refers to particle {int(contacts.j.max())} but the packing has {n}")
    ctx = PathContext(packing, contacts, mats, frozenset(eff), s, roughness=roughness, wall_material=wall_material,
                      path_settings=_path_settings(path_settings, eff))
    t0 = time.perf_counter()
    # stages (wall-clock s): contacts (checking the given contact network and the heat paths' context; the
    # network itself comes from dem.compress), conductances (every heat path + their merge), assembly (the
    # boundary mode's systems and loads), preconditioner (LU / AMG set-up), solves, averages (flows, gradients,
    # tensor, fabric)
    timings = {"contacts": t0 - t_start}
    net = assemble_network(ctx)
    cond = net.paths["contact-conduction"].detail
    t1 = time.perf_counter()
    timings["conductances"] = t1 - t0
    mode = mode_cls(packing, net, s)
    X = packing.positions
    L = packing.box_hi - packing.box_lo
    centre = 0.5 * (packing.box_lo + packing.box_hi)
    rho = np.array([m.density for m in mats])[packing.material_ids]
    cap = rho * np.array([m.specific_heat for m in mats])[packing.material_ids] * (4.0 / 3.0) * np.pi * packing.radii ** 3
    grads, linears, systems, loads = {}, {}, {}, {}
    for a in s.axes:
        g_imp = np.zeros(3)
        g_imp[a] = -s.delta_t / L[a]
        grads[a] = g_imp
        # solve for relative temperatures T - T0 (Eqs. 24-25): keeps the digits of small
        # temperature differences across highly conducting contacts
        linears[a] = (X - centre) @ g_imp
        systems[a] = mode.system(a)
        loads[a] = mode.load(a, g_imp, linears[a])
        if systems[a].n_unknowns == 0:
            raise ValueError(f"no particle is connected to the boundary along {'xyz'[a]}: the network does not "
                             "conduct (all forces zero?)")
    solved_values, transients = {}, {}
    info = None
    if s.solver == "steady":
        rhs = [systems[a].rhs(loads[a].temperature, loads[a].source) for a in s.axes]
        guesses = [mode.initial_guess(a, linears[a]) for a in s.axes]
        t2 = time.perf_counter()
        timings["assembly"] = t2 - t1
        # one call for every direction: axes sharing a system are solved together (one LU / one batched CG /
        # one AMG hierarchy); walls systems share one AMG hierarchy (solve_steady_systems)
        xs, info = solve_steady_systems([systems[a] for a in s.axes], rhs, guesses, method=s.linear_solver,
                                        tol=s.cg_tol)
        solved_values.update(zip(s.axes, xs))
        timings["preconditioner"] = info.preconditioner_seconds
        timings["solves"] = time.perf_counter() - t2 - info.preconditioner_seconds
    else:
        t2 = time.perf_counter()
        timings["assembly"] = t2 - t1
        timings["preconditioner"] = 0.0
        for a in s.axes:
            # "uniform": the whole assembly starts at the cold temperature (the paper's set-up; starting
            # at T0 would make q_in = q_out by symmetry at t = 0 and meet Eq. (21) at once)
            init = linears[a] if s.explicit_initial == "linear" else np.full(n, -0.5 * s.delta_t)
            t_u, tr = systems[a].solve_explicit(loads[a].temperature, cap, init, zeta=s.zeta, dt_factor=s.dt_factor,
                                                max_steps=s.max_steps, source=loads[a].source,
                                                progress=None if progress is None else
                                                (lambda st, info, _d="xyz"[a]: progress(_d, st, info)))
            snaps = np.array([mode.temperatures(a, sn, linears[a]) + s.t0 for sn in tr.snapshots])
            solved_values[a] = t_u
            transients[a] = dataclasses.replace(tr, snapshots=snaps)
        timings["solves"] = time.perf_counter() - t2
    t_av = time.perf_counter()
    results: dict[str, DirectionResult] = {}
    floating_any = np.zeros(n, dtype=bool)
    for a in s.axes:
        hn = systems[a]
        temp = mode.temperatures(a, solved_values[a], linears[a])
        floating_any |= hn.floating
        fl = mode.flows(a, temp, grads[a], loads[a])
        q, qw = net.path_flows("contact-conduction", fl.edge, fl.wall)
        g = mode.gradient(a, temp)
        k_e = -fl.flux_contact[a] / g[a] if g[a] != 0 else math.nan
        results["xyz"[a]] = DirectionResult(a, temp + s.t0, q, qw, fl.flux_contact, fl.flux_boundary, g, grads[a],
                                            float(k_e), fl.heat_in, fl.heat_out, hn.floating.copy(),
                                            transients.get(a))
    solver_name = s.solver if s.solver == "explicit" else f"steady-{info.method}"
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
        eig, axes_ = w[order], v[:, order]
        asym = float(np.linalg.norm(K - K.T) / np.linalg.norm(K + K.T))
    else:
        eig, axes_, asym = np.full(3, np.nan), np.full((3, 3), np.nan), math.nan
    fab = fabric_estimate(*mode.fabric_edges(floating_any), mode.volume)
    timings["averages"] = time.perf_counter() - t_av
    timings["total"] = time.perf_counter() - t_start
    return EtcResult(tensor=K, symmetric=sym, eigenvalues=eig, axes=axes_, asymmetry=asym,
                     k_e=MappingProxyType({k: r.k_e for k, r in results.items()}), fabric=fab,
                     directions=MappingProxyType(results), volume=mode.volume, n_particles=n,
                     n_contacts=contacts.n_contacts, n_wall_contacts=contacts.n_wall_contacts,
                     n_floating=int(floating_any.sum()), n_inner=mode.n_inner(floating_any), bc=s.bc,
                     solver=solver_name, modulus_form=s.modulus_form, border_thickness=mode.border_thickness,
                     effects=tuple(sorted(eff)), timings=MappingProxyType(timings), conductances=cond,
                     linear_solve=info, iterations=MappingProxyType(
                         {} if info is None else {"xyz"[a]: it for a, it in zip(s.axes, info.iterations)}),
                     path_settings=MappingProxyType({name: ctx.settings_for(name, HEAT_PATHS[name].settings_class)
                                                     for name in sorted(eff) if name in HEAT_PATHS
                                                     and HEAT_PATHS[name].settings_class is not None}))
