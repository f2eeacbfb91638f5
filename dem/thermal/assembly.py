"""Assembling the heat paths into one thermal network (parallel paths on a pair are summed)."""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .paths import HEAT_PATHS, PathContext, PathEdges, series_effects

__all__ = ["ThermalNetwork", "assemble_network"]


@dataclass(frozen=True)
class ThermalNetwork:
    """All heat paths of an RVE merged into one edge list and one wall-coupling list.

    Edges of every path on the same particle pair through the same periodic image are one
    network edge whose conductance is their sum (parallel paths). Edges are oriented i < j.

    Attributes:
        n: number of particles.
        i, j ((P,) int): particle pairs, i <= j.
        branch ((P, 3) float): X_j - X_i through the image the heat crosses (m).
        image ((P, 3) int): periodic image of j seen from i: branch = X_j - X_i + image * lengths.
        h ((P,) float): summed conductance (W/K).
        lengths ((3,) float): box lengths (m).
        wall_particle, wall_id ((B,) int), wall_branch ((B, 3)), wall_h ((B,)): sphere-wall
            couplings merged on (particle, wall).
        paths (Mapping[str, PathEdges]): what each enabled path returned, by effect name.
    """

    n: int
    i: np.ndarray
    j: np.ndarray
    branch: np.ndarray
    image: np.ndarray
    h: np.ndarray
    lengths: np.ndarray
    wall_particle: np.ndarray
    wall_id: np.ndarray
    wall_branch: np.ndarray
    wall_h: np.ndarray
    paths: Mapping[str, PathEdges] = field(repr=False)
    _edge_pair: Mapping[str, tuple] = field(repr=False)
    _wall_pair: Mapping[str, np.ndarray] = field(repr=False)

    @property
    def n_edges(self) -> int:
        return int(self.i.shape[0])

    @property
    def shift(self) -> np.ndarray:
        """(P, 3) image shift image * lengths (m): the periodic boundary crossed by each edge."""
        return self.image * self.lengths

    def path_flows(self, name: str, edge_flow, wall_flow) -> tuple[np.ndarray, np.ndarray]:
        """The part of the network flows carried by one path, in that path's own edge order.

        Each path edge carries its share h_e / h_pair of its pair's flow (from its own i to its j),
        each wall coupling its share of the merged coupling's flow.
        """
        pair, sign = self._edge_pair[name]
        p = self.paths[name]
        hp = self.h[pair]
        share = np.divide(p.h, hp, out=np.zeros(hp.shape), where=hp > 0)
        q = sign * np.asarray(edge_flow)[pair] * share
        w = self._wall_pair[name]
        hw = self.wall_h[w]
        share_w = np.divide(p.wall_h, hw, out=np.zeros(hw.shape), where=hw > 0)
        return q, np.asarray(wall_flow)[w] * share_w


def assemble_network(ctx: PathContext) -> ThermalNetwork:
    """Run every enabled heat path of ``HEAT_PATHS`` and merge their edges.

    Raises:
        ValueError: ``contact-conduction`` off, a series effect without its path, or bad path output.
    """
    eff = ctx.effects
    if "contact-conduction" not in eff:
        raise ValueError("the thermal network needs effect 'contact-conduction'; add it to effects")
    for e, base in series_effects().items():
        if e in eff and base not in eff:
            raise ValueError(f"effect {e!r} acts in series with heat path {base!r}, which is off; add it to effects")
    pk = ctx.packing
    n = pk.n
    parts = {name: path.edges(ctx).checked(name, n) for name, path in HEAT_PATHS.items() if name in eff}
    names = list(parts)

    def cat(field):
        arrs = [getattr(parts[k], field) for k in names]
        return arrs[0] if len(arrs) == 1 else np.concatenate(arrs)

    i, j, br, h = cat("i"), cat("j"), cat("branch"), cat("h")
    X = pk.positions
    lengths = np.asarray(pk.box_hi - pk.box_lo, dtype=float)
    img = np.zeros((i.shape[0], 3), dtype=np.int64)
    per = np.flatnonzero(pk.periodic)  # images exist on periodic axes only
    if per.size and i.size:
        img[:, per] = np.rint((br[:, per] - (X[j][:, per] - X[i][:, per])) / lengths[per])
        if np.abs(img).max() > 1:
            raise ValueError("a heat-path edge reaches beyond the neighbouring periodic image (branch vector "
                             "inconsistent with the positions, or a box shorter than the edge)")
    swap = i > j
    if swap.any():  # orient every edge i < j
        sign = np.where(swap, -1.0, 1.0)
        i, j = np.where(swap, j, i), np.where(swap, i, j)
        img = np.where(swap[:, None], -img, img)
        br = br * sign[:, None]
    else:
        sign = np.ones(i.shape[0])
    key = (i * n + j) * 27 + ((img[:, 0] + 1) * 9 + (img[:, 1] + 1) * 3 + (img[:, 2] + 1))
    if key.size == 0 or np.all(key[1:] > key[:-1]):  # already merged and sorted (one path, sorted contacts)
        inv = np.arange(key.size)
        pi, pj, p_br, p_img, p_h = i, j, br, img, h
    else:
        uniq, first, inv = np.unique(key, return_index=True, return_inverse=True)
        pi, pj, p_br, p_img = i[first], j[first], br[first], img[first]
        p_h = np.bincount(inv, weights=h, minlength=uniq.size).astype(float)
    wp, wid, wbr, wh = cat("wall_particle"), cat("wall_id"), cat("wall_branch"), cat("wall_h")
    wuniq, wfirst, winv = np.unique(wp * 6 + wid, return_index=True, return_inverse=True)
    edge_pair, wall_pair = {}, {}
    e0 = w0 = 0
    for k in names:  # one slice per path (a handful), not per edge
        ne, nw = parts[k].h.shape[0], parts[k].wall_h.shape[0]
        edge_pair[k] = (inv[e0:e0 + ne], sign[e0:e0 + ne])
        wall_pair[k] = winv[w0:w0 + nw]
        e0, w0 = e0 + ne, w0 + nw
    return ThermalNetwork(n=n, i=pi, j=pj, branch=p_br, image=p_img, h=p_h, lengths=lengths,
                          wall_particle=wp[wfirst], wall_id=wid[wfirst], wall_branch=wbr[wfirst],
                          wall_h=np.bincount(winv, weights=wh, minlength=wuniq.size).astype(float),
                          paths=MappingProxyType(parts), _edge_pair=MappingProxyType(edge_pair),
                          _wall_pair=MappingProxyType(wall_pair))
