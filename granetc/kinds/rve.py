"""Kind ``rve``: the ETC tensor (or the scalar k_e) of one RVE; ``[[cases]]`` runs a small study."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np

from dem.effects import effects_of_layers

from ..scene import stages
from ..scene.files import save_figure
from ..scene.options import (add_common_arguments, add_packing_arguments, add_path_arguments, add_thermal_arguments,
                             overrides, packing_scene, path_scene, thermal_scene)
from ..scene.templates import MATERIAL, OUTPUT, commented_fields
from . import pack

NAME = "rve"
SUMMARY = "the ETC tensor (or the scalar k_e) of one RVE; [[cases]] runs a small study"
SECTIONS = ("material", "packing", "loading", "compression", "thermal", "output", "cases") + stages.path_sections()
#: the layers this kind runs (dem.effects.LAYERS)
LAYERS = ("mechanics", "thermal")
EFFECTS = effects_of_layers(*LAYERS)
#: the ``granetc rve`` command writes the scene's output directory (else only what its options ask for)
CLI_OUT_DIR = False
NEEDS = ("contact-conduction",)


def build(data, effects, *, name, base_dir) -> dict:
    from ..scene.core import check_effect_parameters

    if "cases" in data:
        return _study(data, effects, name, base_dir)
    check_effect_parameters(NAME, data, effects, NEEDS)
    out = stages.mechanics_sections(data, effects, base_dir, NAME)
    out["thermal"], out["border_diameters"] = stages.thermal_section(data, effects)
    out["path_settings"] = stages.path_settings_section(data, effects)
    return out


def _study(data: Mapping[str, Any], effects, name: str, base_dir: Path) -> dict:
    from ..scene.core import deep_merge, scene_from_mapping
    from ..scene.schema import OutputSpec, build_dataclass

    cases = data["cases"]
    if not isinstance(cases, list) or not cases or not all(isinstance(c, Mapping) for c in cases):
        raise ValueError("cases must be an array of tables: [[cases]] name = \"...\" ...")
    base = {k: v for k, v in data.items() if k != "cases"}
    built = []
    for idx, case in enumerate(cases):
        case = dict(case)
        label = case.pop("name", f"case {idx + 1}")
        if not isinstance(label, str):
            raise ValueError(f"[[cases]] {idx + 1}: name must be a string")
        try:
            built.append(scene_from_mapping(deep_merge(base, case), name=label, base_dir=base_dir))
        except ValueError as exc:
            raise ValueError(f"[[cases]] {label!r}: {exc}") from None
    return {**built[0].sections, "output": build_dataclass(OutputSpec, data.get("output", {}), "[output]"),
            "cases": tuple(built)}


def default_out_dir(scene):
    return scene.output.dir


def _tensor_report(th: dict[str, Any]) -> list[str]:
    lines = ["k_e: " + ", ".join(f"{k} {v:.6g} W/(m K)" for k, v in th["k_e"].items())]
    if th.get("etc_tensor_measured"):
        lines.append("ETC tensor (W/(m K)):")
        lines += ["  " + "  ".join(f"{v: .6g}" for v in row) for row in th["etc_tensor"]]
        lines.append("eigenvalues " + ", ".join(f"{v:.6g}" for v in th["etc_eigenvalues"])
                     + f" W/(m K); asymmetry {th['etc_asymmetry']:.2e}")
    lines.append(f"bc {th['bc']}, solver {th['solver']}, effects {', '.join(th['effects'])}; "
                 f"{th['n_floating']} floating particles")
    return lines


def _stage_timings(res, etc) -> dict[str, float]:
    """Per-stage seconds: compress_{setup, time_integration, neighbour_lists, averages (contacts + stress), total},
    thermal_{contacts, conductances, assembly, preconditioner, solves, averages, total}."""
    return {**{f"compress_{k}": float(v) for k, v in dict(res.timings).items()},
            **{f"thermal_{k}": float(v) for k, v in dict(etc.timings).items()}}


def one(scene, out: Path | None, progress: bool) -> dict[str, Any]:
    mech = stages.mechanics(scene, progress)
    files: list[str] = []
    if out is not None:  # the packing is the costly part: kept even if the heat stage fails
        files = stages.write_packing_files(scene, out, mech["packing"], mech["contacts"], mech["materials"],
                                           parts=("packing",))
    if not mech["summary"]["converged"] and not scene.output.allow_unconverged:
        # an ETC of a packing that is still moving is not the ETC of any static state: report none
        s = mech["summary"]
        return {"mechanics": s, "thermal": None, "k_e": {}, "etc_tensor": None, "timings": mech["timings"],
                "status": pack.status(s),
                "report": pack.mechanics_report(s) + [
                    "no ETC: the packing did not reach a static state (see the convergence figures above); raise "
                    "[compression].max_steps, or give --allow-unconverged ([output].allow_unconverged = true) to "
                    "compute it anyway"],
                "files": files, "_state": {**mech, "etc": None}}
    etc, dt = stages.thermal(scene, mech, progress=progress)
    th = stages.thermal_summary(etc)
    full = len(etc.directions) == 3
    th["etc_tensor_measured"] = full
    res: dict[str, Any] = {"mechanics": mech["summary"], "thermal": th, "k_e": dict(etc.k_e),
                           "etc_tensor": np.asarray(etc.tensor).tolist() if full else None,
                           "timings": {**mech["timings"], "thermal": dt, **_stage_timings(mech["result"], etc)},
                           "status": pack.status(mech["summary"])}
    res["report"] = pack.mechanics_report(mech["summary"]) + _tensor_report(th)
    axis = etc.directions[next(iter(etc.directions))].axis
    temps = np.asarray(etc.directions["xyz"[axis]].temperatures, dtype=float)
    if temps.size <= 100:
        res["temperatures"] = temps.tolist()
    pairs = scene.packing.rough_pairs
    if pairs:
        res.update(_rough_jumps(mech["contacts"], temps, pairs, mech["packing"].n))
        res["report"].append("temperature jump at the rough contact(s): " + ", ".join(
            f"{k}: {v:.6g} K" for k, v in res["rough_pair_jumps"].items())
            + (f"; largest smooth-contact jump {res['max_smooth_jump']:.6g} K"
               if res["max_smooth_jump"] is not None else ""))
    if out is not None:
        res["files"] = files + stages.write_packing_files(scene, out, mech["packing"], mech["contacts"],
                                                          mech["materials"], {"temperature": temps}, parts=("vtu",))
        if scene.output.png:
            stages.plot_profile(out / "temperature.png", mech["packing"], temps, axis,
                                f"{scene.name}: particle temperatures")
            res["files"].append("temperature.png")
    res["_state"] = {**mech, "etc": etc}
    return res


def _rough_jumps(contacts, temps, pairs, n: int) -> dict[str, Any]:
    is_rough = stages.rough_mask(contacts, pairs, n)
    drops = np.abs(temps[contacts.i] - temps[contacts.j])
    rough = sorted({(min(a, b), max(a, b)) for a, b in pairs})
    return {"rough_pair_jumps": {f"{a}-{b}": float(abs(temps[a] - temps[b])) for a, b in rough},
            "max_smooth_jump": float(drops[~is_rough].max()) if np.any(~is_rough) else None}


def _case_dir(out: Path, name: str) -> Path:
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
    return out / "cases" / safe


def run(scene, out: Path | None, progress: bool) -> dict[str, Any]:
    """One RVE, or a study: each case's summary is written as it finishes (<out>/cases/<name>/summary.json);
    a failing case is recorded (its error and traceback in its folder, one line on the console) and the
    others still run."""
    import traceback

    from ..scene.files import plain, write_json, write_text

    if not scene.cases:
        return one(scene, out, progress)
    rows = []
    report = [f"{'case':<24} {'N':>6} " + " ".join(f"{'k_e ' + d:>12}" for d in "xyz")]
    timings: dict[str, float] = {}
    failed = []
    for case in scene.cases:
        try:
            r = one(case, None, progress)
        except Exception as exc:  # a failing case must not lose the others
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            rows.append({"name": case.name, "status": f"failed: {msg}"})
            report.append(f"{case.name:<24} FAILED: {msg}")
            failed.append(case.name)
            if out is not None:
                write_text(_case_dir(out, case.name) / "error.txt", traceback.format_exc())
            continue
        r.pop("_state")
        n = r["mechanics"]["n_particles"]
        row = {"name": case.name, "n_particles": n, "k_e": r["k_e"], "etc_tensor": r["etc_tensor"],
               "mechanics": r["mechanics"], "thermal": r["thermal"], "timings": r["timings"], "status": r["status"]}
        rows.append(row)
        if out is not None:
            write_json(_case_dir(out, case.name) / "summary.json", plain(row))
        report.append(f"{case.name:<24} {n:>6} " + " ".join(
            f"{r['k_e'][d]:>12.6g}" if d in r["k_e"] else f"{'':>12}" for d in "xyz"))
        for k, v in r["timings"].items():
            timings[k] = timings.get(k, 0.0) + v
        if r["status"] != "ok":
            failed.append(case.name)
    status = "ok" if not failed else f"{len(failed)} of {len(rows)} cases failed or are not static: {', '.join(failed)}"
    files = ["cases/"] if out is not None else []
    if out is not None and scene.output.png:
        _plot_cases(out / "cases.png", scene.name, [r for r in rows if "k_e" in r])
        files.append("cases.png")
    return {"cases": rows, "timings": timings, "report": report, "files": files, "status": status}


def _plot_cases(path: Path, name: str, rows) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    vals = [next(iter(r["k_e"].values()), np.nan) for r in rows]
    ax.bar(range(len(rows)), vals)
    ax.set_xticks(range(len(rows)), [r["name"] for r in rows], rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("k_e (W/(m K))")
    ax.set_title(name)
    fig.tight_layout()
    save_figure(fig, path)


def plan(scene) -> dict[str, Any]:
    return {}


def template() -> str:
    return f"""kind = "rve"
