"""Deposited RVEs: spheres poured and settled under gravity in a cell periodic in x and y (SI units, issue 13).

An isotropically compressed periodic RVE has no body force: at the stresses of the top few diameters of a poured
bed (~300 Pa) 13-17 % of its spheres carry no contact and its coordination is 4.6-4.8, while every sphere of the
bed carries its own weight and the bed's windows have 5.0-5.2 (docs/scenes.md, "The surface bias"). A deposited
RVE is made the way the bed was: ``dem.column.settle_column`` with ``periodic_sides=True`` (a floor, no side
walls), then optionally a servo lid at a surcharge. Its state and ETC are measured on an interior *slab*: the
full periodic cross-section, ``slab`` mean diameters thick, its top ``gap`` mean diameters below the free surface
(or the lid), its bottom at least ``gap`` above the floor.

- :func:`slab_state`: the slab's Love-Weber stress with the branch segments cut by its faces (the weighting of
  the in-situ flux, as ``granetc compare`` measures its windows), porosity from the exact sphere-slab volumes,
  coordination (contacts with F > 0 per sphere with its centre in the slab) and the spheres without one.
- :func:`weight_stress`: the force balance of a periodic-sides cell: the slab's mean sigma_zz is the lid stress
  plus the weight of the spheres whose centres lie above each height, averaged over the slab, per area (exact
  with the full contact forces: no side wall carries anything).
- :func:`slab_etc`: the in-situ estimator (``dem.profiles.in_situ_windows``) on the cell tiled 3 x 3 in x-y
  (:func:`tile_xy`), the window the central tile's slab: the affine border lies one period away, so the window is
  the whole cross-section and conducts with its periodic neighbours around it.
- :func:`deposit_ladder`: settle once, then every rung a target mean stress of the slab: the lid stress that gives
  it (from the previous rung's measured sigma_mean / sigma_v and the weight above), loaded and settled; the rung's
  measured state and K go to ``on_rung``.
"""
from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from ._mapping import reject_unknown_keys
from .column import ColumnSpec, _fill, _with_box, free_surface_height, run_stage
from .compress import CompressionSettings
from .materials import Material
from .network import ContactNetwork
from .packing import Packing

__all__ = ["DepositSpec", "SlabState", "DepositRung", "slab_bounds", "slab_state", "weight_stress", "tile_xy",
           "slab_etc", "settle_deposit", "deposit_ladder", "GAP_DIAMETERS"]

logger = logging.getLogger(__name__)

#: distance of the slab from the surface (or lid) and from the floor, in mean diameters (-)
GAP_DIAMETERS = 2.0
#: at most this many lid corrections per rung when the slab's mean stress misses its target (the slab's
#: response to the lid is hysteretic: an overshoot is unloaded along a stiffer path, so two were not always enough)
MAX_LID_CORRECTIONS = 4
#: relative miss of the slab's mean stress that triggers a lid correction (-)
LID_TOLERANCE = 0.05


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class DepositSpec:
    """A deposited RVE (SI units; lengths of the cell in mean diameters).

    Attributes:
        n: spheres.
        diameter: mean diameter (m).
        diameter_std: standard deviation of the diameters as a fraction of the mean (-).
        width: side of the square periodic cross-section (mean diameters).
        slab: thickness of the measured slab (mean diameters).
        floor_friction: sphere-floor and sphere-lid Coulomb friction (-).
        seed: seed of the fill.
    """

    n: int = 300
    diameter: float = 6e-3
    diameter_std: float = 0.25
    width: float = 6.0
    slab: float = 3.0
    floor_friction: float = 0.3
    seed: int = 1

    def __post_init__(self) -> None:
        for name in ("width", "slab"):
            v = getattr(self, name)
            if not (_finite(v) and v > 0):
                raise ValueError(f"deposit {name} must be a finite number > 0 (mean diameters), got {v!r}")
        if not (_finite(self.width) and self.width >= 3.0):
            raise ValueError(f"deposit width must be >= 3 mean diameters (a periodic cell narrower than that lets a "
                             f"sphere touch its own image's neighbours), got {self.width!r}")
        # the column spec validates the rest
        self.column_spec()

    def column_spec(self) -> ColumnSpec:
        """The ``dem.column.ColumnSpec`` of the fill and settling: periodic sides, settled at the material's modulus."""
        return ColumnSpec(n=self.n, diameter=self.diameter, diameter_std=self.diameter_std,
                          width=float(self.width) * float(self.diameter), wall_friction=self.floor_friction,
                          surcharge=0.0, settle_modulus=None, seed=self.seed, periodic_sides=True)

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> "DepositSpec":
        reject_unknown_keys(d, cls, "deposit")
        return cls(**dict(d))

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class SlabState:
    """The mechanical state of a slab z in [lo, hi] over the whole periodic cross-section (SI units).

    Attributes:
        lo, hi: the slab's bottom and top (m).
        stress ((3, 3)): Love-Weber stress with the branch segments cut by the slab's faces (Pa, compressive +).
        sigma_v, sigma_h, mean_stress: stress[2, 2], the mean of stress[0, 0] and stress[1, 1], trace / 3 (Pa).
        porosity: 1 - (sphere volume inside the slab, exact caps) / slab volume (-).
        n_spheres: spheres with their centre in the slab.
        coordination: contacts with a normal force > 0 (walls included) per sphere with its centre in the slab.
        n_floating: spheres with their centre in the slab and no such contact.
    """

    lo: float
    hi: float
    stress: np.ndarray
    sigma_v: float
    sigma_h: float
    mean_stress: float
    porosity: float
    n_spheres: int
    coordination: float
    n_floating: int

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        d["stress"] = np.asarray(self.stress, float).tolist()
        return d


