import math, sys, json
import numpy as np
import dem
import importlib; C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011").replace(youngs_modulus=5.0e6, friction=2.0)
seed, stress = int(sys.argv[1]), float(sys.argv[2])
kw = json.loads(sys.argv[3])
orig = C._TimeStepControl.__call__
cnt = [0]
def call(self):
    orig(self)
    cnt[0] += 1
    e = self.eng
    if cnt[0] % int(sys.argv[4]) == 0:
        print(f"check {cnt[0]} dt/dtR {e.dt/self.dt_rayleigh:.3f} part {0.6*math.sqrt(self.particle_ratio)/self.dt_rayleigh:.3f} "
              f"servo {0.6*math.sqrt(self.servo_ratio)/self.dt_rayleigh:.3f} L {e.length/6e-3} u {e.cell_vel} sig {e.cell_stress}", flush=True)
C._TimeStepControl.__call__ = call
p = dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, periodic=(True, True, True), seed=seed)
try:
    r = dem.compress(p, (MAT,), stress, settings=dem.CompressionSettings(max_steps=1_000_000, **kw))
    print(r.n_steps, r.converged, r.solid_fraction)
except ValueError as e:
    print("FAILED", e)
