"""Where the settling's steps come from: its simulated time in inertial times, and the steps per inertial time.

Reads committed results (the replicate runs of issue 12 round 11 and the idle 18k runs) and prints, per stress and
protocol, the settling phase's simulated time in units of the inertial time t_i = d sqrt(rho / sigma) (d the mean
diameter, rho the density, sigma the target stress) and its steps per t_i (t_i over its mean step). The steps of a
settling are the product of the two: the first is the physics of the creep at constant stress (it hardly moves with
the time-step protocol), the second is set by the stability-limited step, ~ (E / sigma)^(1/3) for Hertz contacts.
docs/dem.md holds the table (a generated block: ``tools/make_docs_tables.py``, checked by
tests/granetc/test_docs_tables.py).

    PYTHONPATH=$PWD python benchmarks/settling_time.py
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import dem  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
DIAMETER = 6e-3  # m: the mean diameter of bench_fire.py's and bench_dem.py's packings
#: (file, protocol key in its rows, label): 500 spheres, the replicate runs of round 11 (benchmarks/results/r11/
#: em_replicates.sh; its "ms1" is the elastic contact limit with the density scaling: the round 11 default)
REPLICATES = [(f"r11/{name}.json", key, label)
              for name in ("em_1e4_20seeds", "em_1e5", "em_1e6", "em_1e7_20seeds")
              for key, label in (("today", "fixed step (before issue 12)"), ("ms1", "round 11 default"))]
#: the idle 18,112-sphere runs of round 11 (bench_dem.py --only compress), by their settings
ASSEMBLY = "r11_idle/compress18k.json"
ASSEMBLY_LABELS = {"{}": "round 11 default",
                   '{"contact_limit_stiffness": null, "mass_scaling_radius_factor": null}': "round 10 default",
                   '{"mass_scaling_radius_factor": null}': "elastic limit, real masses",
                   '{"continuation_stress_ratio": 0.00014}': "round 11 default + continuation"}


def inertial_time(stress: float) -> float:
    """t_i = d sqrt(rho / sigma) (s) for zhang2011 and the benchmarks' mean diameter."""
    return DIAMETER * math.sqrt(dem.get_material("zhang2011").density / stress)


def rows() -> list[dict]:
    out = []
    for name, key, label in REPLICATES:
        d = json.loads((RESULTS / name).read_text())
        runs = d["rows"][key]
        settle = [r["phases"]["settling"] for r in runs]
        out.append(dict(n=d["n"], stress=float(d["stress"]), protocol=label, runs=len(runs),
                        time=sum(s["time"] for s in settle) / len(runs),
                        steps=sum(s["steps"] for s in settle) / len(runs),
                        all_steps=sum(r["steps"] for r in runs) / len(runs)))
    d = json.loads((RESULTS / ASSEMBLY).read_text())
    for run in d["compress"]:
        settle = run["phases"]["settling"]
        out.append(dict(n=run["n_particles"], stress=1e5, runs=1, time=settle["time"], steps=settle["steps"],
                        all_steps=run["n_steps"],
                        protocol=ASSEMBLY_LABELS[json.dumps(run["settings"], sort_keys=True)]))
    for r in out:
        ti = inertial_time(r["stress"])
        dt = r["time"] / r["steps"]
        r.update(t_i=ti, settle_in_t_i=r["time"] / ti, dt=dt, steps_per_t_i=ti / dt)
    return out


def table() -> str:
    lines = ["| spheres | stress | protocol | runs | t_i | settling | settling / t_i | its steps | its mean step "
             "| steps per t_i | all steps |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows():
        lines.append(f"| {r['n']:,} | {r['stress']:.0e} Pa | {r['protocol']} | {r['runs']} | {r['t_i'] * 1e3:.3f} ms "
                     f"| {r['time'] * 1e3:.2f} ms | {r['settle_in_t_i']:.1f} | {r['steps']:,.0f} "
                     f"| {r['dt'] * 1e9:.0f} ns | {r['steps_per_t_i']:,.0f} | {r['all_steps']:,.0f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(table(), end="")
