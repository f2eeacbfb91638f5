"""Commented scene templates (``granetc scene new KIND``); ``granetc scene check`` accepts every one.

Each kind module writes its own template from the snippets here. Package-owned sections are listed
from the dataclass fields themselves (commented out, with their defaults), so a template cannot
drift from the code.
"""
from __future__ import annotations

import dataclasses

__all__ = ["template", "commented_fields", "MATERIAL", "OUTPUT"]


def _section_class(section: str):
    if section == "compression":
        from dem import CompressionSettings

        return CompressionSettings
    if section == "thermal":
        from dem.thermal import ThermalSettings

        return ThermalSettings
    if section == "sweep":
        from upscale import SweepSpec

        return SweepSpec
    raise ValueError(f"no package dataclass for section [{section}]")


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


def commented_fields(section: str, skip: tuple[str, ...] = ()) -> str:
    """``# key = default`` lines for the package dataclass of ``section``."""
    cls = _section_class(section)
    lines = []
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            default = f.default_factory()  # type: ignore[misc]
        else:
            default = None
        v = _toml_value(default)
        lines.append(f"# {f.name} = {v}" if v is not None else f"# {f.name} = ...")
    return f"# keys = fields of {cls.__module__}.{cls.__name__} (defaults shown)\n" + "\n".join(lines) + "\n"


MATERIAL = """\
# Material: a preset by name, a .toml/.json file, or an inline table starting from a preset.
# zhang2011 is the paper's Table 1. Inline keys that belong to an effect (friction, roughness,
# conductivity, ...) are an error unless that effect is on.
[material]
preset = "zhang2011"
"""

OUTPUT = """\
[output]
# dir = "out_NAME"      # default: out_<scene file name>
json = true             # summary.json
png = true              # plots
vtu = true              # ParaView files
"""


def template(kind: str) -> str:
    """A commented scene of this kind that ``granetc scene check`` accepts."""
    from ..kinds import KINDS
    from .schema import suggest

    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}{suggest(kind, KINDS)}; valid kinds: {', '.join(KINDS)}")
    head = (f"# granetc scene: kind = {kind}: {KINDS[kind].SUMMARY}.\n# Units are SI (m, Pa, K, W, s). "
            "Check with: granetc scene check FILE; run with: granetc run FILE\n\n")
    return head + KINDS[kind].template()
