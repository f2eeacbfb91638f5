"""Benchmark: a DEM gas sweep with its (p, T) states sharing one compression per rung, against one ladder each.

Runs one packing (the first branch, one replicate) of the ``[sweep]`` of a sweep scene (default
examples/gas_sweep.toml) three times, side by side, serially in this process:

1. ``shared``: the layout of store version 2 (one job per packing: one compression per rung, one
   heat-network build and solve per (p, T) state);
2. ``per_ladder``: ``run_sweep(..., share_packings=False)``, every (p, T) ladder recompresses the packing
   (the layout before); the tables must be equal (checked: the script fails otherwise);
3. ``vacuum``: the same packing without gas-conduction and without the gas axes (contacts only).

and prints the wall times, the speed-up, and the cost per RVE with and without gas (compression
and thermal parts, from the records' timings). Numba compilation is excluded by a warm-up.

Usage:
    PYTHONPATH=$PWD python benchmarks/bench_gas_ladder.py [--scene examples/gas_sweep.toml] [--out FILE.json]
        [--stress 1000,10000] [--n 200]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dem.effects import MECHANICS_EFFECTS, THERMAL_EFFECTS  # noqa: E402
from upscale.spec import SweepSpec  # noqa: E402
from upscale.store import SweepStore  # noqa: E402
from upscale.sweep import run_sweep  # noqa: E402
from upscale.table import build_table  # noqa: E402


def _spec(scene: Path) -> dict:
    data = tomllib.loads(scene.read_text())
    sw = dict(data["sweep"])
    eff = set(data.get("effects", []))
    sw["mechanics_effects"] = sorted(eff & MECHANICS_EFFECTS)
    sw["thermal_effects"] = sorted(eff & THERMAL_EFFECTS)
    for key in ("compression", "thermal", "gas", "radiation"):
        if key in data:
            sw[key] = data[key]
    if "material" in data:
        sw["material"] = [data["material"]]
    sw["packing"] = sw["packing"][:1]
    sw["replicates"] = 1
    return sw


def _timed(spec: dict, out: Path, **kw) -> tuple[float, list[dict]]:
    t0 = time.perf_counter()
    rep = run_sweep(spec, out, executor="serial", progress=False, **kw)
    dt = time.perf_counter() - t0
    if rep.n_failed:
        raise SystemExit(f"sweep failed: {rep.failures}")
    return dt, SweepStore(out).records()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", type=Path, default=Path(__file__).resolve().parents[1] / "examples/gas_sweep.toml")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--stress", default=None, help="comma-separated stresses (Pa) instead of the scene's")
    ap.add_argument("--n", type=int, default=None, help="particles per RVE instead of the scene's")
    a = ap.parse_args(argv)
    spec = _spec(a.scene)
    if a.stress:
        spec["stress"] = [float(x) for x in a.stress.split(",")]
    if a.n:
        spec["n_particles"] = a.n
    s = SweepSpec.from_mapping(spec)
    n_states = len(s.gas_pressure) * len(s.temperature)
    vac = dict(spec, gas_pressure=[None], temperature=[None],
               thermal_effects=[e for e in spec["thermal_effects"] if e not in ("gas-conduction", "radiation")])
    vac.pop("gas", None)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        run_sweep(dict(spec, stress=spec["stress"][-1:] if isinstance(spec["stress"], list) else spec["stress"],
                       gas_pressure=[s.gas_pressure[0]], temperature=[s.temperature[0]]),
                  tmp / "warm", executor="serial", progress=False)
        warm = time.perf_counter() - t0
        load0 = os.getloadavg()
        t_sh, rec_sh = _timed(spec, tmp / "shared")
        t_pl, rec_pl = _timed(spec, tmp / "per_ladder", share_packings=False)
        t_vac, rec_vac = _timed(vac, tmp / "vacuum")
        load1 = os.getloadavg()
        same = build_table(tmp / "shared").data_equal(build_table(tmp / "per_ladder"))

    def per_rve(recs):
        return {"compress_s": float(np.mean([r["timings"]["compress"] for r in recs])),
                "thermal_s": float(np.mean([r["timings"]["thermal"] for r in recs])),
                "n_rves": len(recs)}

    res = {"scene": str(a.scene), "n_particles": s.n_particles, "stress": list(s.stress), "n_states": n_states,
           "warmup_s": warm, "shared_s": t_sh, "per_ladder_s": t_pl, "vacuum_s": t_vac,
           "speedup": t_pl / t_sh, "tables_equal": bool(same),
           "per_rve": {"shared": per_rve(rec_sh), "per_ladder": per_rve(rec_pl), "vacuum": per_rve(rec_vac)},
           "loadavg_before": load0, "loadavg_after": load1}
    print(json.dumps(res, indent=1))
    if a.out:
        a.out.write_text(json.dumps(res, indent=1) + "\n")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
