"""Run the shipped examples and record their key figures: benchmarks/results/examples.json.

    python tools/run_examples.py                 # every example (several minutes on 2 cores)
    python tools/run_examples.py chain default   # some of them (the others keep their recorded figures)
    python tools/make_docs_tables.py             # then rewrite the examples table in docs/scenes.md

The table in docs/scenes.md is rendered from that JSON (tests/granetc/test_docs_tables.py checks it), and a
slow test re-runs the quick examples and compares their figures with the JSON (tests/granetc/test_examples.py),
so the docs cannot drift from what the examples compute.
"""
from __future__ import annotations

import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "examples.json"
ORDER = ("default", "chain", "table2", "random_rve", "sweep", "bed_reactor", "compare")


def _eig(s):
    return [round(v, 4) for v in sorted(s["thermal"]["etc_eigenvalues"])]


def figures(name: str, s: dict, out: Path) -> dict:
    """The key figures of one example's summary (what the docs table shows)."""
    if name in ("default", "random_rve"):
        return {"eigenvalues_W_mK": _eig(s), "asymmetry": float(f"{s['thermal']['etc_asymmetry']:.2g}"),
                "n_particles": s["mechanics"]["n_particles"]}
    if name == "chain":
        jumps = s["rough_pair_jumps"]
        return {"rough_jump_K": round(max(jumps.values()), 4), "max_smooth_jump_K": round(s["max_smooth_jump"], 4)}
    if name == "table2":
        return {c["name"]: round(c["k_e"]["x"], 4) for c in s["cases"]}
    if name == "sweep":
        law = json.loads((out / s["law"]["file"]).read_text())
        return {"form": law["form"], "m": [round(p["m"], 4) for p in law["params"]],
                "C": [float(f"{p['C']:.4g}") for p in law["params"]]}
    if name == "bed_reactor":
        b = s["bed"]
        return {"T_min_K": round(b["min_T"], 2), "T_max_K": round(b["max_T"], 2),
                "energy_balance_error": float(f"{b['energy_balance_error']:.1g}")}
    if name == "compare":
        e, t = s["heat_flow_relative_error"], s["time_s"]
        return {"heat_flow_error_with_alpha_w": round(e["with_alpha_w"], 3),
                "heat_flow_error_without_alpha_w": round(e["without_alpha_w"], 3),
                "profile_within_spread_with_alpha_w": round(s["profile_fraction_within_spread"]["with_alpha_w"], 2),
                "dem_only_s": round(t["dem_only"], 1), "law_s": round(t["law"], 1),
                "multiscale_per_bed_s": round(t["multiscale_per_bed"], 1)}
    raise ValueError(f"unknown example {name!r}")


def run(name: str) -> dict:
    from granetc.scene import load_scene, run_scene

    with tempfile.TemporaryDirectory() as tmp:
        scene = load_scene(ROOT / "examples" / f"{name}.toml", [f"output.dir={json.dumps(tmp)}"]
                           if name != "bed_reactor" else [f"output.directory={json.dumps(tmp)}"])
        t0 = time.perf_counter()
        s = run_scene(scene, progress=False)
        seconds = round(time.perf_counter() - t0, 1)
        return {"figures": figures(name, s, Path(tmp)), "seconds": seconds}


def main(argv: list[str]) -> int:
    names = argv or list(ORDER)
    bad = set(names) - set(ORDER)
    if bad:
        print(f"unknown example(s): {', '.join(sorted(bad))}; examples: {', '.join(ORDER)}", file=sys.stderr)
        return 2
    data = json.loads(RESULTS.read_text()) if RESULTS.is_file() else {"examples": {}}
    for name in names:
        print(f"running {name} ...", file=sys.stderr, flush=True)
        data["examples"][name] = run(name)
    data["machine"] = {"cpus": os.cpu_count(), "python": platform.python_version(),
                       "load_1min": round(os.getloadavg()[0], 1), "date": time.strftime("%Y-%m-%d")}
    data["examples"] = {k: data["examples"][k] for k in ORDER if k in data["examples"]}
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n")
    print(f"wrote {RESULTS.relative_to(ROOT)}", file=sys.stderr)
    return 0


def render(data: dict) -> str:
    """The Markdown table of docs/scenes.md from examples.json."""
    m = data.get("machine", {})
    rows = ["| example | key figures (from the run) | time (s) |", "|---|---|---|"]
    for name, r in data["examples"].items():
        figs = "; ".join(f"{k} {json.dumps(v)}" for k, v in r["figures"].items())
        rows.append(f"| `examples/{name}.toml` | {figs} | {r['seconds']} |")
    rows.append("")
    rows.append(f"Recorded by `python tools/run_examples.py` on {m.get('date')} ({m.get('cpus')} cores, load "
                f"{m.get('load_1min')} at the end); times include Numba compiles when the cache was cold.")
    return "\n".join(rows) + "\n"


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
