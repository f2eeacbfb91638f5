import math, sys, importlib
import dem
C = importlib.import_module("dem.compress")
orig = C._TimeStepControl.__call__
rec = []
def call(self):
    orig(self)
    if self.particle_ratio < math.inf:
        rec.append((self.servo_ratio / self.particle_ratio, self.eng.dt / self.dt_rayleigh))
C._TimeStepControl.__call__ = call
n, stress = int(sys.argv[1]), float(sys.argv[2])
p = dem.random_loose(n, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=1)
r = dem.compress(p, (dem.get_material("zhang2011"),), stress, settings=dem.CompressionSettings(max_steps=int(sys.argv[3])))
import numpy as np
a = np.array(rec)
print(n, stress, r.n_steps, "servo/particle ratio: min", a[:, 0].min(), "median", np.median(a[:, 0]), "checks where servo binds", int((a[:, 0] < 1).sum()), "of", len(a))
