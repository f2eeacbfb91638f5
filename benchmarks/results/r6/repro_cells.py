"""Reproducer of docs/dem.md "Cap 3 and periodic cells" (issue 12 round 6): 200 spheres, d = 6 mm, std 0.25 d, fully
periodic, zhang2011 with E = 5 MPa and friction 2, dem.compress to STRESS, seeds; one line per run.

    PYTHONPATH=$PWD python benchmarks/results/r6/repro_cells.py 3,4,5,6 1e3,2e3 '{"max_time_step_factor": 3.0, "contact_time_step_factor": 0.6}' ...
"""
import json, sys, time
import dem
MAT = dem.get_material("zhang2011").replace(youngs_modulus=5.0e6, friction=2.0)
seeds = [int(x) for x in sys.argv[1].split(",")]
stresses = [float(x) for x in sys.argv[2].split(",")]
for v in [json.loads(a) for a in sys.argv[3:]]:
    for stress in stresses:
        for seed in seeds:
            p = dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, periodic=(True, True, True), seed=seed)
            kw = dict(v)
            extra = {k: kw.pop(k) for k in ("soft_modulus_factor",) if k in kw}
            c = time.process_time()
            try:
                r = dem.compress(p, (MAT,), stress, settings=dem.CompressionSettings(max_steps=1_000_000, **kw), **extra)
                out = (f"{r.n_steps} steps conv {r.converged} phi {r.solid_fraction:.4f} Z {r.coordination_number:.3f} "
                       f"dt/dtR {r.time_step / (0.7 * dem.compress_mod.critical_time_step(p.radii, (MAT,))) if hasattr(dem, 'compress_mod') else r.time_step:.3g}")
            except ValueError as e:
                out = f"FAILED: {e}"
            print(f"{json.dumps(v)} stress {stress:g} seed {seed}: {out} cpu {time.process_time() - c:.1f}", flush=True)
