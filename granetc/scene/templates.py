"""Commented scene templates (``granetc scene new KIND``); ``granetc scene check`` accepts every one.

Package-owned sections are listed from the dataclass fields themselves (commented out, with their
defaults), so the template cannot drift from the code.
"""
from __future__ import annotations

import dataclasses
import importlib

from .loader import FACTORIES
from .schema import KINDS

__all__ = ["template", "TEMPLATE_KINDS"]

TEMPLATE_KINDS = tuple(KINDS)


def _toml_value(v) -> str | None:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace('"', '\\"') + '"'
    if isinstance(v, (tuple, list)):
        items = [_toml_value(x) for x in v]
        return None if any(i is None for i in items) else "[" + ", ".join(items) + "]"
    return None


def _commented_fields(section: str) -> str:
    """``# key = default`` lines for a package dataclass, or a note that it has not landed."""
    module, name = FACTORIES[section]
    try:
        cls = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        return f"# (keys: the fields of {module}.{name}; not available in this build)\n"
    lines = []
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            default = f.default_factory()  # type: ignore[misc]
        else:
            default = None
        v = _toml_value(default)
        lines.append(f"# {f.name} = {v}" if v is not None else f"# {f.name} = ...")
    return f"# keys = fields of {module}.{name} (defaults shown)\n" + "\n".join(lines) + "\n"


_MATERIAL = """\
# Material: a preset by name, a .toml/.json file, or an inline table starting from a preset.
# zhang2011 is the paper's Table 1. Inline keys that belong to an effect (friction, roughness,
# conductivity, expansion, ...) are an error unless that effect is on.
[material]
preset = "zhang2011"
"""

_OUTPUT = """\
[output]
# dir = "out_NAME"      # default: out_<scene file name>
json = true             # summary.json
png = true              # plots
vtu = true              # ParaView files
"""


def template(kind: str) -> str:
    """A commented scene of this kind that ``granetc scene check`` accepts."""
    if kind not in KINDS:
        from .schema import suggest

        raise ValueError(f"unknown kind {kind!r}{suggest(kind, KINDS)}; valid kinds: {', '.join(KINDS)}")
    head = f"# granetc scene: kind = {kind}: {KINDS[kind]}.\n# Units are SI (m, Pa, K, W, s). Check with: granetc scene check FILE; run with: granetc run FILE\n\n"
    if kind == "pack":
        return head + f"""kind = "pack"
# effects from the registry (granetc scene check lists them): gravity, friction, rolling-resistance, ...
effects = ["friction"]

{_MATERIAL}
[packing]
lattice = "random"      # chain | sc | bcc | fcc | random | file
n = 500                 # number of spheres
diameter = 4.0e-3       # mean diameter (m)
diameter_std = 0.25     # std of the diameter as a fraction of it (normal, truncated)
seed = 1

[loading]
stress = 1.0e5          # target compressive wall stress (Pa); or [sx, sy, sz]

[compression]
{_commented_fields("compression")}
{_OUTPUT}"""
    if kind == "rve":
        return head + f"""kind = "rve"
# contact-conduction is what an RVE's ETC needs; wall-conduction goes with [thermal] bc = "walls" (the
# default); add "rough-contact" for Bahrami's rough-surface resistance
effects = ["friction", "contact-conduction", "wall-conduction"]

{_MATERIAL}
[packing]
lattice = "random"      # chain | sc | bcc | fcc | random | file (a .npz with forces is frozen: no mechanics)
n = 500
diameter = 4.0e-3       # m
diameter_std = 0.25
seed = 1

[loading]
stress = 1.0e5          # Pa

[compression]
{_commented_fields("compression")}
[thermal]
{_commented_fields("thermal")}
# A study: [[cases]] tables override any of the above per case, e.g.
# [[cases]]
# name = "rough"
# effects = ["friction", "contact-conduction", "rough-contact"]

{_OUTPUT}"""
    if kind == "sweep":
        return head + f"""kind = "sweep"
effects = ["friction", "contact-conduction"]

{_MATERIAL}
[sweep]
{_commented_fields("sweep")}
[law]
form = "power"          # interp | power | series | constant
file = "law.json"

{_OUTPUT}"""
    if kind == "bed":
        return head + f"""kind = "bed"
# effects: "transient", "heat-source". Every other key is a field of continuum.BedConfig;
# see examples/bed_reactor.toml for a full reactor tube.
effects = []
{_commented_fields("bed")}"""
    return head + f"""kind = "compare"
# A DEM bed between a hot and a cold wall vs the continuum solution with a law fitted from RVEs
effects = ["friction", "contact-conduction", "wall-conduction"]

{_MATERIAL}
[packing]
lattice = "random"      # the DEM bed
n = 2000
diameter = 4.0e-3       # m
diameter_std = 0.25
aspect = [2.0, 1.0, 1.0]
seed = 1

[loading]
stress = 1.0e5          # Pa, the same for the bed and the RVEs

[compare]
axis = 0                # heat flows along x, hot wall at x-lo
hot_temperature = 283.0 # K
cold_temperature = 273.0
slabs = 8               # DEM particle temperatures averaged in slabs along axis
rve_n = 400             # spheres per RVE
rve_replicates = 2      # RVEs averaged into the law
mesh_cells = 16         # continuum cells along axis

{_OUTPUT}"""
