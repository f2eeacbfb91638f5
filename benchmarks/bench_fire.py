"""Static packings sooner: today's protocol against faster ones (FIRE from the start, FIRE for the final
settling only) on replicates.

For each seed, the same loose packing (``dem.random_loose``, d = 6 mm, std 0.25 d, solid fraction 0.35)
is compressed to the target stress with walls by every protocol, each to the same static criteria;
then the steady ETC tensor (border mode, xyz) of each final state. Prints, per protocol, a table of
mean +- std over the seeds of solid fraction, coordination number, mean ETC eigenvalue, steps, wall and
CPU seconds, and whether each mean lies within the replicate spread (2 standard errors of the
difference) of today's protocol; the protocols alternate per seed, so the time ratios are side by side.

    PYTHONPATH=$PWD python benchmarks/bench_fire.py [--n 500] [--seeds 10] [--stress 1e5]
                    [--protocols fire fire-settle] [--out FILE.json]
    PYTHONPATH=$PWD python benchmarks/bench_fire.py --trace 0 --protocols dt2 [--plot docs/img/settling_trace.png]

``--trace SEED`` instead records what the steps do on one seed (contacts, unbalanced-force ratio,
kinetic-energy ratio, stress error at every check) for today's protocol and the given ones, and plots them.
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

MAT = dem.get_material("zhang2011")
#: round 10's masses and contact-limit stiffness (the real ones; the stored normal force's), part of every protocol
#: before round 11
R10 = dict(mass_scaling_radius_factor=None, contact_limit_stiffness=None)
#: the settling cap off: cap and contact fraction the same in every phase (the default before round 7), the ramp's
#: cap too (the Rayleigh-based step in the ramp is the default since round 8)
NO_SETTLE = dict(settle_max_time_step_factor=None, settle_contact_time_step_factor=None, ramp_max_time_step_factor=None,
                 spin_time_step_limit=None, **R10)
#: round 7's default: the settling cap, the ramp at the approach's cap (no spin limit: round 9's default)
R7 = dict(settle_max_time_step_factor=3.0, settle_contact_time_step_factor=0.6, ramp_max_time_step_factor=None,
          spin_time_step_limit=None, **R10)
#: round 8's default: round 9's without the spin limit in the settling
R8 = dict(spin_time_step_limit=None, **R10)
#: round 9's default: the spin limit once the settling has stalled by round 9's rule (no new all-time lowest)
R9 = dict(spin_time_step_limit="stall", spin_stall_checks=20, **R10)
#: the candidate protocols (CompressionSettings changes from the defaults)
FIXED = dict(max_time_step_factor=1.0, continuation_stress_ratio=None, **NO_SETTLE)  # the protocol before issue 12
CONT = dict(continuation_stress_ratio=1.4e-4)
PROTOCOLS = {"fire": dict(minimiser="fire", **FIXED), "fire-settle": dict(minimiser="fire-settle", **FIXED),
             "damp0.7-settle": dict(settle_local_damping=0.7, **FIXED),
             "damp0.1-settle": dict(settle_local_damping=0.1, **FIXED),
             "damp0-settle": dict(settle_local_damping=0.0, **FIXED),
             "dt2": dict(max_time_step_factor=2.0, contact_time_step_factor=0.4, continuation_stress_ratio=None,
                         **NO_SETTLE),
             "dt3": dict(max_time_step_factor=3.0, contact_time_step_factor=0.6, continuation_stress_ratio=None,
                         **NO_SETTLE),
             "dt2-cont": dict(max_time_step_factor=2.0, contact_time_step_factor=0.4, **CONT, **NO_SETTLE),
             "dt3-cont": dict(max_time_step_factor=3.0, contact_time_step_factor=0.6, **CONT, **NO_SETTLE),
             "dt2-s3": dict(max_time_step_factor=2.0, contact_time_step_factor=0.4, continuation_stress_ratio=None,
                            **R7),  # round 7's default
             "dt2-s3-cont": dict(max_time_step_factor=2.0, contact_time_step_factor=0.4, **CONT, **R7),
             "dt1-s3": dict(max_time_step_factor=1.0, continuation_stress_ratio=None,  # the fixed step until the
                            settle_max_time_step_factor=3.0, settle_contact_time_step_factor=0.6,  # settling phase
                            spin_time_step_limit=None, **R10),
             "r8": dict(R8), "r8-cont": dict(CONT, **R8),  # round 8's default (the spin limit off)
             "r9": dict(R9), "r9-cont": dict(CONT, **R9),  # round 9's default (its stall rule, one tracker)
             "spin-stall-peak": dict(spin_time_step_limit="stall-peak", spin_stall_checks=30, **R10),  # round 10's
             "spin-settle": dict(spin_time_step_limit="settle", **R10),  # the spin limit in the whole settling
             "r10": dict(R10), "r10-cont": dict(CONT, **R10),  # round 10's default ("stall-peak")
             # round 11: the elastic contact limit alone (real masses), and with the small spheres' density scaled
             # to the mean radius's (= the default since round 11)
             "elastic": dict(mass_scaling_radius_factor=None), "ms1": dict(mass_scaling_radius_factor=1.0),
             "default": {},  # dem.CompressionSettings() as it is (dt2-s3 with the ramp at dt_R since round 8, the
             # spin limit once the settling stalls since round 9, "stall-peak" round 10, ms1 round 11)
             "default-cont": dict(CONT)}


def settings_of(name: str, args) -> "dem.CompressionSettings":
    """The CompressionSettings of protocol ``name`` with the command line's FIRE step and contact fraction."""
    kw = dict(PROTOCOLS[name])
    if args.contact_dt is not None:
        kw["contact_time_step_factor"] = args.contact_dt
    return dem.CompressionSettings(**kw, fire_dt_max_factor=args.fire_dt_max)


