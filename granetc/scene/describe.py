"""What a scene will compute (``granetc scene check``): derived from the effect registry and the kind."""
from __future__ import annotations

from dem.effects import EFFECTS, LAYERS

from .core import Scene

__all__ = ["describe", "plan"]


def _layer_effects(scene: Scene, layer: str) -> list[str]:
    return sorted(e for e in scene.effects if layer in EFFECTS[e].layers)


def plan(scene: Scene) -> dict:
    """A machine-readable plan: which layers run, with which effects, kernels and arrays."""
    from ..kinds import KINDS

    module = KINDS[scene.kind]
    layers = set(module.LAYERS)
    out: dict = {"kind": scene.kind, "effects": sorted(scene.effects)}
    arrays: list[str] = []
    frozen = bool(scene.sections.get("frozen", False))
    if "mechanics" in layers:
        if frozen:
            out["mechanics"] = None
            arrays += ["positions (N,3)", "radii (N,)", "contact normal forces (from the file or the overlaps)"]
        else:
            compression = scene.sections.get("compression")
            out["mechanics"] = [compression.contact_model if compression is not None else "hertz",
                                *_layer_effects(scene, "mechanics")]
            arrays += ["positions (N,3)", "radii (N,)", "velocities (N,3)", "angular velocities (N,3)",
                       "forces (N,3)", "torques (N,3)", "wall positions/velocities"]
            if "friction" in scene.effects:
                arrays.append("tangential spring history (per contact)")
    if layers & {"mechanics", "thermal"}:  # a DEM kind: say whether any heat is computed
        thermal = _layer_effects(scene, "thermal")
        out["thermal"] = thermal or None
        if thermal:
            settings = scene.sections.get("thermal")
            out["thermal_solver"] = settings.solver if settings is not None else "steady"
            arrays += ["temperatures (N,)", "conductances (per contact)"]
            packing = scene.sections.get("packing")
            pairs = packing.rough_pairs if packing is not None else None
            if "rough-contact" in scene.effects and pairs:
                out["rough_pairs"] = [list(p) for p in pairs]
    out["arrays"] = arrays
    out.update(module.plan(scene))
    if scene.cases:
        out["cases"] = [{"name": c.name, **{k: v for k, v in plan(c).items() if k in ("mechanics", "thermal")}}
                        for c in scene.cases]
    return out


def _lines(p: dict) -> list[str]:
    lines = []
    if p.get("mechanics") == "synthetic":
        return ["mechanics, thermal: none (synthetic points: an analytic k per grid point, upscale/synthetic.py)"]
    if "mechanics" in p:
        if p["mechanics"] is None:
            lines.append("mechanics: skipped (frozen packing: contacts and forces from the file or its overlaps)")
        else:
            lines.append("mechanics: " + " + ".join(p["mechanics"])
                         + ("" if "friction" in p["mechanics"] else " (frictionless)"))
    if "thermal" in p:
        if p["thermal"]:
            lines.append("thermal: " + " + ".join(p["thermal"]) + f"; {p.get('thermal_solver', 'steady')} solver")
        else:
            lines.append("thermal: off (no thermal state is allocated)")
    return lines


def describe(scene: Scene) -> str:
    """Human-readable plan, one fact a line."""
    p = plan(scene)
    lines = [f"scene {scene.name!r}: kind = {scene.kind}; effects = [{', '.join(p['effects'])}]"]
    if scene.cases:
        for c in p["cases"]:
            lines.append(f"case {c['name']!r}: " + " | ".join(_lines({**c, "thermal_solver": p.get("thermal_solver")})))
    else:
        lines += _lines(p)
    if "continuum" in p:
        c = p["continuum"]
        lines.append(f"continuum ({LAYERS['continuum']}): " + ("transient" if c["transient"] else "steady")
                     + " heat conduction" + (" + heat source" if c["heat_source"] else ""))
    if "sweep" in p:
        lines.append(f"sweep: {p['sweep']['n_rves']} RVEs ({p['sweep']['point']} points)")
    if p["arrays"]:
        lines.append("arrays: " + ", ".join(p["arrays"]))
    lines.append(f"output: {scene.out_dir}/")
    return "\n".join(lines)


def effects_table() -> str:
    """The Markdown table of effects in docs/scenes.md, derived from the registry and the kind modules."""
    from ..kinds import KINDS

    rows = ["| effect | layer | kinds | what it adds | scene keys only it reads | requires |",
            "|---|---|---|---|---|---|"]
    for e in EFFECTS.values():
        kinds = ", ".join(k for k, m in KINDS.items() if e.name in m.EFFECTS) or "—"
        keys = [f"`[{s}].{k}`" for s, k in e.params] + [f"`[{s}]`" for s in e.sections]
        if e.setting is not None:
            keys.append(f"`[{e.setting[0]}].{e.setting[1]} = \"{e.setting[2]}\"` (on exactly then)")
        summary = e.summary.replace("|", "\\|")
        rows.append(f"| `{e.name}` | {', '.join(e.layers)} | {kinds} | {summary} | {', '.join(keys) or '—'} | "
                    f"{', '.join(f'`{r}`' for r in e.requires) or '—'} |")
    return "\n".join(rows) + "\n"
