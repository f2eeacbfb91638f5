"""Where the solid fraction of a protocol parts from the fixed step's: phi when the settling phase starts (the first
check with every servo stress within settle_stress_error, 5 %) and at the end, per protocol, 500 spheres as
bench_fire.py (walls, zhang2011, friction). settle_local_damping = local_damping (0.3) is set in every protocol to
get the settling hook: it changes nothing else.

    PYTHONPATH=$PWD python benchmarks/results/r7/settle_phi.py STRESS FIRST_SEED SEEDS ['{"name": {changes}, ...}']

(the optional JSON replaces the protocols after "fixed")
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import dem  # noqa: E402
import importlib  # noqa: E402
dc = importlib.import_module("dem.compress")
from dem.compress import FIXED_STEP  # noqa: E402

MAT = dem.get_material("zhang2011")
PROT = {"fixed": dict(FIXED_STEP), "default": {}, "cont0.01": dict(continuation_stress_ratio=1.4e-4),
        "cont0.1": dict(continuation_stress_ratio=1.4e-4, continuation_min_factor=0.1)}
seen = []
real_phase = dc._settling_phase


def phi(eng):
    v = np.prod([eng.wall_pos[2 * a + 1] - eng.wall_pos[2 * a] for a in range(3)])
    return float(np.sum(4 / 3 * math.pi * eng.rad ** 3) / v)


def hooked(eng, stepper, settings):
    inner = real_phase(eng, stepper, settings)

    def on_check(st):
        out = inner(st)
        if out is not None:
            seen.append(phi(eng))
        return out
    return on_check


dc._settling_phase = hooked
stress, first, n = float(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
if len(sys.argv) > 4:
    PROT = {"fixed": PROT["fixed"], **json.loads(sys.argv[4])}
res = {k: [] for k in PROT}
for seed in range(first, first + n):
    p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    line = []
    for name, kw in PROT.items():
        seen.clear()
        r = dem.compress(p, (MAT,), stress, settings=dem.CompressionSettings(settle_local_damping=0.3, **kw))
        res[name].append((seen[0], r.solid_fraction))
        line.append(f"{name} {seen[0]:.4f} -> {r.solid_fraction:.4f} ({r.n_steps})")
    print(f"seed {seed}: " + " | ".join(line), flush=True)
a = np.array(res["fixed"])
print(f"\n{stress:g} Pa, seeds {first}..{first + n - 1}: phi at the settling start, at the end, the settling's rise;"
      " paired difference from the fixed step, mean +- 2 s.e.")
for name, rows in res.items():
    b = np.array(rows)
    rise = b[:, 1] - b[:, 0]
    cells = [f"start {b[:, 0].mean():.4f} end {b[:, 1].mean():.4f} rise {rise.mean():+.4f}"]
    if name != "fixed":
        for col, what in ((0, "start"), (1, "end")):
            d = b[:, col] - a[:, col]
            cells.append(f"d{what} {d.mean():+.4f}+-{2 * d.std(ddof=1) / math.sqrt(n):.4f}")
        d = rise - (a[:, 1] - a[:, 0])
        cells.append(f"drise {d.mean():+.4f}+-{2 * d.std(ddof=1) / math.sqrt(n):.4f}")
    print(f"{name:9s} " + " | ".join(cells))
