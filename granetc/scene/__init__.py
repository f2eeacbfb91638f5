"""Scenes: one TOML file (or one ``granetc KIND`` command line) describes a study; only the effects it
names are simulated.

``load_scene(path)`` reads and validates a scene, ``describe(scene)`` says which kernels/effects/arrays a
run uses, ``run_scene(scene)`` runs it through its kind (:mod:`granetc.kinds`) and returns a JSON-able
summary, ``template(kind)`` is a commented starting point. See docs/scenes.md.
"""
from .core import Scene, execute, load_scene, run_scene, scene_from_mapping
from .describe import describe, plan
from .templates import template

__all__ = ["Scene", "describe", "execute", "load_scene", "plan", "run_scene", "scene_from_mapping", "template"]
