"""Benchmark: ETC tensor of an 18,112-sphere assembly, steady sparse solve vs explicit Eq. (8) integration.

Also: how k_e converges with the border thickness and the RVE size.

Without ``--packing FILE`` the assembly is a STAND-IN: a random geometric graph of 18,112 spheres (d = 6 mm,
std 0.25 d, mean coordination ~7, gamma-distributed contact forces) from ``dem.thermal.testing.random_network``.
``--packing FILE`` (a packing .npz with contacts) uses a real one, e.g. the paper's assembly from
``granetc pack --random 18112 --diameter 6e-3 --stress 1e5 --seed 1 --out p18k.npz`` (~3 min).

Usage:
    PYTHONPATH=$PWD /usr/bin/python3 benchmarks/bench_thermal.py [--quick] [--out FILE.json]
    PYTHONPATH=$PWD /usr/bin/python3 benchmarks/bench_thermal.py --compare-tree DIR [--compare-packing FILE ...]

``--compare-tree DIR`` times ``compute_etc`` stage by stage (steady, rough, xyz, walls and border or
``--compare-bc``; contacts, conductances, assembly, preconditioner, solves, averages, total and CPU) for
this tree and for the tree at DIR (a directory holding another version's ``dem`` package, e.g. from
``git archive main dem | tar -x -C DIR``), each in its own subprocess, alternating, and prints the
after/before ratios (minimum over repeats and rounds).

Figures are printed and written as JSON; they are measurements, never asserted.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import dem  # noqa: E402
from dem.thermal import ThermalSettings, compute_etc  # noqa: E402
from dem.thermal.boundary import BOUNDARY_MODES  # noqa: E402
from dem.thermal.solver import LINEAR_SOLVERS  # noqa: E402
from dem.thermal.testing import random_network  # noqa: E402


def _assembly(args):
    if args.packing:
        pk, net, _ = dem.io.load_packing(args.packing)
        if net is None:
            raise SystemExit(f"{args.packing} has no contacts; make it with 'granetc pack ... --stress'")
        return pk, net, f"file {args.packing}"
    pk, net = random_network(args.n, diameter=6e-3, std=0.25, coordination=7.0, mean_force=3.6, seed=args.seed)
    return pk, net, "stand-in random geometric graph (dem.thermal.testing.random_network)"


def bench_steady_vs_explicit(args, mat):
    pk, net, source = _assembly(args)
    print(f"assembly: {pk.n} spheres, {net.n_contacts} contacts, {net.n_wall_contacts} wall contacts; {source}")
    # warm up the JIT (compile/cache load) on a tiny network so it is not timed
    wp, wn = random_network(200, seed=1)
    compute_etc(wp, wn, mat, ThermalSettings(directions="x", solver="explicit", max_steps=10))
    compute_etc(wp, wn, mat, ThermalSettings(directions="xyz", linear_solver="cg"))
    out = {"n_particles": pk.n, "n_contacts": net.n_contacts, "source": source, "bc": args.bc,
           "linear_solver": args.linear_solver}
    # the contacts stage of an RVE from its positions alone (a sweep gets them from its compression)
    dem.detect_contacts(wp, (mat,))  # JIT warm-up
    t = time.perf_counter()
    dem.detect_contacts(pk, (mat,))
    t_contacts = time.perf_counter() - t
    st = ThermalSettings(bc=args.bc, directions=args.directions, zeta=1e-4, linear_solver=args.linear_solver)
    t_steady = float("inf")
    for _ in range(args.steady_repeats):  # the best of a few (the machine is shared)
        t = time.perf_counter()
        r = compute_etc(pk, net, mat, st)
        if time.perf_counter() - t < t_steady:
            t_steady, steady = time.perf_counter() - t, r
    print(f"contacts (dem.detect_contacts on the positions): {t_contacts:.3f} s")
    print(f"steady ({args.bc}, {args.directions}, {steady.solver}, iterations {dict(steady.iterations)}): "
          f"{t_steady:.3f} s  timings {dict(steady.timings)}")
    print(f"  k_e {dict(steady.k_e)}  eigenvalues {steady.eigenvalues}  floating {steady.n_floating}")
    out["contacts_detect_seconds"] = t_contacts
    out["steady"] = {"seconds": t_steady, "k_e": dict(steady.k_e), "eigenvalues": steady.eigenvalues.tolist(),
                     "timings": dict(steady.timings), "iterations": dict(steady.iterations),
                     "solver": steady.solver}
    if args.no_explicit:
        return out
    t = time.perf_counter()
    expl = compute_etc(pk, net, mat, st.replace(solver="explicit", explicit_initial=args.explicit_initial))
    t_expl = time.perf_counter() - t
    steps = {k: d.transient.steps for k, d in expl.directions.items()}
    conv = {k: d.transient.converged for k, d in expl.directions.items()}
    rel = {k: abs(expl.k_e[k] - steady.k_e[k]) / abs(steady.k_e[k]) for k in steady.k_e}
    print(f"explicit to zeta = 1e-4 ({args.explicit_initial} start): {t_expl:.1f} s, steps {steps}, converged {conv}")
    print(f"  dt {next(iter(expl.directions.values())).transient.dt:.4g} s, |k_e explicit - steady| / k_e {rel}")
    print(f"  ratio explicit / steady = {t_expl / t_steady:.0f}x")
    out["explicit"] = {"seconds": t_expl, "steps": steps, "converged": conv, "k_e": dict(expl.k_e),
                       "k_e_rel_diff": rel, "initial": args.explicit_initial}
    out["ratio_explicit_over_steady"] = t_expl / t_steady
    return out


def bench_border_convergence(args, mat):
    """k_e (mean eigenvalue) against border thickness and RVE size, border vs walls."""
    res = {"thickness": [], "size": []}
    n_big = 4000 if args.quick else 16000
    seeds = (0, 1) if args.quick else (0, 1, 2)
    print(f"border thickness (jittered FCC stand-in, ~{n_big} spheres, {len(seeds)} seeds):")
    nets = [random_network(n_big, seed=s, jitter=0.2, coordination=8.0, force_shape=4.0) for s in seeds]
    dmean = 4e-3
    for mult in (0.5, 1.0, 1.5, 2.0, 3.0, 4.0):
        ks = []
        for pk, net in nets:
            r = compute_etc(pk, net, mat, ThermalSettings(bc="border", border_thickness=mult * dmean, directions="xyz"))
            ks.append(float(np.mean(r.eigenvalues)))
        print(f"  {mult:4.1f} d: k = {np.mean(ks):.4f} +- {np.std(ks):.4f} W/m/K")
        res["thickness"].append({"thickness_d": mult, "k_mean": float(np.mean(ks)), "k_std": float(np.std(ks))})
    print("RVE size (border 2 d vs walls):")
    for n in ((500, 2000, 4000) if args.quick else (500, 2000, 8000, 16000)):
        kb, kw = [], []
        for s in seeds:
            pk, net = random_network(n, seed=s, jitter=0.2, coordination=8.0, force_shape=4.0)
            kb.append(float(np.mean(compute_etc(pk, net, mat, ThermalSettings(
                bc="border", border_thickness=2 * dmean, directions="xyz")).eigenvalues)))
            kw.append(float(np.mean(compute_etc(pk, net, mat, ThermalSettings(directions="xyz")).eigenvalues)))
        print(f"  N = {pk.n:6d}: border k = {np.mean(kb):.4f} +- {np.std(kb):.4f}, "
              f"walls k = {np.mean(kw):.4f} +- {np.std(kw):.4f} W/m/K")
        res["size"].append({"n": pk.n, "border_mean": float(np.mean(kb)), "border_std": float(np.std(kb)),
                            "walls_mean": float(np.mean(kw)), "walls_std": float(np.std(kw))})
    return res


_STAGE_SNIPPET = r"""
import json, sys, time
import dem
from dem.thermal import ThermalSettings, compute_etc
from dem.thermal.testing import random_network
spec = json.loads(sys.argv[1])
out = {"dem": dem.__file__}
for case in spec["cases"]:
    if case["kind"] == "file":
        pk, net, mats = dem.io.load_packing(case["path"])
    else:
        pk, net = random_network(case["n"], diameter=6e-3, std=0.25, coordination=7.0, mean_force=3.6, seed=0)
        mats = dem.get_material("zhang2011")
    for bc in spec["bcs"]:
        st = ThermalSettings(bc=bc, directions="xyz")
        best = None
        for rep in range(spec["repeats"] + 1):  # the first run loads the JIT cache
            c = time.process_time()
            t = time.perf_counter()
            r = compute_etc(pk, net, mats, st, effects={"contact-conduction", "rough-contact"})
            dt = time.perf_counter() - t
            cpu = time.process_time() - c
            if rep and (best is None or dt < best["total"]):
                best = {**{k: float(v) for k, v in r.timings.items()}, "total": dt, "cpu": cpu,
                        "k_e": dict(r.k_e), "solver": r.solver, "n": pk.n,
                        "iterations": dict(getattr(r, "iterations", {}))}
        out[case["name"] + "/" + bc] = best
