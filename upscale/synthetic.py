r"""A synthetic RVE function with a known law, for testing the sweep machinery and the fits.

It returns what the DEM point function returns, without any DEM: fast and
deterministic (noise seeded by the ladder seed and the rung). Parameters
(``[sweep.synthetic]`` table):

- ``form``: ``"power"`` (default) ``k = C_p (sigma / 1 Pa)^m``, or ``"series"``
  ``1/k = G0 (sigma/1 Pa)^(-1/3) + n G1 (sigma/1 Pa)^(-1)`` with ``n = d_ref / d``;
  ``C_p = C / (1 + 0.5 p)`` for packing branch ``p``.
- ``C`` (W/(m K)), ``m`` (-), ``G0``, ``G1`` (m K/W), ``reference_diameter`` (m).
- ``noise``: relative standard deviation of the tensor components (default 0).
- ``porosity``: porosity of branch 0 (default 0.36); branch ``p`` has ``0.36 + 0.03 p``,
  and porosity falls by 0.005 per decade of stress.
- ``sleep``: seconds per RVE (to test interruption).

Gas pressure ``p`` (Pa) and temperature ``T`` (K) of the task (the sweep's ``gas_pressure``
and ``temperature`` axes) enter exactly as

.. math::  k = k_\sigma\, \theta^{a} + k_g\, \frac{\theta^{b}}{1 + p_{1/2}\,\theta / p},
           \qquad \theta = T / T_{ref}

(a Smoluchowski-like S-curve in p: the gas term is half its continuum value at
``p = p_{1/2} theta``, as the mean free path grows like T/p), where ``k_sigma`` is the
stress law above. ``p = None`` (vacuum) drops the gas term; ``T = None`` means
``T = T_ref``. Parameters: ``gas_k`` (W/(m K), default 0.2), ``half_pressure`` ``p_1/2``
(Pa, default 1000), ``reference_temperature`` (K, default 300), ``temperature_exponent``
``a`` (default 0: contacts independent of T) and ``gas_temperature_exponent`` ``b``
(default 0.75, about air's k_f(T)). :func:`synthetic_k` is this formula.

Failure injection for tests: the environment variable ``GRANETC_SYNTHETIC_FAIL``
lists ``LADDER:RUNG`` items (or ``*:RUNG``) whose RVE raises ``RuntimeError``.
"""
from __future__ import annotations

import math
import os
import time
from typing import Any, Callable

import numpy as np

from ._mapping import check_keys

__all__ = ["synthetic_ladder", "synthetic_k", "gas_factor", "SYNTHETIC_KEYS"]

SYNTHETIC_KEYS = ("form", "C", "m", "G0", "G1", "reference_diameter", "noise", "porosity", "sleep",
                  "gas_k", "half_pressure", "reference_temperature", "temperature_exponent",
                  "gas_temperature_exponent")


def gas_factor(params: dict[str, Any], gas_pressure: float | None, temperature: float | None,
               ) -> tuple[float, float]:
    """(factor of the stress term, additive gas term in W/(m K)) at (p, T); see the module docstring."""
    theta = 1.0 if temperature is None else float(temperature) / float(params.get("reference_temperature", 300.0))
    solid = theta ** float(params.get("temperature_exponent", 0.0))
    if gas_pressure is None:
        return solid, 0.0
    kg = float(params.get("gas_k", 0.2)) * theta ** float(params.get("gas_temperature_exponent", 0.75))
    return solid, kg / (1.0 + float(params.get("half_pressure", 1000.0)) * theta / float(gas_pressure))


def synthetic_k(params: dict[str, Any], stress: float, *, branch: int = 0, diameter: float = 6e-3,
                gas_pressure: float | None = None, temperature: float | None = None) -> float:
    """The noise-free isotropic k (W/(m K)) of the synthetic point (the module docstring's law)."""
    p = params
    form = p.get("form", "power")
    if form == "power":
        k = float(p.get("C", 0.05)) / (1.0 + 0.5 * branch) * stress ** float(p.get("m", 1.0 / 3.0))
    else:
        n = float(p.get("reference_diameter", 6e-3)) / float(diameter)
        k = (1.0 + 0.5 * branch) ** -1 / (float(p.get("G0", 20.0)) * stress ** (-1.0 / 3.0)
                                           + n * float(p.get("G1", 1e5)) / stress)
    solid, gas = gas_factor(p, gas_pressure, temperature)
    return k * solid + gas


def _fails(ladder: str, rung: int) -> bool:
    spec = os.environ.get("GRANETC_SYNTHETIC_FAIL", "")
    for item in filter(None, (s.strip() for s in spec.split(","))):
        lad, _, r = item.rpartition(":")
        if (lad in (ladder, "*")) and r.isdigit() and int(r) == rung:
            return True
    return False


def synthetic_ladder(task: dict[str, Any], on_record: Callable[[dict[str, Any]], None],
                     skip: dict[str, set[int]]) -> None:
    """Compute every rung of every ladder of the job ``task`` not in ``skip`` and pass each record to ``on_record``."""
    p = dict(task.get("synthetic") or {})
    check_keys("synthetic", p, SYNTHETIC_KEYS)
    form = p.get("form", "power")
    if form not in ("power", "series"):
        raise ValueError(f"synthetic form must be 'power' or 'series', got {form!r}")
    for state in task["states"]:
        _synthetic_state(task, state, p, on_record, skip.get(state["key"], set()))


def _synthetic_state(task: dict[str, Any], state: dict[str, Any], p: dict[str, Any],
                     on_record: Callable[[dict[str, Any]], None], skip: set[int]) -> None:
    ip = int(state["index"][0])
    noise = float(p.get("noise", 0.0))
    phi0 = float(p.get("porosity", 0.36)) + 0.03 * ip
    for rung, sigma in enumerate(task["stress"]):
        if rung in skip:
            continue
        if _fails(state["key"], rung):
            raise RuntimeError(f"synthetic failure injected at {state['key']}:{rung}")
        if p.get("sleep"):
            time.sleep(float(p["sleep"]))
        k = synthetic_k(p, sigma, branch=ip, diameter=float(task["diameter"]),
                        gas_pressure=state.get("gas_pressure"), temperature=state.get("temperature"))
        rng = np.random.default_rng([int(task["seed"]) % 2**63, rung])
        eps = rng.normal(0.0, 1.0, 6) * noise
        K = k * np.eye(3)
        K[np.diag_indices(3)] *= 1.0 + eps[:3]
        for (a, b), e in zip(((0, 1), (0, 2), (1, 2)), eps[3:]):
            K[a, b] = K[b, a] = 0.1 * k * e
        phi = phi0 - 0.005 * math.log10(sigma) + 0.002 * noise * rng.normal()
        on_record({
            "ladder": state["key"], "rung": rung, "target_stress": sigma,
            "stress_tensor": (sigma * (1.0 + 0.01 * noise * rng.normal()) * np.eye(3)).tolist(),
            "solid_fraction": 1.0 - phi, "porosity": phi,
            "coordination_number": 4.0 + 2.0 * (1 - phi) + noise * rng.normal(),
            "n_rattlers": 0, "n_particles": int(task["n_particles"]), "n_floating": 0,
            "K": K.tolist(), "k_e": {"x": float(K[0, 0]), "y": float(K[1, 1]), "z": float(K[2, 2])},
            "asymmetry": 0.0, "timings": {"total": 0.0},
        })