def slab_bounds(packing: Packing, surface: float, spec: DepositSpec) -> tuple[float, float]:
    """The slab (z lo, z hi) (m): its top ``GAP_DIAMETERS`` mean diameters below ``surface`` (the bed's top above
    the floor, m), ``spec.slab`` thick; a ValueError when its bottom is less than ``GAP_DIAMETERS`` above the floor."""
    d = 2.0 * float(packing.radii.mean())
    z0 = float(packing.box_lo[2])
    hi = z0 + float(surface) - GAP_DIAMETERS * d
    lo = hi - float(spec.slab) * d
    if lo < z0 + GAP_DIAMETERS * d:
        need = (float(spec.slab) + 2.0 * GAP_DIAMETERS) / (float(surface) / d) * packing.n
        raise ValueError(f"the deposit is {surface / d:.3g} mean diameters tall: too short for a slab of "
                         f"{spec.slab:g} with {GAP_DIAMETERS:g} above and below; use about {math.ceil(need)} "
                         f"spheres (n_particles) or a narrower cell or a thinner slab")
    return lo, hi


def _contact_vectors(contacts: ContactNetwork, forces: np.ndarray | None) -> np.ndarray:
    """(M, 3) force along each contact: the full forces when given, else the normal force along the branch."""
    br = np.asarray(contacts.branch, float)
    if forces is not None:
        return np.asarray(forces, float).reshape(-1, 3)
    length = np.linalg.norm(br, axis=1)
    return (np.asarray(contacts.normal_force, float) / np.where(length > 0, length, 1.0))[:, None] * br


def slab_state(packing: Packing, contacts: ContactNetwork, lo: float, hi: float, *,
               forces: np.ndarray | None = None) -> SlabState:
    """The slab's state (:class:`SlabState`); ``forces`` (M, 3): the full contact forces
    (``CompressionResult.contact_forces``), None: the normal forces only (as ``granetc compare``'s windows).

    The stress is sigma = (1/V) sum_c f_c F_c (x) l_c with f_c the fraction of the branch segment [X_i, X_i + l_c]
    between the slab's planes (the cross-section is the whole period: no cut in x and y).
    """
    from .profiles import segment_fractions, sphere_slab_volumes

    if not (hi > lo):
        raise ValueError(f"a slab needs hi > lo (m), got lo={lo!r} hi={hi!r}")
    L = np.asarray(packing.lengths, float)
    vol = float(L[0] * L[1] * (hi - lo))
    X = np.asarray(packing.positions, float)
    br = np.asarray(contacts.branch, float)
    big = np.array([-np.inf, -np.inf, lo]), np.array([np.inf, np.inf, hi])
    frac = segment_fractions(X[contacts.i], br, *big) if br.size else np.zeros(0)
    F = _contact_vectors(contacts, forces)
    sigma = np.einsum("c,ci,cj->ij", frac, F, br) / vol if br.size else np.zeros((3, 3))
    sigma = 0.5 * (sigma + sigma.T)
    solid = float(sphere_slab_volumes(X[:, 2], packing.radii, np.array([lo, hi]))[:, 0].sum())
    inside = (X[:, 2] >= lo) & (X[:, 2] <= hi)
    count = np.zeros(packing.n, np.int64)
    touch = np.asarray(contacts.normal_force) > 0
    np.add.at(count, contacts.i[touch], 1)
    np.add.at(count, contacts.j[touch], 1)
    wtouch = np.asarray(contacts.wall_normal_force) > 0
    np.add.at(count, contacts.wall_particle[wtouch], 1)
    n_in = int(inside.sum())
    sv, sh = float(sigma[2, 2]), 0.5 * float(sigma[0, 0] + sigma[1, 1])
    return SlabState(float(lo), float(hi), sigma, sv, sh, float(np.trace(sigma)) / 3.0, 1.0 - solid / vol, n_in,
                     float(count[inside].mean()) if n_in else float("nan"), int(np.sum(inside & (count == 0))))


