"""Scan CompressionSettings variants on a few 500-sphere seeds: steps per phase, phi, Z, CPU-s (issue 12 round 5).

    PYTHONPATH=$PWD python benchmarks/results/r5/screens_4seeds_script.py 0,1,2,3 1e5 '{"servo_gain": 3.0}' ...
(the "dt/dtR" column of the logs used a wrong constant dt_R and is meaningless; dropped here)."""
import json, sys, time
import numpy as np
import dem
MAT = dem.get_material("zhang2011")
seeds = [int(x) for x in sys.argv[1].split(",")]
stress = float(sys.argv[2])
variants = [json.loads(a) for a in sys.argv[3:]]
dem.compress(dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=999), (MAT,), stress)
for v in variants:
    tot = []
    for seed in seeds:
        p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
        c = time.process_time()
        kw = dict(v)
        extra = {k: kw.pop(k) for k in ("soft_modulus_factor",) if k in kw}  # an argument of compress
        r = dem.compress(p, (MAT,), stress, settings=dem.CompressionSettings(max_steps=300000, **kw), **extra)
        c = time.process_time() - c
        ph = r.phases
        tot.append(r.n_steps)
        print(f"{json.dumps(v)} seed {seed}: {r.n_steps} steps {c:.2f} cpu conv {r.converged} phi {r.solid_fraction:.4f} "
              f"Z {r.coordination_number:.3f} | ramp {ph['ramp']['steps']} ({ph['ramp']['time']*1e3:.2f} ms) "
              f"appr {ph['approach']['steps']} ({ph['approach']['time']*1e3:.2f} ms) settle {ph['settling']['steps']} "
              f"({ph['settling']['time']*1e3:.2f} ms) last {ph['last_failed']} stages {[x['steps'] for x in ph.get('stages', [])]}", flush=True)
    print(f"== {json.dumps(v)}: mean {np.mean(tot):.0f} steps", flush=True)
