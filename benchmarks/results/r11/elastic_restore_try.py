import sys, time, json, numpy as np
sys.path.insert(0, __import__('os').path.join(__import__('os').path.dirname(__file__), '../../..'))
import dem
MAT = dem.get_material("zhang2011")
stress = float(sys.argv[1]); seeds = [int(x) for x in sys.argv[2].split(',')]
modes = sys.argv[3].split(',')
for s in seeds:
    pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=s)
    for mode in modes:
        if mode == 'default':
            st = dem.CompressionSettings()
        else:
            st = dem.CompressionSettings(continuation_stress_ratio=1.4e-4, continuation_restore=mode)
        t0 = time.process_time()
        r = dem.compress(pk, (MAT,), stress, settings=st)
        cpu = time.process_time() - t0
        stg = r.phases.get("stages", [])
        print(f"seed {s} {mode:8s} steps {r.n_steps:7d} cpu {cpu:6.2f} phi {r.solid_fraction:.4f} Z {r.coordination_number:.3f} "
              f"stages {[x['steps'] for x in stg]} restore {[ [round(e/x['restore']['mean_goal_overlap_m'],6) for e in x['restore']['max_overlap_error_m']] for x in stg if 'restore' in x]}", flush=True)
