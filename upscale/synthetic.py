"""A synthetic RVE function with a known law, for testing the sweep machinery and the fits.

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

__all__ = ["synthetic_ladder", "SYNTHETIC_KEYS"]

SYNTHETIC_KEYS = ("form", "C", "m", "G0", "G1", "reference_diameter", "noise", "porosity", "sleep")


def _fails(ladder: str, rung: int) -> bool:
    spec = os.environ.get("GRANETC_SYNTHETIC_FAIL", "")
    for item in filter(None, (s.strip() for s in spec.split(","))):
        lad, _, r = item.rpartition(":")
        if (lad in (ladder, "*")) and r.isdigit() and int(r) == rung:
            return True
    return False


def synthetic_ladder(task: dict[str, Any], on_record: Callable[[dict[str, Any]], None], skip: set[int]) -> None:
    """Compute every rung of ``task`` not in ``skip`` and pass each record to ``on_record``."""
    p = dict(task.get("synthetic") or {})
    check_keys("synthetic", p, SYNTHETIC_KEYS)
    form = p.get("form", "power")
    if form not in ("power", "series"):
        raise ValueError(f"synthetic form must be 'power' or 'series', got {form!r}")
    ip = int(task["index"][0])
    noise = float(p.get("noise", 0.0))
    phi0 = float(p.get("porosity", 0.36)) + 0.03 * ip
    for rung, sigma in enumerate(task["stress"]):
        if rung in skip:
            continue
        if _fails(task["key"], rung):
            raise RuntimeError(f"synthetic failure injected at {task['key']}:{rung}")
        if p.get("sleep"):
            time.sleep(float(p["sleep"]))
        if form == "power":
            k = float(p.get("C", 0.05)) / (1.0 + 0.5 * ip) * sigma ** float(p.get("m", 1.0 / 3.0))
        else:
            n = float(p.get("reference_diameter", 6e-3)) / float(task["diameter"])
            k = (1.0 + 0.5 * ip) ** -1 / (float(p.get("G0", 20.0)) * sigma ** (-1.0 / 3.0)
                                           + n * float(p.get("G1", 1e5)) / sigma)
        rng = np.random.default_rng([int(task["seed"]) % 2**63, rung])
        eps = rng.normal(0.0, 1.0, 6) * noise
        K = k * np.eye(3)
        K[np.diag_indices(3)] *= 1.0 + eps[:3]
        for (a, b), e in zip(((0, 1), (0, 2), (1, 2)), eps[3:]):
            K[a, b] = K[b, a] = 0.1 * k * e
        phi = phi0 - 0.005 * math.log10(sigma) + 0.002 * noise * rng.normal()
        on_record({
            "rung": rung, "target_stress": sigma,
            "stress_tensor": (sigma * (1.0 + 0.01 * noise * rng.normal()) * np.eye(3)).tolist(),
            "solid_fraction": 1.0 - phi, "porosity": phi,
            "coordination_number": 4.0 + 2.0 * (1 - phi) + noise * rng.normal(),
            "n_rattlers": 0, "n_particles": int(task["n_particles"]), "n_floating": 0,
            "K": K.tolist(), "k_e": {"x": float(K[0, 0]), "y": float(K[1, 1]), "z": float(K[2, 2])},
            "asymmetry": 0.0, "timings": {"total": 0.0},
        })