#: keys of a benchmark's JSON settings that are arguments of dem.compress, not CompressionSettings fields
COMPRESS_ARGUMENTS = ("soft_modulus_factor",)


def split_compress_options(changes: dict | None) -> tuple[dict, dict]:
    """JSON settings as (CompressionSettings changes, extra keyword arguments of dem.compress): the key
    ``soft_modulus_factor`` (stiffness continuation) is an argument of compress, not a setting (bench_dem too)."""
    changes = dict(changes or {})
    return changes, {k: changes.pop(k) for k in COMPRESS_ARGUMENTS if k in changes}


def split_custom(custom: dict) -> tuple["dem.CompressionSettings", dict]:
    """A --custom JSON as (CompressionSettings, extra keyword arguments of dem.compress)."""
    changes, extra = split_compress_options(custom)
    return dem.CompressionSettings(**changes), extra


def one(packing, stress, protocol) -> dict:
    """Compress ``packing`` with ``protocol`` = (CompressionSettings, extra compress keywords), then its ETC."""
    settings, extra = protocol
    t0, c0 = time.perf_counter(), time.process_time()
    r = dem.compress(packing, (MAT,), stress, settings=settings, **extra)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    etc = compute_etc(r.packing, r.contacts, MAT, ThermalSettings(bc="border", directions="xyz"))
    return {"wall_s": wall, "cpu_s": cpu, "steps": r.n_steps, "converged": r.converged,
            "solid_fraction": r.solid_fraction, "coordination": r.coordination_number,
            "etc_mean": float(np.mean(etc.eigenvalues)), "mean_stress": r.mean_stress,
            "unbalanced_force_ratio": r.unbalanced_force_ratio, "phases": r.phases}


def phase_table(rows: dict) -> dict:
    """Print and return, per protocol, the mean +- std over the seeds of the steps and the simulated time (ms) of
    each phase of ``CompressionResult.phases`` and how often each static criterion was the last to hold."""
    from dem.compress import PHASES

    out = {}
    print(f"\nphases (mean +- std over the seeds): steps, simulated ms; the criterion that held last")
    for name, rs in rows.items():
        out[name] = {}
        cells = []
        for ph in PHASES:
            st = np.array([r["phases"][ph]["steps"] for r in rs], float)
            tm = np.array([r["phases"][ph]["time"] for r in rs], float) * 1e3
            out[name][ph] = {"steps_mean": st.mean(), "steps_std": st.std(ddof=1) if st.size > 1 else 0.0,
                             "ms_mean": tm.mean(), "ms_std": tm.std(ddof=1) if tm.size > 1 else 0.0}
            cells.append(f"{ph} {st.mean():8.0f} +- {out[name][ph]['steps_std']:6.0f} steps "
                         f"{tm.mean():6.2f} +- {out[name][ph]['ms_std']:5.2f} ms")
        last = [max(r["phases"]["last_failed"], key=r["phases"]["last_failed"].get) for r in rs]
        out[name]["held_last"] = {k: last.count(k) for k in sorted(set(last))}
        print(f"{name:11s} " + " | ".join(cells) + f" | last: {out[name]['held_last']}")
    return out