print(json.dumps(out))
"""

#: stage names of older trees -> today's (their "solve" also held the flows, now in "averages")
_OLD_STAGES = {"conductance": "conductances", "assemble": "assembly"}
_STAGES = ("contacts", "conductances", "assembly", "preconditioner", "solves", "averages")


def bench_compare_trees(args) -> dict:
    """Stage timings of this tree against the tree at ``args.compare_tree``, interleaved (each child runs
    in its tree, since ``python -c`` puts the working directory first on sys.path)."""
    import subprocess

    here = str(Path(__file__).resolve().parents[1])
    cases = [{"kind": "file", "name": "compressed_500",
              "path": str(Path(here) / "tests/dem/thermal/data/compressed_500.npz")}]
    cases += [{"kind": "file", "name": Path(f).stem, "path": str(Path(f).resolve())} for f in args.compare_packing]
    if args.compare_standin:
        cases.append({"kind": "standin", "name": f"standin_{args.n}", "n": args.n})
    spec = json.dumps({"cases": cases, "repeats": args.compare_repeats, "bcs": args.compare_bc})
    trees = {"before": str(Path(args.compare_tree).resolve()), "after": here}
    runs = {k: [] for k in trees}
    for _ in range(args.compare_rounds):
        for name, tree in trees.items():
            env = dict(os.environ, PYTHONPATH=tree, MPLBACKEND="Agg")
            o = subprocess.run([sys.executable, "-c", _STAGE_SNIPPET, spec], env=env, cwd=tree, capture_output=True,
                               text=True, check=True)
            runs[name].append(json.loads(o.stdout.strip().splitlines()[-1]))
    print("before:", runs["before"][0]["dem"], " after:", runs["after"][0]["dem"])
    print(f"{'case':28s} {'stage':16s} {'before s':>10s} {'after s':>10s} {'after/before':>12s}")
    table = {}

    def stages(rec):  # today's names; an older tree's "solve" covers preconditioner + solves (+ flows)
        st = {_OLD_STAGES.get(k, k): v for k, v in rec.items() if isinstance(v, float)}
        st["solve+averages"] = sum(st.get(k, 0.0) for k in ("solve", "preconditioner", "solves", "averages"))
        return st

    for key in (k for k in runs["before"][0] if k != "dem"):
        row = {}
        sb = [stages(r[key]) for r in runs["before"]]
        sa = [stages(r[key]) for r in runs["after"]]
        names = [k for k in ("total", "cpu", *_STAGES, "solve", "solve+averages") if k in sb[0] or k in sa[0]]
        for stage in names:
            b = min(r[stage] for r in sb) if stage in sb[0] else None
            a = min(r[stage] for r in sa) if stage in sa[0] else None
            ratio = a / b if a is not None and b else None
            row[stage] = {"before": b, "after": a, "ratio": ratio}
            fmt = lambda v, w=10: f"{v:{w}.4f}" if v is not None else f"{'-':>{w}s}"  # noqa: E731
            print(f"{key:28s} {stage:16s} {fmt(b)} {fmt(a)} {fmt(ratio, 12)}")
        kb, ka = runs["before"][0][key]["k_e"], runs["after"][0][key]["k_e"]
        row["k_e_rel_diff"] = max(abs(ka[d] - kb[d]) / abs(kb[d]) for d in kb)
        row["solver"] = {"before": runs["before"][0][key]["solver"], "after": runs["after"][0][key]["solver"]}
        row["iterations"] = {"before": runs["before"][0][key].get("iterations"),
                             "after": runs["after"][0][key].get("iterations")}
        print(f"{'':28s} max |k_e after - before| / k_e = {row['k_e_rel_diff']:.1e}; solver "
              f"{row['solver']['before']} -> {row['solver']['after']}, iterations {row['iterations']['after']} "
              f"({runs['after'][0][key]['n']} spheres)")
        table[key] = row
    return {"before": trees["before"], "after": trees["after"], "rounds": args.compare_rounds,
            "repeats": args.compare_repeats, "stages": table}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=18112, help="spheres in the stand-in assembly (default: %(default)d)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--packing", help="packing .npz with contacts instead of the stand-in")
    p.add_argument("--bc", choices=tuple(BOUNDARY_MODES), default="walls", help="the paper uses walls (default)")
    p.add_argument("--directions", default="xyz")
    p.add_argument("--explicit-initial", choices=("uniform", "linear"), default="uniform",
                   help="uniform = the paper's procedure (default)")
    p.add_argument("--linear-solver", choices=LINEAR_SOLVERS, default="auto")
    p.add_argument("--steady-repeats", type=int, default=5, help="steady runs, the fastest reported")
    p.add_argument("--no-explicit", action="store_true", help="skip the (minutes-long) explicit run")
    p.add_argument("--quick", action="store_true", help="smaller convergence study")
    p.add_argument("--no-convergence", action="store_true", help="skip the border/size convergence study")
    p.add_argument("--out", default="benchmarks/results/bench_thermal.json")
    p.add_argument("--compare-tree", metavar="DIR",
                   help="only compare compute_etc stage timings of this tree against the dem package under DIR")
    p.add_argument("--compare-packing", action="append", default=[], metavar="FILE",
                   help="extra packing .npz (with contacts) for --compare-tree; repeatable")
    p.add_argument("--compare-bc", action="append", choices=tuple(BOUNDARY_MODES), default=None,
                   help="boundary modes for --compare-tree; repeatable [default: walls and border]")
    p.add_argument("--compare-standin", action=argparse.BooleanOptionalAction, default=True,
                   help="include the --n random_network stand-in in --compare-tree [default: yes]")
    p.add_argument("--compare-rounds", type=int, default=3)
    p.add_argument("--compare-repeats", type=int, default=6)
    args = p.parse_args(argv)
    args.compare_bc = args.compare_bc or ["walls", "border"]
    mat = dem.get_material("zhang2011")
    out = {"machine": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version(),
           "note": "measured on a shared machine; re-measure on an idle one"}
    if args.compare_tree:
        out["compare_trees"] = bench_compare_trees(args)
    else:
        out["steady_vs_explicit"] = bench_steady_vs_explicit(args, mat)
        if not args.no_convergence:
            out["border_convergence"] = bench_border_convergence(args, mat)
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(out, indent=2))
    os.replace(tmp, path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
