"""Per-check traces (step, unbalanced force ratio, kinetic energy ratio, stress error, contacts) of compressions
under given settings, to judge offline when a stall rule would fire: up to its first firing a run with the rule is
the run without the spin limit (spin_time_step_limit = None) step for step, so one trace of round 8's protocol gives
every rule's firing check.

    PYTHONPATH=$PWD python benchmarks/results/r10_stall10/trace.py KIND OUT.json '{settings}'
    KIND: stored:PATH (500 spheres, the seeds and stress of a stored bench_fire JSON), n18k, lattice
"""
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

import dem
from dem.packing import Packing, fcc

kind, out_path, kw = sys.argv[1], Path(sys.argv[2]), json.loads(sys.argv[3])
soft = kw.pop("soft_modulus_factor", None)
MAT = dem.get_material("zhang2011")


def run(p, stress, max_steps=2_000_000):
    tr = []

    def progress(step, info):
        tr.append([int(step), float(info["unbalanced_force_ratio"]), float(info["kinetic_energy_ratio"]),
                   float(info["stress_error"]), int(info["n_contacts"])])

    s = dem.CompressionSettings(max_steps=max_steps, threads=1).replace(**kw)
    c0 = time.process_time()
    r = dem.compress(p, (MAT,), stress, settings=s, progress=progress,
                     **({} if soft is None else {"soft_modulus_factor": soft}))
    return {"steps": r.n_steps, "converged": r.converged, "phi": r.solid_fraction, "Z": r.coordination_number,
            "cpu_s": time.process_time() - c0, "phases": r.phases, "trace": tr}


out = {"kind": kind, "settings": kw, "load": os.getloadavg(), "runs": []}
if kind.startswith("stored:"):
    st = json.load(open(kind[7:]))
    cases = [(f"seed {s}", lambda s=s: dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=s),
              st["stress"], 2_000_000) for s in range(st["first_seed"], st["first_seed"] + st["seeds"])]
elif kind == "n18k":
    cases = [("18k seed 1", lambda: dem.random_loose(18112, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=1),
              1e5, 2_000_000)]
else:
    def jit(eps):
        p = fcc((2, 2, 2), 1.5e-3)
        rng = np.random.default_rng(1)
        return Packing(p.positions + eps * 1.5e-3 * rng.uniform(-1, 1, p.positions.shape), p.radii, p.box_lo,
                       p.box_hi, p.periodic)
    cases = [(f"lattice {e:.0e}", lambda e=e: jit(e), 1e5, 20_000) for e in (0.0, 1e-12, 1e-6)]
for name, mk, stress, ms in cases:
    r = run(mk(), stress, ms)
    r["name"] = name
    out["runs"].append(r)
    print(f"{name}: {r['steps']} steps converged {r['converged']} phi {r['phi']:.4f} Z {r['Z']:.3f} "
          f"{r['cpu_s']:.1f} CPU-s stalled_at {r['phases'].get('stalled_at')}", flush=True)
    out["load_end"] = os.getloadavg()
    out_path.write_text(json.dumps(out) + "\n")
