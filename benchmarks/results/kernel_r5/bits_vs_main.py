import hashlib, numpy as np, dem
from dem.compress import CompressionSettings
rng = np.random.default_rng(3)
pk = dem.random_loose(300, 1e-3, seed=1) if hasattr(dem, "random_loose") else None
mat = (dem.get_material("zhang2011").replace(youngs_modulus=5e6),)
out = []
for par in (10**9, 1):
    st = CompressionSettings(parallel_min_particles=par, threads=2 if par == 1 else 1)
    r = dem.simulate(pk, mat, steps=1500, walls="servo", stress=200.0, effects=("friction", "gravity"), settings=st)
    p = r.state.packing.positions
    out.append(hashlib.sha256(p.tobytes()).hexdigest()[:16])
print(out, r.averages.n_neighbour_builds)