# contact-conduction is what an RVE's ETC needs; wall-conduction goes with [thermal] bc = "walls" (the
# default); add "rough-contact" for Bahrami's rough-surface resistance
effects = ["friction", "contact-conduction", "wall-conduction"]

{MATERIAL}
[packing]
lattice = "random"      # chain | sc | bcc | fcc | random | file (a .npz with forces is frozen: no mechanics)
n = 500
diameter = 4.0e-3       # m
diameter_std = 0.25
seed = 1

[loading]
stress = 1.0e5          # Pa

[compression]
{commented_fields("compression")}
[thermal]
{commented_fields("thermal")}
# gas in the pores and radiation: add "gas-conduction" / "radiation" to effects and (optionally) the tables
# [gas]        species = "air", pressure = 1.0e5, temperature = 300.0  (dem.thermal.GasSettings)
# [radiation]  emissivity = 0.9, temperature = 1000.0                  (dem.thermal.RadiationSettings)
# A study: [[cases]] tables override any of the above per case, e.g.
# [[cases]]
# name = "rough"
# effects = ["friction", "contact-conduction", "wall-conduction", "rough-contact"]

{OUTPUT}"""


# ------------------------------------------------------------------------------------------- CLI
DESCRIPTION = ("Compute the ETC tensor of a sphere packing: from a packing FILE, or from a packing generated with "
               "the pack options. The options build the same scene a kind = \"rve\" TOML file holds (granetc run). "
               "SI units.")
EPILOG = "example: granetc rve --lattice sc --cells 4 4 4 --diameter 4e-3 --stress 1e5 --direction all --json"


def add_arguments(p) -> None:
    p.add_argument("file", nargs="?", metavar="FILE",
                   help="packing file (.npz with positions, radii, box and contacts); omit to generate one")
    add_packing_arguments(p)
    add_thermal_arguments(p)
    add_path_arguments(p)
    o = p.add_argument_group("output")
    o.add_argument("--export-network", metavar="FILE.npz", help="write the network, conductances and temperatures")
    o.add_argument("--vtu", metavar="FILE.vtu", help="ParaView file: particles (temperature), contacts (heat flow)")
    o.add_argument("--plot", metavar="PREFIX", help="PNGs PREFIX_profile.png and PREFIX_network.png")
    o.add_argument("--allow-unconverged", action="store_true",
                   help="compute the ETC even when the packing did not reach a static state ([output].allow_unconverged;"
                        " the result stays marked not static and the exit code is 1)")
    add_common_arguments(p)


def scene_from_args(args):
    from ..scene.files import check_writable

    for path in (args.export_network, args.vtu, args.plot and f"{args.plot}_profile.png"):
        if path:
            check_writable(path)
    data = packing_scene(args, NAME)
    if args.allow_unconverged:
        data["output"] = {"allow_unconverged": True}
    data["thermal"], thermal_effects = thermal_scene(args)
    data["effects"] = data["effects"] + thermal_effects
    tables, path_effects = path_scene(args)
    data.update(tables)
    data["effects"] = data["effects"] + path_effects
    return overrides(data, args), NAME, Path.cwd()


def finish_cli(scene, result: dict[str, Any], state: dict[str, Any], args) -> int:
    from dem.thermal.export import export_network, plot_result, write_vtu

    if args.bc is None and (scene.data.get("thermal") or {}).get("bc") == "periodic":
        # thermal_scene implied it: say so in the JSON and the report
        result["thermal"]["bc_implied_by"] = f"--periodic {args.periodic}"
        result["report"].append(f"bc periodic is implied by --periodic {args.periodic} (give --bc to choose another)")
    st = state["_state"]
    if st["etc"] is None:  # not static: no ETC to export
        return 1
    if args.export_network:
        export_network(args.export_network, st["packing"], st["contacts"], st["etc"])
        result["files"].append(args.export_network)
    if args.vtu:
        write_vtu(args.vtu, st["packing"], st["contacts"], st["etc"])
        result["files"].append(args.vtu)
    if args.plot:
        plot_result(args.plot, st["packing"], st["contacts"], st["etc"])
        result["files"] += [f"{args.plot}_profile.png", f"{args.plot}_network.png"]
    return 0 if result["status"] == "ok" else 1
