"""Run N time steps (or until static) on a packing: the public stepping API of the DEM engine.

``simulate(packing, materials, steps=N)`` integrates the same equations as ``dem.compress`` (the same
engine and kernels) with the walls held fixed (``walls="fixed"``) or servo-controlled to a stress
(``walls="servo"``), and returns the final :class:`SimulationState` (everything needed to continue)
with its averages (a :class:`dem.CompressionResult`: contacts, Love-Weber stress, coordination,
fabric, convergence measures). ``simulate(state, materials, steps=M)`` continues from a state,
including velocities, wall motion and the tangential spring history; ``SimulationState.save`` /
``load`` keep it in a ``.npz`` file between sessions. SI units throughout.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .compress import (CompressionResult, CompressionSettings, _check_materials, _Engine, _integrate, _mechanics_flags,
                       _numba_threads, _result, _stress_vector)
from .packing import Packing

__all__ = ["SimulationState", "SimulationResult", "simulate", "WALL_MODES"]

#: wall modes of ``simulate``
WALL_MODES = ("fixed", "servo")
_STATE_FORMAT = "granetc-dem-state"


@dataclass(frozen=True)
class SimulationState:
    """The dynamic state of a packing, in packing order (SI units).

    Attributes:
        packing: positions; box_lo/box_hi are the wall positions on non-periodic axes (m).
        velocities ((N, 3)), angular_velocities ((N, 3)): m/s, rad/s.
        wall_velocities ((6,)): m/s, by wall id (0 on periodic axes).
        time: simulated time (s); step: steps taken since the first ``simulate`` call.
        shear_pairs ((K, 2) int64), shear ((K, 3)): tangential spring of sphere pairs i < j (m),
            oriented from i to j.
        wall_shear_keys ((L, 2) int64: particle, wall id), wall_shear ((L, 3)): sphere-wall springs (m).
    """

    packing: Packing
    velocities: np.ndarray
    angular_velocities: np.ndarray
    wall_velocities: np.ndarray
    time: float = 0.0
    step: int = 0
    shear_pairs: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 2), np.int64))
    shear: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))
    wall_shear_keys: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 2), np.int64))
    wall_shear: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))

    def __post_init__(self) -> None:
        n = self.packing.n
        for name, shape in (("velocities", (n, 3)), ("angular_velocities", (n, 3)), ("wall_velocities", (6,))):
            a = np.ascontiguousarray(getattr(self, name), dtype=float)
            if a.shape != shape or not np.all(np.isfinite(a)):
                raise ValueError(f"SimulationState.{name} must be finite with shape {shape}, got {a.shape}")
            object.__setattr__(self, name, a)
        sp = np.asarray(self.shear_pairs, dtype=np.int64).reshape(-1, 2)
        wk = np.asarray(self.wall_shear_keys, dtype=np.int64).reshape(-1, 2)
        sh = np.asarray(self.shear, dtype=float).reshape(-1, 3)
        wsh = np.asarray(self.wall_shear, dtype=float).reshape(-1, 3)
        if sp.shape[0] != sh.shape[0] or wk.shape[0] != wsh.shape[0]:
            raise ValueError("SimulationState: shear_pairs/shear and wall_shear_keys/wall_shear must have equal lengths")
        if sp.size and (sp.min() < 0 or sp.max() >= n or np.any(sp[:, 0] >= sp[:, 1])):
            raise ValueError("SimulationState.shear_pairs must be particle pairs i < j of the packing")
        for name, a in (("shear_pairs", sp), ("wall_shear_keys", wk), ("shear", sh), ("wall_shear", wsh)):
            object.__setattr__(self, name, a)

    @classmethod
    def at_rest(cls, packing: Packing) -> "SimulationState":
        """A packing at rest: zero velocities, no spring history."""
        return cls(packing, np.zeros((packing.n, 3)), np.zeros((packing.n, 3)), np.zeros(6))

    def save(self, path) -> Path:
        """Write the state to a ``.npz`` file (atomically)."""
        from .io import atomic_write, write_npz

        path = Path(path)
        if path.suffix.lower() != ".npz":
            raise ValueError(f"state files end in .npz, got {str(path)!r}")
        pk = self.packing
        data = {"format": np.array(_STATE_FORMAT), "positions": pk.positions, "radii": pk.radii, "box_lo": pk.box_lo,
                "box_hi": pk.box_hi, "periodic": pk.periodic, "material_ids": pk.material_ids,
                "time": np.array(self.time), "step": np.array(self.step),
                **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                   if f.name not in ("packing", "time", "step")}}

        return atomic_write(path, lambda tmp: write_npz(tmp, data))

    @classmethod
    def load(cls, path) -> "SimulationState":
        """Read a state written by ``save``."""
        from .io import read_npz

        d = read_npz(path, "state file")
        if str(d.get("format", "")) != _STATE_FORMAT:
            raise ValueError(f"{str(path)!r} is not a granetc DEM state file (SimulationState.save)")
        try:
            pk = Packing(d["positions"], d["radii"], d["box_lo"], d["box_hi"], d["periodic"], d["material_ids"])
            return cls(pk, d["velocities"], d["angular_velocities"], d["wall_velocities"], float(d["time"]),
                       int(d["step"]), d["shear_pairs"], d["shear"], d["wall_shear_keys"], d["wall_shear"])
        except KeyError as exc:
            raise ValueError(f"state file {str(path)!r} lacks key {exc}") from None


@dataclass(frozen=True)
class SimulationResult:
    """What ``simulate`` returns.

    Attributes:
        state: the final state (pass it back to ``simulate`` to continue).
        averages: contacts, Love-Weber stress, coordination number, fabric, convergence measures
            (``converged`` = the static criteria of ``CompressionSettings`` hold at the end).
        n_steps: steps taken by this call.
    """

    state: SimulationState
    averages: CompressionResult
    n_steps: int

    @property
    def packing(self) -> Packing:
        return self.state.packing

    @property
    def contacts(self):
        return self.averages.contacts

    @property
    def static(self) -> bool:
        return bool(self.averages.converged)

    def summary(self) -> dict[str, Any]:
        """``averages.summary()`` plus the simulated time and the steps of this call."""
        return {**self.averages.summary(), "time": float(self.state.time), "total_steps": int(self.state.step),
                "n_steps": int(self.n_steps)}


def _pair_keys(i, j, n):
    lo = np.minimum(i, j)
    hi = np.maximum(i, j)
    return lo * n + hi, np.where(i < j, 1.0, -1.0)


def _lookup(keys_have, values_have, keys_want):
    """values_have at keys_want (0 where absent); keys_have need not be sorted."""
    out = np.zeros((keys_want.shape[0], 3))
    if keys_have.shape[0] == 0 or keys_want.shape[0] == 0:
        return out
    srt = np.argsort(keys_have)
    kh = keys_have[srt]
    loc = np.minimum(np.searchsorted(kh, keys_want), kh.shape[0] - 1)
    hit = kh[loc] == keys_want
    out[hit] = values_have[srt][loc[hit]]
    return out


def _restore(eng: _Engine, state: SimulationState) -> None:
    o = eng.order
    n = o.shape[0]
    eng.vel[:] = state.velocities[o]
    eng.omg[:] = state.angular_velocities[o]
    eng.wall_vel[:] = np.where(eng.wall_mode == 1, state.wall_velocities, 0.0)
    if eng.friction:
        if state.shear.shape[0] and eng.pj.shape[0]:
            have, _ = _pair_keys(state.shear_pairs[:, 0], state.shear_pairs[:, 1], n)
            want, sign = _pair_keys(o[eng.pi], o[eng.pj], n)
            eng.shear[:] = _lookup(have, state.shear, want) * sign[:, None]
        if state.wall_shear.shape[0] and eng.wp.shape[0]:
            have = state.wall_shear_keys[:, 0] * 6 + state.wall_shear_keys[:, 1]
            eng.wshear[:] = _lookup(have, state.wall_shear, o[eng.wp] * 6 + eng.ww)


def _capture(eng: _Engine, packing: Packing, time_s: float, step: int) -> SimulationState:
    o = eng.order
    n = o.shape[0]
    inv = np.empty(n, np.int64)
    inv[o] = np.arange(n)
    oi, oj = o[eng.pi], o[eng.pj]
    keep = np.any(eng.shear != 0.0, axis=1) if eng.friction else np.zeros(oi.shape[0], bool)
    sign = np.where(oi < oj, 1.0, -1.0)[keep]
    pairs = np.stack([np.minimum(oi, oj)[keep], np.maximum(oi, oj)[keep]], axis=1)
    wkeep = np.any(eng.wshear != 0.0, axis=1) if eng.friction else np.zeros(eng.wp.shape[0], bool)
    wkeys = np.stack([o[eng.wp][wkeep], eng.ww[wkeep]], axis=1)
    return SimulationState(packing, eng.vel[inv], eng.omg[inv], eng.wall_vel.copy(), time_s, step,
                           pairs, eng.shear[keep] * sign[:, None], wkeys, eng.wshear[wkeep])


def simulate(packing: Packing | SimulationState, materials, *, steps: int | None = None, dt: float | None = None,
             walls: str = "fixed", stress=None, effects=frozenset({"friction"}),
             settings: CompressionSettings | None = None,
             progress: Callable[[int, dict], Any] | None = None) -> SimulationResult:
    """Integrate the DEM equations on ``packing`` for ``steps`` steps, or until static.

    Args:
        packing: a ``Packing`` (at rest) or a ``SimulationState`` to continue from.
        materials: tuple of ``Material`` indexed by the packing's material ids (or one Material).
        steps: time steps to take; None = until static (the criteria of ``settings``), at most
            ``settings.max_steps``.
        dt: time step (s); None = ``settings.time_step`` or the automatic b r_min / lambda_R. Above the
            stability bound r_min / lambda_R it is an error.
        walls: ``"fixed"`` (the walls stay at the box faces) or ``"servo"`` (driven to ``stress``).
        stress: servo target stress (Pa), compressive positive: a number or (sx, sy, sz); 0 on an axis
            holds its walls. Only with ``walls="servo"``.
        effects: effect names; the mechanics use ``friction``, ``gravity``, ``rolling-resistance``.
        settings: numerical settings (``CompressionSettings``; its tolerances define "static").
        progress: optional ``progress(step, info)`` every ``settings.check_interval`` steps.

    Returns:
        SimulationResult: the final state and its averages.
    """
    t_start = time.perf_counter()
    settings = CompressionSettings() if settings is None else settings
    if not isinstance(settings, CompressionSettings):
        raise ValueError("settings must be a dem.CompressionSettings")
    if isinstance(packing, SimulationState):
        state = packing
    elif isinstance(packing, Packing):
        state = SimulationState.at_rest(packing)
    else:
        raise ValueError("packing must be a dem.Packing or a dem.SimulationState")
    pk = state.packing
    materials = _check_materials(pk, materials)
    if walls not in WALL_MODES:
        raise ValueError(f"walls must be one of {', '.join(WALL_MODES)}, got {walls!r}")
    if walls == "servo":
        if stress is None:
            raise ValueError("walls='servo' needs a target stress (Pa)")
        if np.all(pk.periodic):
            # a SimulationState does not carry the cell's servo velocity, so a periodic servo run could not resume
            raise ValueError("every axis is periodic: there is no wall to servo; use walls='fixed', or dem.compress "
                             "for a stress-controlled periodic cell")
        target = _stress_vector(stress)
    else:
        if stress is not None:
            raise ValueError("stress is only used with walls='servo'; the walls are fixed")
        target = np.zeros(3)
    if steps is not None and not (isinstance(steps, (int, np.integer)) and not isinstance(steps, bool) and steps >= 0):
        raise ValueError(f"steps must be an integer >= 0 or None (until static), got {steps!r}")
    if dt is not None:
        settings = settings.replace(time_step=float(dt))
    mech, *_ = _mechanics_flags(effects)
    with _numba_threads(pk.n, settings):
        timings: dict[str, float] = {}
        t0 = time.perf_counter()
        eng = _Engine(pk, materials, target, mech, settings)
        _restore(eng, state)
        timings["setup"] = time.perf_counter() - t0
        limit = settings.max_steps if steps is None else int(steps)
        done_total, converged, st = _integrate(eng, eng, settings, limit, steps is None, progress, timings)
        res = _result(eng, st, materials, mech, settings, converged, done_total, timings)
        res.timings["total"] = time.perf_counter() - t_start
        res = dataclasses.replace(res, n_neighbour_builds=int(eng.n_rebuilds))
        new_state = _capture(eng, res.packing, state.time + done_total * eng.dt, state.step + done_total)
        return SimulationResult(new_state, res, done_total)
