"""The stress-following continuation on a ladder (issue 12 round 6): each rung compressed from the previous rung's
static state, as an upscale sweep does; 500 spheres, seeds 0..S-1, rungs 1e5 -> 1e6 -> 1e7 Pa (the first from the
loose packing), the fixed step ("today") against the default with continuation_stress_ratio 1.4e-4 ("cont");
phi, Z, ETC per rung: mean +- std and diff / 2 s.e.

    PYTHONPATH=$PWD python benchmarks/results/r6/ladder_cont.py SEEDS
"""
import sys, time
import numpy as np
import dem
from dem.thermal import ThermalSettings, compute_etc
MAT = dem.get_material("zhang2011")
RUNGS = (1e5, 1e6, 1e7)
PROT = {"today": dem.CompressionSettings(max_time_step_factor=1.0, continuation_stress_ratio=None),
        "cont": dem.CompressionSettings(continuation_stress_ratio=1.4e-4)}
rows = {(k, s): [] for k in PROT for s in RUNGS}
for seed in range(int(sys.argv[1])):
    p0 = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    for name, st in PROT.items():
        p = p0
        for s in RUNGS:
            c = time.process_time()
            r = dem.compress(p, (MAT,), s, settings=st)
            c = time.process_time() - c
            k = float(np.mean(compute_etc(r.packing, r.contacts, MAT, ThermalSettings(bc="border", directions="xyz")).eigenvalues))
            rows[(name, s)].append((r.solid_fraction, r.coordination_number, k, r.n_steps, c, r.converged))
            print(f"seed {seed} {name} {s:g}: {r.n_steps} steps {c:.2f} cpu phi {r.solid_fraction:.4f} "
                  f"Z {r.coordination_number:.3f} K {k:.4f} conv {r.converged} f {r.phases.get('soft_modulus_factor')}",
                  flush=True)
            p = r.packing
for s in RUNGS:
    a, b = np.array(rows[("today", s)]), np.array(rows[("cont", s)])
    out = []
    for i, key in enumerate(("phi", "Z", "ETC", "steps", "cpu")):
        se = np.sqrt(a[:, i].var(ddof=1) / len(a) + b[:, i].var(ddof=1) / len(b))
        out.append(f"{key} {a[:, i].mean():.4g} +- {a[:, i].std(ddof=1):.2g} -> {b[:, i].mean():.4g} +- "
                   f"{b[:, i].std(ddof=1):.2g} (diff {b[:, i].mean() - a[:, i].mean():+.4g} / 2se {2 * se:.3g})")
    print(f"rung {s:g}: " + "; ".join(out) + f"; all static {bool(a[:, 5].all() and b[:, 5].all())}", flush=True)