def trace(args) -> int:
    import matplotlib.pyplot as plt

    p = dem.random_loose(args.n, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=args.trace)
    names = ["today", *args.protocols]
    fig, axes = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    for name in names:
        s = dem.CompressionSettings(**FIXED) if name == "today" else settings_of(name, args)
        rows = []
        dem.compress(p, (MAT,), args.stress, settings=s,
                     progress=lambda step, i: rows.append((step, i["n_contacts"], i["unbalanced_force_ratio"],
                                                           i["kinetic_energy_ratio"], i["stress_error"])))
        a = np.array([r for r in rows if r[1] > 0], float)  # a check right after a list rebuild has no forces yet
        print(f"{name}: static after {int(a[-1, 0])} steps")
        for ax, col, label in zip(axes, (1, 2, 3, 4), ("sphere contacts", "unbalanced-force ratio",
                                                        "kinetic-energy ratio", "stress error")):
            ax.plot(a[:, 0], a[:, col], label=name, lw=0.8)
            ax.set_ylabel(label)
            if col > 1:
                ax.set_yscale("log")
    for ax, tol in zip(axes[1:], ("unbalanced_force_tol", "kinetic_energy_tol", "stress_tol")):
        ax.axhline(getattr(dem.CompressionSettings(), tol), color="k", ls=":", lw=0.8)
    axes[0].legend()
    axes[0].set_title(f"{args.n} spheres, seed {args.trace}, {args.stress:g} Pa (dotted: the static tolerances)")
    axes[-1].set_xlabel("step")
    fig.tight_layout()
    Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.plot, dpi=90)
    print(f"wrote {args.plot}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=0, help="seeds first-seed .. first-seed + seeds - 1")
    ap.add_argument("--stress", type=float, default=1e5, help="target stress (Pa)")
    ap.add_argument("--fire-dt-max", type=float, default=3.0, help="fire_dt_max_factor")
    ap.add_argument("--contact-dt", type=float, default=None,
                    help="contact_time_step_factor of every named protocol (default: each protocol's own; dt2 0.4, "
                         "dt3 0.6)")
    ap.add_argument("--protocols", nargs="*", default=["fire", "fire-settle"], choices=sorted(PROTOCOLS),
                    help="compared with today's protocol (fixed time step, minimiser='none'); dt2 = max_time_step_factor 2 "
                         "with contact_time_step_factor 0.4 (the default), dt3 = 3 with 0.6 (collapses some servo "
                         "cells, docs/dem.md), dt2-cont / dt3-cont = those with the stress-following continuation "
                         "(continuation_stress_ratio 1.4e-4), dt2-s3 = dt2 with cap 3 / 0.6 in the settling phase only, "
                         "dt2-s3-cont = that with the continuation (dt2-s3 = round 7's default), default = dem.CompressionSettings() (dt2-s3 "
                         "with the ramp at dt_R, ramp_max_time_step_factor 1, since round 8, and the spin limit in the "
                         "settling once it stalls, spin_time_step_limit 'stall' since round 9, 'stall-peak' since round 10), default-cont = that with the "
                         "continuation, r8 / r8-cont = round 8's default (the spin limit off), r9 / r9-cont = round 9's "
                         "(spin_time_step_limit 'stall'), spin-stall-peak = round 10's stall rule "
                         "(spin_time_step_limit 'stall-peak'), spin-settle = the "
                         "default with the spin limit in the whole settling (spin_time_step_limit 'settle')")
    ap.add_argument("--custom", default=None, type=json.loads, nargs="+",
                    help='extra protocols "custom", "custom2", ...: CompressionSettings changes as JSON, e.g. '
                         '\'{"max_time_step_factor": 4.0, "contact_time_step_factor": 0.6}\'')
    ap.add_argument("--out", default="benchmarks/results/bench_fire.json")
    ap.add_argument("--trace", type=int, default=None, metavar="SEED", help="trace one seed instead (see above)")
    ap.add_argument("--plot", default="docs/img/settling_trace.png", help="figure of --trace")
    args = ap.parse_args(argv)
    if args.trace is not None:
        return trace(args)
    # "today": the protocol before issue 12 (fixed Rayleigh-based step, plain damped stepping); the default of
    # dem.compress is now the adaptive step with the settling cap, protocol "dt2-s3" (max_time_step_factor 2,
    # contact_time_step_factor 0.4; 3 and 0.6 in the settling phase)
    protocols = {"today": (dem.CompressionSettings(**FIXED), {})}
    for name in args.protocols:
        protocols[name] = (settings_of(name, args), {})
    for k, custom in enumerate(args.custom or []):
        name = "custom" if k == 0 else f"custom{k + 1}"
        protocols[name] = split_custom(custom)
        args.protocols = [*args.protocols, name]
    warm = dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=999)
    for s in protocols.values():  # JIT / cache load, not timed
        one(warm, args.stress, s)
    rows = {k: [] for k in protocols}
    load0 = os.getloadavg()
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        p = dem.random_loose(args.n, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
        for name, s in protocols.items():
            r = one(p, args.stress, s)
            rows[name].append(r)
            print(f"seed {seed} {name:11s} {r['wall_s']:7.2f} s wall {r['cpu_s']:7.2f} s cpu {r['steps']:7d} steps "
                  f"phi {r['solid_fraction']:.4f} Z {r['coordination']:.3f} K {r['etc_mean']:.4f} "
                  f"converged {r['converged']}", flush=True)
    stats = {}
    print(f"\n{args.n} spheres to {args.stress:g} Pa, {args.seeds} seeds, load {load0} -> {os.getloadavg()}")
    for name in args.protocols:
        stats[name] = {}
        print(f"\n{'figure':16s} {'today':>20s} {name:>20s} {'ratio':>11s} {'within spread':>14s} "
              f"{'paired diff +- 2 s.e.':>24s}")
        for key in ("solid_fraction", "coordination", "etc_mean", "steps", "wall_s", "cpu_s"):
            a = np.array([r[key] for r in rows["today"]], float)
            b = np.array([r[key] for r in rows[name]], float)
            se = np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size) if a.size > 1 else np.nan
            within = bool(abs(b.mean() - a.mean()) <= 2 * se) if key in ("solid_fraction", "coordination",
                                                                          "etc_mean") else None
            # the same seeds: the paired difference (per seed) and 2 of its standard errors, a sharper test of a
            # systematic shift than the replicate spread (the criterion of issue 12, within_2se)
            d = b - a
            pse = float(d.std(ddof=1) / np.sqrt(d.size)) if d.size > 1 else np.nan
            stats[name][key] = {"today_mean": a.mean(), "today_std": a.std(ddof=1) if a.size > 1 else 0.0,
                                "mean": b.mean(), "std": b.std(ddof=1) if b.size > 1 else 0.0,
                                "ratio": b.mean() / a.mean(), "within_2se": within,
                                "paired_diff": float(d.mean()), "paired_2se": 2 * pse}
            st = stats[name][key]
            print(f"{key:16s} {st['today_mean']:11.4g} +- {st['today_std']:7.2g} {st['mean']:11.4g} +- "
                  f"{st['std']:7.2g} {st['ratio']:11.3f} {'' if within is None else str(within):>14s} "
                  f"{d.mean():+11.4g} +- {2 * pse:9.2g}")
    phase_stats = phase_table(rows)
    out = {"machine": platform.platform(), "cpus": os.cpu_count(), "n": args.n, "stress": args.stress,
           "seeds": args.seeds, "first_seed": args.first_seed, "fire_dt_max_factor": args.fire_dt_max, "protocols": args.protocols, "custom": args.custom,
           "load_average": load0,
           "load_average_end": os.getloadavg(), "rows": rows, "stats": stats, "phases": phase_stats}
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(out, indent=1, default=float) + "\n")
    os.replace(tmp, path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
