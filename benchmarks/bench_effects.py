"""What each optional effect costs, measured through scenes (prints figures, writes results/bench_effects.json).

Every run is a scene mapping validated and run by ``granetc.scene`` (the same path as ``granetc run``):

1. Mechanics: one settled random bed (``--n`` spheres, zhang2011, 100 kPa) is re-run for a fixed number
   of steps (tolerances unreachable, so exactly ``--steps`` steps) with each effect set:
   none, friction, friction + rolling-resistance, friction + gravity, all three. Figure: time per step
   and particle-steps per second, and the ratio to the frictionless run.
2. Thermal: the same bed frozen (its contact forces written with it, so mechanics is skipped) and its
   ETC tensor (3 directions, walls) computed smooth and with ``rough-contact``. Figure: conductance
   and total thermal time, smooth vs rough.
3. Off means absent: a ``pack`` scene never imports ``dem.thermal`` (see
   tests/granetc/test_effect_composition.py); its thermal cost is zero by construction.

Usage: python benchmarks/bench_effects.py [--n 2000] [--steps 2000] [--quick]
The machine is shared while helpers work: figures measured under load are marked so in the JSON.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import dem  # noqa: E402
import dem.io  # noqa: E402

from granetc.scene import run_scene, scene_from_mapping  # noqa: E402

MECH_SETS = [(), ("friction",), ("friction", "rolling-resistance"), ("friction", "gravity"),
             ("friction", "gravity", "rolling-resistance")]


def _scene(data: dict, base: Path):
    return scene_from_mapping(data, name="bench", base_dir=base)


def settle(n: int, tmp: Path) -> tuple[Path, Path, float]:
    """Compress a random bed once; write it without contacts (mechanics re-runs) and with (frozen)."""
    t0 = time.perf_counter()
    s = _scene({"kind": "pack", "effects": ["friction"],
                "packing": {"lattice": "random", "n": n, "diameter": 4e-3, "seed": 1},
                "loading": {"stress": 1e5}, "output": {"dir": str(tmp / "settle"), "png": False, "vtu": False}},
               tmp)
    run_scene(s)
    pk, net, _ = dem.io.load_packing(tmp / "settle" / "packing.npz")
    loose, frozen = tmp / "bed.npz", tmp / "bed_frozen.npz"
    dem.io.save_packing(loose, pk)
    dem.io.save_packing(frozen, pk, net)
    return loose, frozen, time.perf_counter() - t0


def bench_mechanics(bed: Path, n: int, steps: int, tmp: Path) -> list[dict]:
    rows = []
    for eff in MECH_SETS:
        data = {"kind": "pack", "effects": list(eff), "packing": {"lattice": "file", "file": str(bed)},
                "loading": {"stress": 1e5},
                "compression": {"max_steps": steps, "check_interval": steps, "unbalanced_force_tol": 1e-30,
                                "kinetic_energy_tol": 1e-30, "stress_tol": 1e-30},
                "output": {"dir": str(tmp / "mech"), "png": False, "vtu": False, "packing": False}}
        if "gravity" in eff:
            data["compression"]["gravity"] = [0.0, 0.0, -9.81]
        if "rolling-resistance" in eff:
            data["material"] = {"preset": "zhang2011", "rolling_friction": 0.1}
        scene = _scene(data, tmp)
        run_scene(scene)  # warm-up: compiles this effect variant (cached afterwards)
        out = run_scene(scene)
        m = out["mechanics"]
        # the scene's compression seconds (engine set-up included: one list build, small against the steps);
        # the mechanics summary carries no per-stage timings
        t = out["timings"]["compress"]
        row = {"effects": list(eff), "n_particles": n, "steps": m["n_steps"], "s_per_step": t / m["n_steps"],
               "particle_steps_per_s": n * m["n_steps"] / t}
        rows.append(row)
    base = rows[0]["s_per_step"]
    for r in rows:
        r["relative_to_none"] = r["s_per_step"] / base
        print(f"mechanics {'+'.join(r['effects']) or 'none':38s} {r['s_per_step'] * 1e3:8.3f} ms/step "
              f"{r['particle_steps_per_s']:10.3g} particle-steps/s  x{r['relative_to_none']:.2f}")
    return rows


THERMAL_SETS = (("contact-conduction", "wall-conduction"),
                ("contact-conduction", "wall-conduction", "rough-contact"))


def bench_thermal(frozen: Path, tmp: Path, repeats: int = 3, effect_sets=THERMAL_SETS) -> list[dict]:
    """Best of ``repeats`` ETC tensors (3 directions, walls) of the frozen bed, per thermal effect set."""
    rows = []
    for eff in effect_sets:
        data = {"kind": "rve", "effects": list(eff), "packing": {"lattice": "file", "file": str(frozen)},
                "thermal": {"bc": "walls", "directions": "xyz"},
                "output": {"dir": str(tmp / "th"), "png": False, "vtu": False, "packing": False}}
        scene = _scene(data, tmp)
        run_scene(scene)
        best = None
        for _ in range(repeats):
            out = run_scene(scene)
            t = {k.removeprefix("thermal_"): v for k, v in out["timings"].items() if k.startswith("thermal_")}
            if best is None or t["total"] < best["total"]:
                best = dict(t)
        rows.append({"effects": list(eff), "conductance_s": best["conductances"], "thermal_total_s": best["total"],
                     "k_e": out["k_e"]})
        print(f"thermal   {'+'.join(eff):38s} conductances {best['conductances'] * 1e3:7.2f} ms, "
              f"ETC tensor {best['total'] * 1e3:7.1f} ms")
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="spheres in the bed (default 2000)")
    ap.add_argument("--steps", type=int, default=2000, help="mechanics steps per effect set (default 2000)")
    ap.add_argument("--quick", action="store_true", help="n = 500, steps = 500")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "bench_effects.json"))
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.steps = 500, 500
    logging.basicConfig(level=logging.ERROR)
    with tempfile.TemporaryDirectory(prefix="granetc-bench-effects-") as d:
        tmp = Path(d)
        loose, frozen, t_settle = settle(args.n, tmp)
        print(f"settled {args.n} spheres at 100 kPa in {t_settle:.1f} s")
        res = {"n_particles": args.n, "steps": args.steps, "settle_s": t_settle,
               "mechanics": bench_mechanics(loose, args.n, args.steps, tmp),
               "thermal": bench_thermal(frozen, tmp),
               "thermal_off": "pack scenes never import dem.thermal: 0 s, no arrays",
               "machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                           "load_average_1min": os.getloadavg()[0]},
               "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmpf = out.with_name(out.name + ".tmp")
    tmpf.write_text(json.dumps(res, indent=2) + "\n")
    os.replace(tmpf, out)
    print(f"wrote {out} (load average {res['machine']['load_average_1min']:.1f} on {os.cpu_count()} cpus)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
