"""FIRE minimisation (Bitzek, Bulatov, Hankin & Gumbsch, Phys. Rev. Lett. 97, 170201, 2006) for the
quasi-static phases of ``dem.compress``.

FIRE is a velocity modification on top of the ordinary time stepping: with the power
``P = sum_p F_p . v_p + T_p . w_p`` it mixes ``v <- (1 - a) v + a |v| F / |F|`` (and the same for the
spins with the torques) while the system runs downhill (P > 0), lengthens the step by ``f_inc`` (up to
``dt_max``) and shrinks ``a`` by ``f_a`` after ``n_min`` downhill steps, and stops every particle,
halves the step and resets ``a`` as soon as it runs uphill (P <= 0). A static state (zero net force
and velocity) is a fixed point of the mixing, so the static criteria of ``compress`` and the states
they accept are unchanged; only the path there is shorter. The longer steps are what pays: the
Rayleigh step ``b r_min / lambda_R`` of ``compress`` is several times below the stability limit of the
Hertz contacts at the stresses of an RVE (at 100 kPa, ~2 sqrt(m / (Z k_n)) is ~5-8 times larger for
zhang2011 glass-like spheres of 6 mm), and the uphill reset halves any step that starts to inject energy.

``FireMinimiser(engine, settings).run(n)`` takes the place of ``engine.run(n)`` (the same return value).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["FireMinimiser", "fire_mix"]


@njit(cache=True)
def fire_mix(vel, omg, frc, trq, state, n_min, f_inc, f_dec, alpha_start, f_alpha, dt_max, dt_min):  # pragma: no cover
    """One FIRE update of (vel, omg) in place from the forces and torques of the last step.

    ``state`` = [dt (s), alpha (-), downhill steps (-)], updated in place. Returns the power P (W).
    """
    n = vel.shape[0]
    power = 0.0
    vv = 0.0
    ff = 0.0
    ww = 0.0
    tt = 0.0
    for p in range(n):
        for a in range(3):
            power += frc[p, a] * vel[p, a] + trq[p, a] * omg[p, a]
            vv += vel[p, a] * vel[p, a]
            ff += frc[p, a] * frc[p, a]
            ww += omg[p, a] * omg[p, a]
            tt += trq[p, a] * trq[p, a]
    dt = state[0]
    alpha = state[1]
    n_pos = state[2]
    if power > 0.0:
        cv = alpha * math.sqrt(vv / ff) if ff > 0.0 else 0.0
        cw = alpha * math.sqrt(ww / tt) if tt > 0.0 else 0.0
        keep = 1.0 - alpha
        for p in range(n):
            for a in range(3):
                vel[p, a] = keep * vel[p, a] + cv * frc[p, a]
                omg[p, a] = keep * omg[p, a] + cw * trq[p, a]
        n_pos += 1.0
        if n_pos > n_min:
            dt = min(dt * f_inc, dt_max)
            alpha *= f_alpha
    else:
        n_pos = 0.0
        dt = max(dt * f_dec, dt_min)
        alpha = alpha_start
        for p in range(n):
            for a in range(3):
                vel[p, a] = 0.0
                omg[p, a] = 0.0
    state[0] = dt
    state[1] = alpha
    state[2] = n_pos
    return power


class FireMinimiser:
    """FIRE on a ``dem.compress`` engine (any object with ``run(n) -> (done, moved)``, ``dt`` and the
    arrays ``vel, omg, frc, trq``).

    Args:
        engine: the engine; its ``dt`` (s) is the starting step and the unit of ``dt_max_factor``.
        dt_max_factor: the longest step as a multiple of the engine's starting step (-), >= 1.
        n_min, f_inc, f_dec, alpha_start, f_alpha: Bitzek et al.'s parameters (their defaults).
        dt_min_factor: the shortest step as a multiple of the starting step (-).
    """

    def __init__(self, engine, dt_max_factor: float = 3.0, *, n_min: int = 5, f_inc: float = 1.1,
                 f_dec: float = 0.5, alpha_start: float = 0.1, f_alpha: float = 0.99,
                 dt_min_factor: float = 0.02) -> None:
        if not (math.isfinite(dt_max_factor) and dt_max_factor >= 1.0):
            raise ValueError(f"FIRE dt_max_factor must be a finite number >= 1, got {dt_max_factor!r}")
        self.engine = engine
        self.dt0 = float(engine.dt)
        self.params = (int(n_min), float(f_inc), float(f_dec), float(alpha_start), float(f_alpha),
                       dt_max_factor * self.dt0, dt_min_factor * self.dt0)
        self.state = np.array([self.dt0, float(alpha_start), 0.0])
        self.uphill = 0

    def run(self, n_steps: int) -> tuple[int, bool]:
        """Up to ``n_steps`` steps, one FIRE update after each; stops early (like ``engine.run``) when the
        neighbour list must be rebuilt. Returns (steps done, moved)."""
        eng = self.engine
        done = 0
        while done < n_steps:
            d, moved = eng.run(1)
            done += d
            if fire_mix(eng.vel, eng.omg, eng.frc, eng.trq, self.state, *self.params) <= 0.0:
                self.uphill += 1
            eng.dt = float(self.state[0])
            if moved:
                return done, True
        return done, False