def weight_stress(packing: Packing, material: Material, lo: float, hi: float, *, gravity: float = 9.81,
                  lid_stress: float = 0.0) -> float:
    """The force balance of a periodic-sides cell (Pa): ``lid_stress`` + (1/(h A)) int_lo^hi W(z) dz, W(z) the
    weight of the spheres with their centre above z: what the slab's mean sigma_zz (:func:`slab_state`, full
    forces) must be in a static state, the contacts' segments crossing each plane carrying that weight."""
    L = np.asarray(packing.lengths, float)
    m = material.density * 4.0 / 3.0 * math.pi * np.asarray(packing.radii, float) ** 3
    h = float(hi - lo)
    w = np.clip(np.asarray(packing.positions, float)[:, 2] - lo, 0.0, h) / h
    return float(lid_stress) + float(gravity) * float(np.sum(m * w)) / float(L[0] * L[1])


def tile_xy(packing: Packing, contacts: ContactNetwork, tiles: int = 3) -> tuple[Packing, ContactNetwork, np.ndarray]:
    """The cell repeated ``tiles`` x ``tiles`` times in x and y, as a packing with walls there (not periodic).

    Contacts are copied with every tile; a contact whose partner would lie outside the tiled block is left out
    (it crosses the block's outer faces). The central tile (``tiles`` odd) keeps the cell's own coordinates.
    Returns (packing, contacts, the tile index (0 .. tiles^2 - 1) of every sphere; the central one is
    ``tiles**2 // 2``). Wall contacts (floor, lid) are copied with their sphere.
    """
    if not (isinstance(tiles, int) and tiles >= 1 and tiles % 2 == 1):
        raise ValueError(f"tiles must be an odd integer >= 1, got {tiles!r}")
    per = np.asarray(packing.periodic, bool)
    if not (per[0] and per[1]):
        raise ValueError("tile_xy needs a packing periodic in x and y")
    n, L = packing.n, np.asarray(packing.lengths, float)
    half = tiles // 2
    offs = np.array([(a, b) for a in range(-half, half + 1) for b in range(-half, half + 1)], np.int64)
    T = offs.shape[0]
    shift = np.zeros((T, 3))
    shift[:, :2] = offs * L[:2]
    X = (packing.positions[None, :, :] + shift[:, None, :]).reshape(-1, 3)
    lo = np.asarray(packing.box_lo, float).copy()
    hi = np.asarray(packing.box_hi, float).copy()
    lo[:2] -= half * L[:2]
    hi[:2] += half * L[:2]
    pk = Packing(X, np.tile(packing.radii, T), lo, hi, np.array([False, False, bool(per[2])]),
                 np.tile(packing.material_ids, T))
    # the image of j a contact reaches from tile t: X_i + branch = X_j + image * L on x, y
    ci, cj, br = contacts.i, contacts.j, np.asarray(contacts.branch, float)
    img = np.rint((packing.positions[ci, :2] + br[:, :2] - packing.positions[cj, :2]) / L[:2]).astype(np.int64)
    code = {tuple(o): k for k, o in enumerate(offs.tolist())}
    lut = np.full((tiles, tiles), -1, np.int64)
    for (a, b), k in code.items():
        lut[a + half, b + half] = k
    parts = []
    for t in range(T):
        o2 = offs[t][None, :] + img
        ok = np.all(np.abs(o2) <= half, axis=1)
        t2 = lut[o2[ok, 0] + half, o2[ok, 1] + half]
        parts.append((t * n + ci[ok], t2 * n + cj[ok], br[ok], contacts.normal_force[ok], contacts.overlap[ok]))
    i = np.concatenate([p[0] for p in parts])
    j = np.concatenate([p[1] for p in parts])
    b = np.concatenate([p[2] for p in parts])
    f = np.concatenate([p[3] for p in parts])
    ov = np.concatenate([p[4] for p in parts])
    swap = i > j
    i, j = np.where(swap, j, i), np.where(swap, i, j)
    b = np.where(swap[:, None], -b, b)
    order = np.lexsort((j, i))
    wp = contacts.wall_particle
    net = ContactNetwork(i[order], j[order], b[order], f[order], ov[order],
                         (np.arange(T)[:, None] * n + wp[None, :]).reshape(-1), np.tile(contacts.wall_id, T),
                         np.tile(contacts.wall_branch, (T, 1)), np.tile(contacts.wall_normal_force, T),
                         np.tile(contacts.wall_overlap, T))
    return pk, net, np.repeat(np.arange(T), n)


