"""Summarise trace_ramp.py logs ("seed S name ... settle start ... phi X final Y steps N"): per protocol the mean
+- std of phi at the settling start and at the end, and the paired difference (+- 2 s.e.) against REF.

    python benchmarks/results/r8_protocol8/summarise.py REF LOG [LOG ...]
"""
import re
import sys

import numpy as np

ref = sys.argv[1]
rows = {}
pat = re.compile(r"seed (\d+) (\S+)\s+ramp end step\s+(\d+) t ([\d.]+) ms phi ([\d.]+) \| settle start step\s+(\d+) "
                 r"t ([\d.]+) ms phi ([\d.]+)(?: final ([\d.]+) steps (\d+) t ([\d.]+) ms)?")
for f in sys.argv[2:]:
    for line in open(f):
        m = pat.search(line)
        if m:
            g = m.groups()
            rows.setdefault(g[1], {})[int(g[0])] = [float(x) if x is not None else np.nan for x in
                                                     (g[7], g[8], g[9], g[6], g[5])]
seeds = sorted(set.intersection(*(set(v) for v in rows.values())))
print(f"{len(seeds)} seeds: {seeds[0]}..{seeds[-1]}; paired against {ref}")
a = np.array([rows[ref][s] for s in seeds])
for name, r in rows.items():
    b = np.array([r[s] for s in seeds])
    out = []
    for k, lab in ((0, "phi settle-start"), (1, "phi final"), (2, "steps"), (3, "t_settle ms")):
        d = b[:, k] - a[:, k]
        se = np.sqrt(a[:, k].var(ddof=1) / len(seeds) + b[:, k].var(ddof=1) / len(seeds))
        out.append(f"{lab} {b[:, k].mean():.4f} +- {b[:, k].std(ddof=1):.4f} [diff {d.mean():+.4f} / 2se {2*se:.4f}; "
                   f"paired {d.mean():+.4f} +- {2*d.std(ddof=1)/np.sqrt(len(seeds)):.4f}]" if k < 2 else
                   f"{lab} {b[:, k].mean():.5g}")
    print(f"{name:12s} " + " | ".join(out))
