"""Thermal boundary modes of an RVE: one class each behind one interface, in ``BOUNDARY_MODES``.

``compute_etc`` does: heat paths -> ``ThermalNetwork`` -> ``mode = BOUNDARY_MODES[bc](packing,
network, settings)`` (the set-up) -> per gradient direction ``mode.system`` / ``mode.load`` / solve /
``mode.temperatures`` / ``mode.flows`` / ``mode.gradient`` -> tensor, ``mode.fabric_edges``,
``mode.n_inner``. It has no branch on the mode; a new mode is one class plus one registry line.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .assembly import ThermalNetwork
from .averages import best_fit_gradient
from .solver import HeatNetwork

__all__ = ["BOUNDARY_MODES", "BoundaryMode", "Border", "Flows", "Load", "Periodic", "Walls"]


@dataclass(frozen=True)
class Load:
    """What drives one direction's solve.

    Attributes:
        temperature ((B,) ndarray): fixed temperatures of the couplings of ``mode.system(axis)``,
            relative to T0 (K).
        source ((N,) ndarray | None): heat injected into each particle (W), e.g. a periodic
            mode's ``h G.shift`` terms; None for none.
    """

    temperature: np.ndarray
    source: np.ndarray | None = None


@dataclass(frozen=True)
class Flows:
    """Heat flows and flux averages of one solved direction.

    Attributes:
        edge ((P,) ndarray): heat along each ``ThermalNetwork`` edge from its i to its j (W).
        wall ((B,) ndarray): heat from the particle into the wall per network wall coupling (W).
        flux_contact ((3,) ndarray): contact form (1/V) sum_e q_e l_e (+ wall terms) (W/m^2).
        flux_boundary ((3,) ndarray): the mode's boundary form (W/m^2); equal at steady state.
        heat_in, heat_out: heat entering from the hot side / leaving to the cold side (W).
    """

    edge: np.ndarray
    wall: np.ndarray
    flux_contact: np.ndarray
    flux_boundary: np.ndarray
    heat_in: float
    heat_out: float


class BoundaryMode:
    """How an RVE is loaded thermally and averaged. Subclass, then register in ``BOUNDARY_MODES``.

    The constructor is the set-up: it decides which particles are fixed and which boundary
    couplings exist per gradient direction, builds the ``HeatNetwork`` systems and the averaging
    volume, and raises ValueError for an RVE the mode cannot handle. Temperatures are relative to
    T0 throughout; ``gradient`` is the imposed -delta_t / L_a e_a and ``linear`` the field
    ``(X - box centre) . gradient`` (both given by ``compute_etc``).

    Attributes:
        implied_effects: effects the mode switches on (walls: ``wall-conduction``).
        explicit_solver: whether ``solver="explicit"`` (stopped by Eq. (21)) works with the mode.
        volume: averaging volume V (m^3).
        border_thickness: shell thickness (m) if the mode has one, else None (reported).

    Methods to provide: ``system``, ``load``, ``flows``, ``fabric_edges``, ``n_inner``;
    ``temperatures``, ``initial_guess``, ``edge_flow`` and ``gradient`` have defaults. ``compute_etc`` solves the axes
    whose ``system`` is the same object in one batched steady solve.

    ``Periodic`` (below) is the mode for a periodic cell: one pin per connected component, one
    system shared by all axes, the edges' ``G.l`` terms as ``Load.source``, ``edge_flow`` shifted by
    ``G.shift``, and ``explicit_solver = False`` (the Eq. (21) stop of ``HeatNetwork.solve_explicit``
    balances coupling flows and sources, which a balanced periodic source meets at once).
    """

    implied_effects: ClassVar[frozenset[str]] = frozenset()
    explicit_solver: ClassVar[bool] = True
    border_thickness: float | None = None
    volume: float

    def __init__(self, packing, network: ThermalNetwork, settings) -> None:
        self.packing = packing
        self.network = network
        self.settings = settings

    def system(self, axis: int) -> HeatNetwork:  # pragma: no cover - interface
        """The linear system (free particles, couplings) for gradient direction ``axis``."""
        raise NotImplementedError

    def load(self, axis: int, gradient: np.ndarray, linear: np.ndarray) -> Load:  # pragma: no cover
        """Coupling temperatures (and sources) of ``system(axis)`` for the imposed gradient."""
        raise NotImplementedError

    def flows(self, axis: int, temp: np.ndarray, gradient: np.ndarray, load: Load) -> Flows:  # pragma: no cover
        """Flows and both flux forms from the (N,) relative temperatures of ``temperatures``."""
        raise NotImplementedError

    def fabric_edges(self, floating: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
        """(h, branch) of the edges and couplings that enter the fabric estimate."""
        raise NotImplementedError

    def n_inner(self, floating: np.ndarray) -> int:  # pragma: no cover - interface
        """Number of particles in the averaging region (floating ones excluded)."""
        raise NotImplementedError

    def temperatures(self, axis: int, values: np.ndarray, linear: np.ndarray) -> np.ndarray:
        """(N,) relative temperatures from the solved values: NaN on floating particles."""
        return self.system(axis).scatter(values)

    def initial_guess(self, axis: int, linear: np.ndarray) -> np.ndarray | None:
        """Warm start of the iterative steady solvers (the unknowns of ``system(axis)``), or None for zero:
        the imposed linear field, which the steady field follows on average."""
        return linear[self.system(axis).solved]

    def edge_flow(self, temp: np.ndarray, gradient: np.ndarray) -> np.ndarray:
        """Heat along every network edge, h (T_i - T_j) (W); 0 where an end is floating (NaN)."""
        net = self.network
        nan = np.isnan(temp)
        tq = np.where(nan, 0.0, temp)
        q = net.h * (tq[net.i] - tq[net.j])
        q[nan[net.i] | nan[net.j]] = 0.0
        return q

    def gradient(self, axis: int, temp: np.ndarray) -> np.ndarray:
        """Best-fit temperature gradient over the solved particles (K/m)."""
        solved = self.system(axis).solved
        return best_fit_gradient(self.packing.positions[solved], temp[solved])


class Walls(BoundaryMode):
    """The paper's set-up: the two walls normal to the gradient at T0 +- delta_t/2 (lower wall
    hot), the other walls adiabatic; every non-floating particle is averaged over the box volume."""

    implied_effects = frozenset({"wall-conduction"})

    def __init__(self, packing, network, settings):
        super().__init__(packing, network, settings)
        for a in settings.axes:
            if packing.periodic[a]:
                raise ValueError(f"bc='walls' needs walls normal to {'xyz'[a]}, but that axis is periodic; "
                                 "use bc='periodic' (every gradient axis periodic) or bc='border'")
        self.volume = packing.volume
        n, net = packing.n, network
        self._sel, self._systems = {}, {}
        for a in settings.axes:
            sel = np.flatnonzero((net.wall_id == 2 * a) | (net.wall_id == 2 * a + 1))
            self._sel[a] = sel
            self._systems[a] = HeatNetwork(n, net.i, net.j, net.h, np.ones(n, bool), net.wall_particle[sel],
                                           net.wall_h[sel])

    def system(self, axis):
        return self._systems[axis]

    def load(self, axis, gradient, linear):
        side = self.network.wall_id[self._sel[axis]] - 2 * axis
        half = 0.5 * self.settings.delta_t
        return Load(np.where(side == 0, half, -half))

    def flows(self, axis, temp, gradient, load):
        net, X = self.network, self.packing.positions
        sel = self._sel[axis]
        solved = self.system(axis).solved
        q = self.edge_flow(temp, gradient)
        tq = np.where(np.isnan(temp), 0.0, temp)
        wp = net.wall_particle[sel]
        qw_sel = net.wall_h[sel] * (tq[wp] - load.temperature)
        qw_sel[~solved[wp]] = 0.0
        qw = np.zeros(net.wall_h.shape[0])
        qw[sel] = qw_sel
        x0 = X[solved].mean(axis=0)
        flux_c = (q @ net.branch + qw @ net.wall_branch) / self.volume
        flux_b = ((X[net.wall_particle] + net.wall_branch - x0).T @ qw) / self.volume
        return Flows(q, qw, flux_c, flux_b, float(-qw[qw < 0].sum()), float(qw[qw > 0].sum()))

    def fabric_edges(self, floating):
        net = self.network
        ok = ~(floating[net.i] | floating[net.j])
        walls = [2 * a + side for a in self.settings.axes for side in (0, 1)]
        wsel = np.isin(net.wall_id, walls) & ~floating[net.wall_particle]
        return (np.concatenate([net.h[ok], net.wall_h[wsel]]),
                np.concatenate([net.branch[ok], net.wall_branch[wsel]]))

    def n_inner(self, floating):
        return int((~floating).sum())


class Border(BoundaryMode):
    """Border regions (Wen, Durlofsky & Edwards 2003): the linear field on the particles of an outer
    shell of ``border_thickness`` (default two mean diameters), averages over the inner box; edges
    from an inner particle to the shell are clipped where they leave the inner box. One system for
    every direction."""

    def __init__(self, packing, network, settings):
        super().__init__(packing, network, settings)
        X, net = packing.positions, network
        lo, hi = packing.box_lo, packing.box_hi
        L = hi - lo
        t = float(settings.border_thickness) if settings.border_thickness is not None \
            else 4.0 * float(packing.radii.mean())
        self.border_thickness = t
        ilo, ihi = lo + t, hi - t
        if np.any(ihi <= ilo):
            raise ValueError(f"border_thickness {t:g} m leaves no inner region in a box of "
                             f"{L.tolist()} m; use a thinner border (< {0.5 * L.min():g} m)")
        inner = np.all((X >= ilo) & (X <= ihi), axis=1)
        if inner.sum() < 2:
            raise ValueError(f"only {int(inner.sum())} particle(s) lie in the inner region of the border "
                             f"(thickness {t:g} m); use a thinner border or a larger RVE")
        self.inner = inner
        self.volume = float(np.prod(ihi - ilo))
        ci, cj, br = net.i, net.j, net.branch
        ii, jj = inner[ci], inner[cj]
        both = ii & jj
        if np.any(both) and not np.allclose(X[cj[both]] - X[ci[both]], br[both], rtol=0, atol=1e-9 * L.max()):
            raise ValueError("inner contacts cross a periodic seam: border_thickness must exceed the longest "
                             "contact on periodic axes")
        kc = np.flatnonzero(ii ^ jj)
        # orient every cross edge from its inner particle p to its shell particle b
        first_inner = ii[kc]
        self._both, self._kc = both, kc
        self._p = np.where(first_inner, ci[kc], cj[kc])
        self._b = np.where(first_inner, cj[kc], ci[kc])
        self._d = np.where(first_inner[:, None], br[kc], -br[kc])
        self._s = _shell_crossing(X[self._p], self._d, ilo, ihi)
        self._cross_point = X[self._p] + self._s[:, None] * self._d
        self._system = HeatNetwork(packing.n, ci[both], cj[both], net.h[both], inner, self._p, net.h[kc])
        _require_3d_span(X[self._system.solved], t)

    def system(self, axis):
        return self._system

    def load(self, axis, gradient, linear):
        return Load(linear[self._b])

    def temperatures(self, axis, values, linear):
        temp = self._system.scatter(values)
        temp[~self.inner] = linear[~self.inner]
        return temp

    def flows(self, axis, temp, gradient, load):
        net, X = self.network, self.packing.positions
        solved = self._system.solved
        p, b, kc, both = self._p, self._b, self._kc, self._both
        q = self.edge_flow(temp, gradient)
        tq = np.where(np.isnan(temp), 0.0, temp)
        q_bp = net.h[kc] * (tq[b] - tq[p])  # heat from the shell into the inner particle
        q_bp[~solved[p]] = 0.0
        x0 = X[solved].mean(axis=0)
        flux_c = (q[both] @ net.branch[both] + (-q_bp * self._s) @ self._d) / self.volume
        flux_b = -((self._cross_point - x0).T @ q_bp) / self.volume
        return Flows(q, np.zeros(net.wall_h.shape[0]), flux_c, flux_b, float(q_bp[q_bp > 0].sum()),
                     float(-q_bp[q_bp < 0].sum()))

    def fabric_edges(self, floating):
        net, inner = self.network, self.inner
        ok = ~(floating[net.i] | floating[net.j]) & (inner[net.i] | inner[net.j])
        return net.h[ok], net.branch[ok]

    def n_inner(self, floating):
        return int((self.inner & ~floating).sum())


class Periodic(BoundaryMode):
    """Temperature periodic up to the imposed mean gradient G (homogenisation of a periodic cell).

    T_i = T0 + G.(X_i - box centre) + u_i with u periodic. An edge i -> j whose branch crosses the
    cell boundary reaches the image of j at X_j + shift, whose temperature is T_j + G.shift, so its
    heat is q_e = h_e (T_i - T_j - G.shift_e) = h_e (u_i - u_j - G.l_e) with l_e the branch. The
    unknowns are the fluctuations u (exactly 0 on a Bravais lattice); their Laplacian is singular up
    to one constant per connected component, which pins one particle per component at u = 0 (its
    edges become couplings at u = 0); every edge adds the source +h G.l_e at i and -h G.l_e at j.
    One system (one LU or one CG preconditioner) serves every direction (a batched solve). The mean gradient of a
    periodic-up-to-G field is G exactly, so ``gradient`` returns G; K = -<q> G^-1 with the contact
    form <q> = (1/V) sum_e q_e l_e over the cell (V = cell volume) and, as boundary form, the heat
    crossing the cell faces (1/V) sum_e q_e shift_e. All particles count (no border shell);
    particles without a conducting edge are floating. Walls on an axis that is not a gradient axis
    are adiabatic. The explicit solver is refused: its Eq. (21) stop balances heat through boundary
    couplings, which a periodic cell has none of.
    """

    explicit_solver = False

    def __init__(self, packing, network, settings):
        super().__init__(packing, network, settings)
        per = np.asarray(packing.periodic, dtype=bool)
        bad = [("xyz"[a]) for a in settings.axes if not per[a]]
        if bad:
            raise ValueError(f"bc='periodic' needs every gradient axis periodic, but {', '.join(bad)} has walls; "
                             "make the packing periodic there (--periodic xyz) or use bc='walls' or 'border'")
        L = np.asarray(network.lengths, dtype=float)
        pa = np.flatnonzero(per)
        if packing.n and np.any(2.0 * packing.radii.max() >= L[pa] * (1.0 - 1e-9)):
            raise ValueError("bc='periodic': the cell is not longer than a particle diameter along a periodic axis, "
                             "so particles touch their own images; use a larger cell")
        i, j, h, br = network.i, network.j, network.h, network.branch
        if i.size and np.any(2.0 * np.abs(br[:, pa]) >= L[pa] * (1.0 - 1e-9)):
            raise ValueError("bc='periodic': an edge spans half the cell or more along a periodic axis, so the pair "
                             "also meets through another image (e.g. a simple cubic lattice of 2 cells); use at least "
                             "3 lattice cells (or a longer cell) along each periodic axis")
        self.volume = float(np.prod(L))
        n = packing.n
        on = h > 0
        adj = sp.coo_matrix((np.ones(int(on.sum())), (i[on], j[on])), shape=(n, n)).tocsr()
        ncomp, label = connected_components(adj, directed=False)
        deg = np.bincount(i[on], minlength=n) + np.bincount(j[on], minlength=n)
        connected = deg > 0  # particles without a conducting edge stay free and end up floating
        # one pin per connected component with an edge: its lowest-index particle
        _, first = np.unique(label[connected], return_index=True)
        pins = np.flatnonzero(connected)[first]
        pin = np.zeros(n, dtype=bool)
        pin[pins] = True
        self.pins = pins
        free = ~pin
        # edges to a pin are couplings of the other end at u = 0 (a self-edge on a pin carries no unknown)
        ci = on & pin[j] & ~pin[i]
        cj = on & pin[i] & ~pin[j]
        self._coupling_edge = np.concatenate([np.flatnonzero(ci), np.flatnonzero(cj)])
        cpart = np.concatenate([i[ci], j[cj]])
        self._system = HeatNetwork(n, i, j, h, free, cpart, h[self._coupling_edge])
        self._branch = br
        self._shift = network.shift

    def system(self, axis):
        return self._system

    def load(self, axis, gradient, linear):
        net = self.network
        hg = net.h * (self._branch @ gradient)
        n = self.packing.n
        src = np.bincount(net.i, hg, minlength=n) - np.bincount(net.j, hg, minlength=n)
        return Load(np.zeros(self._coupling_edge.shape[0]), src)

    def initial_guess(self, axis, linear):
        return None  # the unknowns are the fluctuations u, 0 on average

    def temperatures(self, axis, values, linear):
        u = self._system.scatter(values)
        u[self.pins] = 0.0
        return u + linear

    def edge_flow(self, temp, gradient):
        net = self.network
        nan = np.isnan(temp)
        tq = np.where(nan, 0.0, temp)
        q = net.h * (tq[net.i] - tq[net.j] - self._shift @ gradient)
        q[nan[net.i] | nan[net.j]] = 0.0
        return q

    def gradient(self, axis, temp):
        g = np.zeros(3)
        g[axis] = -self.settings.delta_t / float(self.network.lengths[axis])
        return g

    def flows(self, axis, temp, gradient, load):
        net = self.network
        q = self.edge_flow(temp, gradient)
        flux_c = (q @ net.branch) / self.volume
        flux_b = (q @ self._shift) / self.volume
        through = float(q @ net.image[:, axis])  # heat crossing the upper face normal to the gradient axis
        return Flows(q, np.zeros(net.wall_h.shape[0]), flux_c, flux_b, through, through)

    def fabric_edges(self, floating):
        net = self.network
        ok = ~(floating[net.i] | floating[net.j])
        return net.h[ok], net.branch[ok]

    def n_inner(self, floating):
        return int((~floating).sum())


#: ``ThermalSettings.bc`` -> boundary mode class (a new mode: one class above plus one line here)
BOUNDARY_MODES: dict[str, type[BoundaryMode]] = {
    "walls": Walls,
    "border": Border,
    "periodic": Periodic,
}


def _shell_crossing(x_in, d, lo, hi) -> np.ndarray:
    """Fraction s in [0, 1] along x_in + s d where each segment leaves the box [lo, hi]."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t_hi = np.where(d > 0, (hi - x_in) / d, np.inf)
        t_lo = np.where(d < 0, (lo - x_in) / d, np.inf)
    s = np.minimum(t_hi, t_lo).min(axis=1)
    return np.clip(s, 0.0, 1.0)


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