def slab_etc(packing: Packing, contacts: ContactNetwork, material, lo: float, hi: float, *, region_hi=None,
             settings=None, effects=frozenset({"contact-conduction"}), path_settings=None, tiles: int = 3):
    """ETC tensor of the slab z in [lo, hi] over the whole cross-section of a periodic-sides cell (W/(m K)).

    The cell is tiled ``tiles`` x ``tiles`` in x-y (:func:`tile_xy`) and solved once by
    ``dem.profiles.in_situ_windows`` (affine border of one mean diameter on the block's faces, the floor and the
    top included); the top is ``region_hi`` (m, the z of a point) or by default the top of the highest sphere
    (at most the box: the lid), as ``granetc compare`` takes the bed's. The window is the central tile's slab.
    Returns ``(WindowTensor, EtcResult)``.
    """
    from .profiles import in_situ_windows

    pk, net, _ = tile_xy(packing, contacts, tiles)
    lo_w = np.array([packing.box_lo[0], packing.box_lo[1], float(lo)])
    hi_w = np.array([packing.box_hi[0], packing.box_hi[1], float(hi)])
    top = (min(float(packing.box_hi[2]), float(np.max(packing.positions[:, 2] + packing.radii)))
           if region_hi is None else float(np.asarray(region_hi, float).reshape(3)[2]))
    rh = np.array([pk.box_hi[0], pk.box_hi[1], top])
    wins, etc = in_situ_windows(pk, net, material, [(lo_w, hi_w)], region_hi=rh, settings=settings,
                                effects=effects, path_settings=path_settings)
    return wins[0], etc


def _surface(packing: Packing, lid: bool) -> float:
    return float(packing.box_hi[2] - packing.box_lo[2]) if lid else free_surface_height(packing)


def settle_deposit(spec: DepositSpec, material: Material, *, settings: CompressionSettings | None = None,
                   progress: Callable[[int, dict], Any] | None = None):
    """Fill and settle a deposit under gravity at the material's modulus (free surface, walls fixed).

    Returns ``(dem.SimulationResult, info)``; info ``{"stages": [...]}`` as ``settle_column``'s."""
    settings = _column_settings(settings, spec)
    info: dict[str, Any] = {"stages": []}
    res = run_stage(_fill(spec.column_spec()), material, "settle", settings, info=info, progress=progress)
    return res, info


def _column_settings(settings, spec):
    settings = CompressionSettings() if settings is None else settings
    if not isinstance(settings, CompressionSettings):
        raise ValueError("settings must be a dem.CompressionSettings")
    g = settings.gravity
    if not (g[0] == 0.0 and g[1] == 0.0 and g[2] < 0.0):
        raise ValueError(f"a deposit settles along -z: settings.gravity must be (0, 0, -g) with g > 0, got {g}")
    return settings.replace(wall_friction=float(spec.floor_friction))


@dataclass(frozen=True)
class DepositRung:
    """One rung of a deposit ladder.

    Attributes:
        target_stress: the slab's target mean stress (Pa).
        lid_stress: the lid's servo stress (Pa); 0 = free surface.
        lid_measured: the lid's force over the cross-section in the final state (Pa).
        surface: the bed's top above the floor (m).
        slab: the measured :class:`SlabState` (normal forces, as compare's windows).
        slab_full: the same with the full contact forces (the exact force balance holds for it).
        weight_stress: :func:`weight_stress` with ``lid_measured``.
        packing, contacts, result: the final state (``result`` a ``dem.CompressionResult``).
        converged: every stage of the rung static and at rest.
        n_steps: steps of the rung.
        seconds: wall time of the rung's mechanics (s).
        lid_corrections: extra lid stages run to meet the target.
    """

    target_stress: float
    lid_stress: float
    lid_measured: float
    surface: float
    slab: SlabState
    slab_full: SlabState
    weight_stress: float
    packing: Packing
    contacts: ContactNetwork
    result: Any
    converged: bool
    n_steps: int
    seconds: float
    lid_corrections: int


