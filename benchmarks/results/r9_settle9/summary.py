"""The replicate test of round 9's candidates against the fixed step (diff / 2 s.e. of the spread [paired diff +-
2 s.e.]) and their steps against round 8's default (the "new" rows of benchmarks/results/r8_protocol8/exp4_new_*,
exp5_new_*, the same seeds), per stress, pooling the seed files.

    python benchmarks/results/r9_settle9/summary.py PREFIX [PROTOCOL ...]
    (PREFIX: benchmarks/results/r9_settle9/exp1 reads exp1_1e4_s0.json, exp1_1e4_s10.json, exp1_1e5.json, ...)
"""
import json
import sys
from pathlib import Path

import numpy as np

R8 = Path(__file__).resolve().parents[1] / "r8_protocol8"
SETS = {"10 kPa, 20 seeds": (["1e4_s0", "1e4_s10"], ["exp5_new_1e4_s0", "exp5_new_1e4_s10"]),
        "100 kPa": (["1e5"], ["exp4_new_1e5"]), "1 MPa": (["1e6"], ["exp4_new_1e6"]),
        "10 MPa": (["1e7"], ["exp4_new_1e7"])}
prefix = sys.argv[1]
only = sys.argv[2:]


def col(files, name, key):
    return np.concatenate([[r[key] for r in f["rows"][name]] for f in files]).astype(float)


for label, (mine, r8) in SETS.items():
    paths = [Path(f"{prefix}_{m}.json") for m in mine]
    if not all(p.exists() for p in paths):
        continue
    files = [json.loads(p.read_text()) for p in paths]
    r8f = [json.loads((R8 / f"{m}.json").read_text()) for m in r8]
    # round 8's rows of the same seeds (a file of this round may hold the first seeds only)
    steps8 = np.concatenate([[r["steps"] for r in g["rows"]["new"][:f["seeds"]]] for g, f in zip(r8f, files)])
    print(f"{label}: fixed step {col(files, 'today', 'steps').mean():.0f} steps, round 8 default "
          f"{steps8.mean():.0f}; diff / 2 s.e. [paired diff +- 2 s.e.] against the fixed step")
    names = [n for n in files[0]["rows"] if n != "today" and (not only or n in only)]
    for name in names:
        cells = []
        for key in ("solid_fraction", "coordination", "etc_mean"):
            a, b = col(files, "today", key), col(files, name, key)
            se = np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
            d = b - a
            flag = "" if abs(b.mean() - a.mean()) <= 2 * se else " OUT"
            cells.append(f"{key[:5]} {b.mean() - a.mean():+.4f} / {2 * se:.4f}{flag} [{d.mean():+.4f} +- "
                         f"{2 * d.std(ddof=1) / np.sqrt(d.size):.4f}]")
        st = col(files, name, "steps")
        conv = int(sum(r["converged"] for f in files for r in f["rows"][name]))
        print(f"  {name:16s} " + " | ".join(cells) + f" | steps {st.mean():.0f} ({st.mean() / steps8.mean():.3f}x "
              f"round 8), static {conv}/{st.size}, cpu {col(files, name, 'cpu_s').mean():.2f} s")
