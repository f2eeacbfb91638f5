import json, sys
import dem
from dem.deposit import DepositSpec, deposit_ladder
SOFT = dem.get_material("zhang2011").replace(youngs_modulus=5e6)
out = {}
for seed in [int(s) for s in sys.argv[1:]]:
    rs = []
    deposit_ladder(DepositSpec(n=200, width=5.0, slab=2.0, seed=seed), SOFT, [100.0, 300.0, 1500.0],
                   on_rung=lambda k, r: rs.append(r))
    out[seed] = [round(r.slab.mean_stress / r.target_stress, 4) for r in rs[1:]] + [all(r.converged for r in rs)]
    print(seed, out[seed], flush=True)
print(json.dumps(out))