def deposit_ladder(spec: DepositSpec, material: Material, stresses, *,
                   on_rung: Callable[[int, DepositRung], Any],
                   settings: CompressionSettings | None = None,
                   progress: Callable[[int, dict], Any] | None = None) -> None:
    """Settle a deposit once, then bring the slab's mean stress to each of ``stresses`` (Pa, ascending) in turn.

    Rung k: the lid stress is sigma_k / r - W, r = sigma_mean / sigma_v of the slab at the previous state (the
    settled deposit for k = 0) and W the weight term of :func:`weight_stress`; 0 or below: the free surface (no
    lid), the slab then carries only its overburden (the record says so by ``lid_stress`` 0 and its measured
    stress). The lid is placed on the highest sphere the first time it is needed, servo-loaded until static
    and at rest; if the slab then misses sigma_k by more than ``LID_TOLERANCE``, the lid is corrected (at most
    ``MAX_LID_CORRECTIONS`` times). ``on_rung(k, DepositRung)`` gets every rung.
    """
    settings = _column_settings(settings, spec)
    g = abs(float(settings.gravity[2]))
    t0 = time.perf_counter()
    res, info = settle_deposit(spec, material, settings=settings, progress=progress)
    state = res.state
    lid = False
    steps = int(sum(s["steps"] for s in info["stages"]))
    ok = bool(info["stages"][-1]["converged"])
    pk = state.packing
    cur = slab_state(pk, res.averages.contacts, *slab_bounds(pk, _surface(pk, False), spec))
    lid_stress = 0.0
    for k, target in enumerate(float(s) for s in stresses):
        lo, hi = slab_bounds(state.packing, _surface(state.packing, lid), spec)
        ratio = cur.mean_stress / cur.sigma_v if cur.sigma_v > 0 else 1.0
        w = weight_stress(state.packing, material, lo, hi, gravity=g)
        want = target / ratio - w
        corrections = 0
        stage_info: dict[str, Any] = {"stages": []}
        while True:
            if want > 0:
                if not lid:
                    top = float(np.max(state.packing.positions[:, 2] + state.packing.radii))
                    state = _with_box(state, top)
                    lid = True
                lid_stress = float(want)
                res = run_stage(state, material, f"rung {k} lid", settings, surcharge=lid_stress, info=stage_info,
                                progress=progress)
                state = res.state
            elif k == 0 and corrections == 0:
                lid_stress = 0.0  # the settled deposit is the rung: its own overburden already exceeds the target
            pk = state.packing
            lo, hi = slab_bounds(pk, _surface(pk, lid), spec)
            cur = slab_state(pk, res.averages.contacts, lo, hi)
            miss = cur.mean_stress / target - 1.0
            if abs(miss) <= LID_TOLERANCE or (want <= 0 and miss > 0):
                break
            if corrections >= MAX_LID_CORRECTIONS:
                logger.warning("deposit rung %d: the slab's mean stress %.4g Pa misses its target %.4g Pa by %+.1f %% "
                               "after %d lid corrections (the record keeps the measured stress)", k, cur.mean_stress,
                               target, 100.0 * miss, corrections)
                break
            ratio = cur.mean_stress / cur.sigma_v if cur.sigma_v > 0 else ratio
            want = lid_stress + (target - cur.mean_stress) / ratio
            corrections += 1
        steps_k = int(sum(s["steps"] for s in stage_info["stages"]))
        ok_k = all(s["converged"] for s in stage_info["stages"]) if stage_info["stages"] else ok
        av = res.averages
        wf = np.zeros(6)
        np.add.at(wf, av.contacts.wall_id, av.contacts.wall_normal_force)
        L = pk.lengths
        lid_meas = float(wf[5] / (L[0] * L[1])) if lid else 0.0
        full = slab_state(pk, av.contacts, lo, hi, forces=av.contact_forces)
        rung = DepositRung(target, lid_stress if lid else 0.0, lid_meas, _surface(pk, lid), cur, full,
                           weight_stress(pk, material, lo, hi, gravity=g, lid_stress=lid_meas), pk, av.contacts, av,
                           bool(ok_k), steps_k + (steps if k == 0 else 0), time.perf_counter() - t0, corrections)
        on_rung(k, rung)
        t0 = time.perf_counter()
