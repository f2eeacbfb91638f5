"""Trace of the densification (ramp + approach) per protocol on one seed: simulated time, solid fraction of the
box, wall speed, stress error at every check, until the first check within settle_stress_error (5 %), then the
final state. 500 spheres as bench_fire.py (walls, zhang2011, friction).

    PYTHONPATH=$PWD python benchmarks/results/r8_protocol8/trace_ramp.py STRESS SEED '{"name": {changes}, ...}'
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import dem  # noqa: E402
import importlib  # noqa: E402
dc = importlib.import_module("dem.compress")

MAT = dem.get_material("zhang2011")
engines = []
_init = dc._Engine.__init__


def init(self, *a, **k):
    _init(self, *a, **k)
    engines.append(self)


dc._Engine.__init__ = init
_call = dc._TimeStepControl.__call__
phase_caps = {}  # protocol -> (cap in the ramp, cap in the approach): an experiment, "_phase_caps" in the JSON


def call(self):
    caps = phase_caps.get(current[0])
    if caps is not None and self.log is not None and self.log.phase < 2:
        self.dt_max = caps[self.log.phase] * self.dt_rayleigh
    _call(self)


dc._TimeStepControl.__call__ = call
current = [None]


def phi(eng):
    v = np.prod([eng.wall_pos[2 * a + 1] - eng.wall_pos[2 * a] for a in range(3)])
    return float(np.sum(4 / 3 * math.pi * eng.rad ** 3) / v)


stress, seed = float(sys.argv[1]), int(sys.argv[2])
prot = json.loads(sys.argv[3])
full = len(sys.argv) > 4 and sys.argv[4] == "full"
p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
for name, kw in prot.items():
    kw = dict(kw)
    if "_phase_caps" in kw:
        phase_caps[name] = tuple(kw.pop("_phase_caps"))
    current[0] = name
    engines.clear()
    rows = []
    state = {"t": 0.0, "last": 0, "settle": None, "ramp": None}

    def prog(step, info):
        e = engines[-1]
        state["t"] += (step - state["last"]) * e.dt
        state["last"] = step
        err = info["stress_error"] if info["n_contacts"] > 0 else math.inf
        if state["ramp"] is None and err < 0.5:
            state["ramp"] = (step, state["t"], phi(e))
        if state["settle"] is None and err < 0.05:
            state["settle"] = (step, state["t"], phi(e), info["kinetic_energy_ratio"])
            if not full:
                raise StopIteration
        rows.append((step, state["t"], phi(e), float(np.max(np.abs(e.wall_vel))), err, e.dt))

    try:
        r = dem.compress(p, (MAT,), stress, settings=dem.CompressionSettings(**kw), progress=prog)
        fin = f" final {r.solid_fraction:.4f} steps {r.n_steps} t {state['t']*1e3:.3f} ms"
    except StopIteration:
        fin = ""
    rs, rt, rp = state["ramp"]
    ss, stt, sp, ske = state["settle"]
    print(f"{name:12s} ramp end step {rs:6d} t {rt*1e3:.3f} ms phi {rp:.4f} | settle start step {ss:6d} "
          f"t {stt*1e3:.3f} ms phi {sp:.4f}{fin} ke {ske:.3g}", flush=True)
