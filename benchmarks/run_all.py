"""Run every benchmark with short settings (``make bench``) and write one JSON of all their figures.

    python benchmarks/run_all.py [--out FILE.json] [--only bench_dem.py ...] [--compare OLD.json]
    python benchmarks/run_all.py --compare OLD.json --against NEW.json     # compare two files, run nothing

Each benchmark writes its own JSON (to a temporary file here); the combined file (default
``benchmarks/results/bench_all.json``) holds them under their names with the machine, the git
revision and the load average before and after. ``--compare OLD.json`` prints, for every timing
(a number under a key naming seconds or a rate), new / old; for rates (``*_per_s``, throughput)
a ratio > 1 is better, for seconds a ratio < 1. On a shared machine only ratios measured side by
side mean much; the load averages are in both files. The full studies take their own options:
see ``python benchmarks/bench_X.py --help``.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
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
#: key fragments that mark a timing (seconds: lower is better) or a rate (higher is better)
SECONDS = ("seconds", "wall", "time", "total", "solve", "compress", "assemble", "assembly", "preconditioner",
           "conductance", "averages", "setup", "neighbour_lists", "_s")
RATES = ("per_s", "per_min", "per_cpu", "throughput", "rves_per")


def _kind(key: str) -> str | None:
    k = key.lower()
    if any(r in k for r in RATES):
        return "rate"
    if any(k.endswith(s) or k.startswith(s) or f"_{s}" in k for s in SECONDS):
        return "seconds"
    return None


def timings(tree, prefix="") -> dict[str, tuple[float, str]]:
    """Flatten a JSON tree to {path: (value, 'seconds'|'rate')} for the numeric leaves that are timings."""
    out: dict[str, tuple[float, str]] = {}
    if isinstance(tree, dict):
        for k, v in tree.items():
            path = f"{prefix}/{k}" if prefix else str(k)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                kind = _kind(str(k))
                if kind and v > 0:
                    out[path] = (float(v), kind)
            else:
                out.update(timings(v, path))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            label = i
            if isinstance(v, dict):  # label rows by their size where they have one
                parts = [f"{key}={v[key]}" for key in ("n_particles", "n", "case", "name", "dofs", "threads", "ranks")
                         if key in v and not isinstance(v[key], (dict, list))]
                label = ",".join(parts) if parts else i
            out.update(timings(v, f"{prefix}[{label}]"))
    return out


def compare(old: dict, new: dict) -> list[tuple[str, float, float, float, str]]:
    """Rows (path, old, new, new/old, kind) for the timings present in both."""
    a, b = timings(old.get("benchmarks", old)), timings(new.get("benchmarks", new))
    return [(k, a[k][0], b[k][0], b[k][0] / a[k][0], a[k][1]) for k in a if k in b]


def print_compare(old: dict, new: dict) -> None:
    rows = compare(old, new)
    print(f"load average: old {old.get('load_average')} -> {old.get('load_average_end')}, "
          f"new {new.get('load_average')} -> {new.get('load_average_end')}")
    print(f"{'figure':70s} {'old':>11s} {'new':>11s} {'new/old':>8s}")
    for path, o, n, r, kind in rows:
        better = (r < 1) if kind == "seconds" else (r > 1)
        print(f"{path[:70]:70s} {o:11.4g} {n:11.4g} {r:8.3f} {'(better)' if better and abs(r - 1) > 0.05 else ''}")
    if not rows:
        print("no timing appears in both files")


def _git_rev() -> str | None:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=HERE.parent, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(HERE / "results" / "bench_all.json"))
    ap.add_argument("--only", nargs="+", choices=tuple(QUICK), help="run only these benchmarks")
    ap.add_argument("--compare", metavar="OLD.json", help="print new/old ratios of every timing against this file")
    ap.add_argument("--against", metavar="NEW.json", help="with --compare: compare this file instead of running")
    args = ap.parse_args(argv)
    if args.against:
        if not args.compare:
            ap.error("--against needs --compare OLD.json")
        print_compare(json.loads(Path(args.compare).read_text()), json.loads(Path(args.against).read_text()))
        return 0
    res = {"date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "machine": platform.platform(),
           "processor": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
           "python": platform.python_version(), "git": _git_rev(), "load_average": os.getloadavg(),
           "benchmarks": {}, "exit_codes": {}}
    failed = []
    with tempfile.TemporaryDirectory(prefix="bench_all_") as tmp:
        for name, extra in QUICK.items():
            if args.only and name not in args.only:
                continue
            out = Path(tmp) / (Path(name).stem + ".json")
            print(f"== {name} {' '.join(extra)}", flush=True)
            t0 = time.perf_counter()
            rc = subprocess.call([sys.executable, str(HERE / name), *extra, "--out", str(out)], cwd=HERE.parent)
            wall = time.perf_counter() - t0
            print(f"== {name}: exit {rc}, {wall:.0f} s", flush=True)
            res["exit_codes"][name] = rc
            entry = json.loads(out.read_text()) if out.exists() else {}
            entry["benchmark_wall_seconds"] = wall
            res["benchmarks"][Path(name).stem] = entry
            if rc:
                failed.append(name)
    res["load_average_end"] = os.getloadavg()
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmpf = path.with_suffix(".tmp")
    tmpf.write_text(json.dumps(res, indent=1) + "\n")
    os.replace(tmpf, path)
    print(f"wrote {path}")
    if args.compare:
        print_compare(json.loads(Path(args.compare).read_text()), res)
    if failed:
        print("failed: " + ", ".join(failed), file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
