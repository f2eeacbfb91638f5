"""Pool the seeds of several bench_fire.py JSON files (same stress, disjoint seeds): protocol name maps given as
NAME=name_in_file1,name_in_file2,...; prints the replicate test (diff / 2 s.e. of the spread) and the paired
difference against 'today' for phi, Z, ETC, and the mean steps.
    python benchmarks/results/r7/pool.py A.json B.json -- default=default,default cont0.1=custom2,custom"""
import json
import sys

import numpy as np

i = sys.argv.index("--")
files = [json.load(open(f)) for f in sys.argv[1:i]]
maps = {a.split("=")[0]: a.split("=")[1].split(",") for a in sys.argv[i + 1:]}


def col(names, key):
    return np.concatenate([[r[key] for r in f["rows"][n]] for f, n in zip(files, names)])


ref = ["today"] * len(files)
print(f"{files[0]['stress']:g} Pa, {sum(f['seeds'] for f in files)} seeds; diff / 2 s.e. of the spread "
      "[paired diff +- 2 s.e.]")
for name, names in maps.items():
    cells = []
    for key in ("solid_fraction", "coordination", "etc_mean"):
        a, b = col(ref, key), col(names, key)
        se = np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
        d = b - a
        flag = "" if abs(b.mean() - a.mean()) <= 2 * se else " OUT"
        cells.append(f"{key[:5]} {b.mean() - a.mean():+.4f} / {2 * se:.4f}{flag} [{d.mean():+.4f} +- "
                     f"{2 * d.std(ddof=1) / np.sqrt(d.size):.4f}]")
    print(f"  {name:10s} " + " | ".join(cells) + f" | steps {col(names, 'steps').mean():.0f} (fixed "
          f"{col(ref, 'steps').mean():.0f}), cpu {col(names, 'cpu_s').mean():.2f} s")
