"""Run protocols on the seeds of a stored bench_fire.py JSON and pair them with its fixed-step rows ("today"; one
thread is deterministic, so the stored fixed-step rows are those a re-run gives: checked on the first seed with
--check). Writes a bench_fire-like JSON ("today" copied, the new protocols added) that r7/pool.py reads.

    PYTHONPATH=$PWD python benchmarks/results/r8_protocol8/run_vs_stored.py STORED.json OUT.json \
        '{"name": {CompressionSettings changes}, ...}' [--check]
"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import dem  # noqa: E402
import bench_fire as bf  # noqa: E402

import importlib  # noqa: E402
dc = importlib.import_module("dem.compress")
_set_materials = dc._Engine.set_materials
keep_motion = [False]


def set_materials(self, materials):
    """Experiment "_keep_motion": the restore keeps the particles' and walls' motion (not zeroed)."""
    if not keep_motion[0]:
        return _set_materials(self, materials)
    saved = [a.copy() for a in (self.vel, self.omg, self.wall_vel, self.cell_vel)]
    _set_materials(self, materials)
    for a, b in zip((self.vel, self.omg, self.wall_vel, self.cell_vel), saved):
        a[...] = b


dc._Engine.set_materials = set_materials


_integrate = dc._integrate
soft_tol = [1.0]
REAL_E = float(dem.get_material("zhang2011").youngs_modulus)


def integrate(eng, stepper, settings, *a, **k):
    """Experiment "_soft_tol": the soft stages of the continuation stop at the unbalanced-force and kinetic-energy
    tolerances times this (restored before fully static); the last stage has the real ones."""
    if soft_tol[0] != 1.0 and eng.materials[0].youngs_modulus < 0.99 * REAL_E:
        settings = settings.replace(unbalanced_force_tol=settings.unbalanced_force_tol * soft_tol[0],
                                    kinetic_energy_tol=settings.kinetic_energy_tol * soft_tol[0])
    return _integrate(eng, stepper, settings, *a, **k)


dc._integrate = integrate


def run(p, stress, kw):
    kw = dict(kw)
    keep_motion[0] = bool(kw.pop("_keep_motion", False))
    soft_tol[0] = float(kw.pop("_soft_tol", 1.0))
    return bf.one(p, stress, bf.split_custom(kw))


stored = json.load(open(sys.argv[1]))
out_path = sys.argv[2]
prot = json.loads(sys.argv[3])
check = "--check" in sys.argv
stress, first, n = stored["stress"], stored["first_seed"], stored["seeds"]
rows = {"today": stored["rows"]["today"], **{k: [] for k in prot}}
load0 = os.getloadavg()
warm = dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=999)
for kw in prot.values():  # JIT / cache load only (its ETC may fail on a 200-sphere packing: the border region
    try:                    # can leave too few connected inner spheres)
        run(warm, stress, kw)
    except ValueError as e:
        print(f"warm-up: {e}", flush=True)
if check:
    p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=first)
    r = bf.one(p, stress, (dem.CompressionSettings(**bf.FIXED), {}))
    t = stored["rows"]["today"][0]
    same = r["steps"] == t["steps"] and r["solid_fraction"] == t["solid_fraction"]
    print(f"check seed {first}: fixed step {r['steps']} steps phi {r['solid_fraction']:.6f} against stored "
          f"{t['steps']} {t['solid_fraction']:.6f}: {'same' if same else 'DIFFERENT'}", flush=True)
    if not same:
        raise SystemExit(1)
for seed in range(first, first + n):
    p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    for name, kw in prot.items():
        r = run(p, stress, kw)
        rows[name].append(r)
        print(f"seed {seed} {name:11s} {r['cpu_s']:7.2f} s cpu {r['steps']:7d} steps phi {r['solid_fraction']:.4f} "
              f"Z {r['coordination']:.3f} K {r['etc_mean']:.4f} converged {r['converged']}", flush=True)
out = {"stress": stress, "first_seed": first, "seeds": n, "stored": sys.argv[1], "protocols": list(prot),
       "custom": prot, "load_average": load0, "load_average_end": os.getloadavg(), "rows": rows}
Path(out_path).write_text(json.dumps(out, indent=1, default=float) + "\n")
print(f"wrote {out_path}")
