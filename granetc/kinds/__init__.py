"""Scene kinds: one module each, over the scene core (:mod:`granetc.scene.core`).

A kind module owns everything about its kind and nothing else:

- ``NAME``, ``SUMMARY`` (one line), ``SECTIONS`` (the top-level tables it accepts, or None when it
  checks its tables itself), ``LAYERS`` (the layers it runs) and ``EFFECTS`` (the effects it accepts,
  from those :mod:`dem.effects` layers);
- ``build(data, effects, *, name, base_dir) -> dict``: validate its sections into parameter objects
  (the :class:`~granetc.scene.core.Scene`'s ``sections``; may return ``effects`` and ``cases`` too);
- ``run(scene, out, progress) -> dict``: run it; ``out`` is a directory or None (write no files);
  the dict holds ``report`` (lines for people), ``files``, ``timings`` and the results;
- ``plan(scene) -> dict``: what it will compute, for ``granetc scene check`` (optional entries);
- ``default_out_dir(scene)``: the output directory when [output].dir is not given (None: out_<name>);
- ``template() -> str``: a commented scene that ``granetc scene check`` accepts;
- ``add_arguments(parser)``, ``scene_from_args(args) -> (data, name, base_dir)`` and
  ``finish_cli(scene, result, args) -> int``: the ``granetc NAME`` command, a thin adapter that builds
  the same mapping a TOML file holds, so both front doors validate and run the same Scene.

Adding a kind: one module here plus one line in ``KINDS``.
"""
from __future__ import annotations

from types import ModuleType

from . import bed, compare, pack, rve, sweep

#: kind name -> its module; the order is the order of ``granetc --help``
KINDS: dict[str, ModuleType] = {m.NAME: m for m in (pack, rve, sweep, bed, compare)}

__all__ = ["KINDS"]
