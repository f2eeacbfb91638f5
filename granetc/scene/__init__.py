"""Scenes: one TOML file describes a study; only the effects it names are simulated.

``load_scene(path)`` reads and validates a scene (every section a validated parameter object),
``describe(scene)`` says which kernels/effects/arrays a run uses, ``run_scene(scene)`` runs it and
returns a JSON-able summary, ``template(kind)`` is a commented starting point. See docs/scenes.md.
"""
from .describe import describe, plan
from .loader import Scene, load_scene, scene_from_mapping
from .schema import KINDS
from .templates import template


def run_scene(scene, progress: bool = False) -> dict:
    """Run a validated scene; returns its summary (also written to <out>/summary.json)."""
    from .runner import run_scene as _run

    return _run(scene, progress=progress)


__all__ = ["KINDS", "Scene", "describe", "load_scene", "plan", "run_scene", "scene_from_mapping", "template"]
