"""Paired differences (same seeds) between the protocols of bench_fire.py JSON files: mean +- 2 s.e. of the
per-seed difference of phi, Z, ETC, against a reference protocol.
    python benchmarks/results/r7/paired.py FILE.json [REF]"""
import json
import sys

import numpy as np

d = json.load(open(sys.argv[1]))
rows = d["rows"]
refs = [sys.argv[2]] if len(sys.argv) > 2 else ["today"]
names = list(rows)
print(f"{sys.argv[1]}: {d['n']} spheres, {d['stress']:g} Pa, {d['seeds']} seeds; custom = {d.get('custom')}")
for ref in refs:
    for n in names:
        if n == ref:
            continue
        cells = []
        for k in ("solid_fraction", "coordination", "etc_mean"):
            a = np.array([r[k] for r in rows[ref]])
            b = np.array([r[k] for r in rows[n]])
            dd = b - a
            se2 = 2 * dd.std(ddof=1) / np.sqrt(dd.size)
            un2 = 2 * np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
            cells.append(f"{k[:5]} {dd.mean():+.4f} (paired 2se {se2:.4f}, spread 2se {un2:.4f})")
        st = np.mean([r["steps"] for r in rows[n]])
        print(f"  {n:12s} - {ref:12s} " + " | ".join(cells) + f" | steps {st:.0f}")
