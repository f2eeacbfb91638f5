"""What a scene will compute: active kernels/effects and the arrays that will exist (``granetc scene check``)."""
from __future__ import annotations

from .loader import Scene

__all__ = ["describe", "plan"]


def _attr(obj, names, default):
    for n in names:
        v = getattr(obj, n, None)
        if v is not None:
            return v
    return default


def plan(scene: Scene) -> dict:
    """A machine-readable plan: which stages run, which kernels and arrays each uses."""
    e = scene.effects
    out: dict = {"kind": scene.kind, "effects": sorted(e)}
    if scene.kind == "bed":
        out["mechanics"] = None
        out["thermal"] = None
        out["continuum"] = {"transient": "transient" in e, "heat_source": "heat-source" in e}
        out["arrays"] = ["mesh", "temperature (P1)", "conductivity tensor K"]
        return out
    arrays = ["positions (N,3)", "radii (N,)"]
    if scene.frozen:
        out["mechanics"] = None
        arrays.append("contact normal forces (from the file)")
    else:
        model = str(_attr(scene.compression, ("contact_model", "model", "normal_model"), "hertz"))
        kernels = [model]
        if "friction" in e:
            kernels.append("friction")
        if "rolling-resistance" in e:
            kernels.append("rolling-resistance")
        if "gravity" in e:
            kernels.append("gravity")
        out["mechanics"] = kernels
        arrays += ["velocities (N,3)", "angular velocities (N,3)", "forces (N,3)", "torques (N,3)",
                   "wall positions/velocities"]
        if "friction" in e:
            arrays.append("tangential spring history (per contact)")
    if "contact-conduction" in e:
        th = ["smooth conductance h = 2 k a"]
        if "rough-contact" in e:
            pairs = scene.packing.rough_pairs if scene.packing is not None else None
            th.append("Bahrami rough resistance in series" + (f" on pairs {[list(p) for p in pairs]}"
                                                               if pairs else " on every contact"))
        if "wall-conduction" in e:
            th.append("wall conductance")
        if "thermal-expansion" in e:
            th.append("thermal expansion")
        if "heat-source" in e:
            th.append("heat source")
        out["thermal"] = th
        out["thermal_solver"] = str(_attr(scene.thermal, ("solver",), "steady"))
        arrays += ["temperatures (N,)", "conductances (per contact)"]
        if "wall-conduction" in e:
            arrays.append("wall temperatures (6,)")
        if "rough-contact" in e:
            arrays.append("rough-contact flags/resistances (per contact)")
        if "thermal-expansion" in e:
            arrays.append("reference radii (N,)")
    else:
        out["thermal"] = None
    out["arrays"] = arrays
    if scene.kind == "compare":
        out["continuum"] = {"transient": False, "heat_source": False}
    if scene.cases:
        out["cases"] = [{"name": c.name, **{k: v for k, v in plan(c).items() if k in ("mechanics", "thermal")}}
                        for c in scene.cases]
    return out


def _line(p: dict) -> list[str]:
    lines = []
    if p.get("mechanics") is None and p["kind"] != "bed":
        lines.append("mechanics: skipped (frozen packing: contact forces come from the file)")
    elif p.get("mechanics"):
        lines.append("mechanics: " + " + ".join(p["mechanics"])
                     + ("" if "friction" in p["mechanics"] else " (frictionless)"))
    if p["kind"] != "bed":
        if p.get("thermal"):
            t = p["thermal"]
            lines.append("thermal: " + " + ".join(t)
                         + ("" if any(x.startswith("Bahrami") for x in t) else " (no roughness term)")
                         + f"; {p.get('thermal_solver', 'steady')} solver")
        else:
            lines.append("thermal: off (no thermal state is allocated)")
    return lines


def describe(scene: Scene) -> str:
    """Human-readable plan, one fact a line."""
    p = plan(scene)
    lines = [f"scene {scene.name!r}: kind = {scene.kind}; effects = [{', '.join(p['effects'])}]"]
    if scene.cases:
        for c in p["cases"]:
            sub = _line({"kind": scene.kind, **c, "thermal_solver": p.get("thermal_solver", "steady")})
            lines.append(f"case {c['name']!r}: " + "; ".join(sub))
    else:
        lines += _line(p)
    if "continuum" in p:
        c = p["continuum"]
        lines.append("continuum: " + ("transient" if c["transient"] else "steady") + " heat conduction"
                     + (" + heat source" if c["heat_source"] else ""))
    lines.append("arrays: " + ", ".join(p["arrays"]))
    lines.append(f"output: {scene.out_dir}/")
    return "\n".join(lines)
