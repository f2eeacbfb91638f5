"""Table of compare_seeds_*.json: per mutation, over the law seeds, the criteria's values."""
import json
import sys
from collections import defaultdict

import numpy as np

for f in sys.argv[1:]:
    rows = json.load(open(f))
    by = defaultdict(list)
    for r in rows:
        by[r.get("mutation", str(r.get("factor")))].append(r)
    print(f)
    print("mutation | bulk misses per seed (of 6) | mean q err seeds 2-4 | q err range | chi2_bulk p min | "
          "chi2 (all 10) p min | fine_fraction min")
    for m, rs in by.items():
        miss = [round(6 * (1 - r["bulk_fraction"])) for r in rs]
        q = [r["heat_flow_error"] for r in rs]
        q24 = np.mean([r["heat_flow_error"] for r in rs if r["seed"] in (2, 3, 4)])
        print(f"{m} | {miss} | {q24:+.4f} | {min(q):+.3f}..{max(q):+.3f} | "
              f"{min(r['chi2_bulk']['p_value'] for r in rs):.4f} (chi2 {max(r['chi2_bulk']['chi2'] for r in rs):.1f}) | "
              f"{min(r['chi2']['p_value'] for r in rs):.4f} | {min(r['fine_fraction'] for r in rs):.2f}")
