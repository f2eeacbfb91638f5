"""Run every benchmark with short settings (``make bench``); each writes JSON to benchmarks/results/.

The full studies take their own options: see ``python benchmarks/bench_X.py --help``.
"""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
QUICK = {
    "bench_dem.py": ["--quick"],
    "bench_thermal.py": ["--quick"],
    "bench_effects.py": ["--quick"],
    "bench_upscale.py": ["--budget", "300"],
    "bench_continuum.py": ["--sizes", "1e4", "1e5", "--ranks", "1", "2"],
}


def main() -> int:
    failed = []
    for name, args in QUICK.items():
        print(f"== {name} {' '.join(args)}", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call([sys.executable, str(HERE / name), *args], cwd=HERE.parent)
        print(f"== {name}: exit {rc}, {time.perf_counter() - t0:.0f} s", flush=True)
        if rc:
            failed.append(name)
    if failed:
        print("failed: " + ", ".join(failed), file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
