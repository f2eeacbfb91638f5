"""Reading and validating a scene: TOML -> :class:`Scene` (every section a validated parameter object).

Validation happens here, before anything runs: unknown keys/effects (with the closest valid name),
wrong types, negative stress, a parameter that no enabled effect uses, an effect without the
parameter it needs. Every error is a ``ValueError`` with a one-line message starting with where
the problem is (``[material].roughness: ...``).
"""
from __future__ import annotations

import copy
import dataclasses
import importlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from dem.effects import EFFECTS, validate_effects

from .schema import (CONDITIONAL_KEYS, EFFECT_NEEDS, KIND_EFFECTS, KIND_NEEDS, SETTING_EFFECTS, KINDS, PARAM_EFFECTS, SECTION_EFFECTS, SECTIONS, TOP_KEYS,
                     CompareSpec, LawSpec, LoadingSpec, OutputSpec, PackingSpec, build_dataclass, suggest,
                     unknown_key_error)

__all__ = ["Scene", "load_scene", "scene_from_mapping", "parse_override", "apply_overrides", "FACTORIES",
           "factory"]

#: package-owned sections -> (module, class) whose ``from_mapping`` takes the table as it is
FACTORIES: dict[str, tuple[str, str]] = {
    "compression": ("dem", "CompressionSettings"),
    "thermal": ("dem.thermal", "ThermalSettings"),
    "sweep": ("upscale", "SweepSpec"),
    "bed": ("continuum", "BedConfig"),
}


def factory(section: str):
    """The package dataclass for a section, or a ValueError saying that package is not available yet."""
    module, name = FACTORIES[section]
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        raise ValueError(f"[{section}] needs {module}.{name}, which is not available yet in this build "
                         f"(the package that provides it has not landed)") from None


def _from_mapping(section: str, table: Any):
    if not isinstance(table, Mapping):
        raise ValueError(f"[{section}] must be a table, got {type(table).__name__}")
    cls = factory(section)
    try:
        return cls.from_mapping(dict(table))
    except (TypeError, ValueError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"[{section}] {msg}") from None


@dataclass(frozen=True)
class Scene:
    """A validated scene. Sections not given hold None (the runner uses the package defaults).

    Attributes:
        kind: pack | rve | sweep | bed | compare.
        effects: the enabled effects (validated against ``dem.effects.EFFECTS``).
        name: scene name (file stem, or ``title``), used for the default output directory.
        base_dir: directory the scene's relative file paths are resolved against.
        data: the raw TOML mapping (after --set overrides).
        material: ``dem.Material``.
        packing, loading, output, law, compare: scene-owned specs (:mod:`granetc.scene.schema`).
        compression: ``dem.CompressionSettings`` or None; thermal: ``dem.thermal.ThermalSettings`` or None;
        sweep: the upscale sweep spec or None; bed: ``continuum.BedConfig`` or None.
        frozen: the packing is a file with contact forces, so mechanics is skipped.
        cases: for ``rve`` studies, one validated scene per ``[[cases]]`` entry.
    """

    kind: str
    effects: frozenset[str]
    name: str
    base_dir: Path
    data: dict[str, Any]
    material: Any = None
    packing: PackingSpec | None = None
    loading: LoadingSpec = field(default_factory=LoadingSpec)
    compression: Any = None
    thermal: Any = None
    sweep: Any = None
    law: LawSpec | None = None
    compare: CompareSpec | None = None
    bed: Any = None
    output: OutputSpec = field(default_factory=OutputSpec)
    frozen: bool = False
    cases: tuple["Scene", ...] = ()

    @property
    def out_dir(self) -> Path:
        if self.output.dir:
            return Path(self.output.dir)
        if self.kind == "bed" and self.bed is not None:
            return Path(self.bed.output.directory)
        return Path(f"out_{self.name}")

    def resolve(self, path: str) -> Path:
        p = Path(path)
        return p if p.is_absolute() else self.base_dir / p


def parse_override(text: str) -> tuple[list[str], Any]:
    """``a.b=value`` -> (["a", "b"], value); value parsed as a TOML value, else kept as a string."""
    if "=" not in text:
        raise ValueError(f"--set needs KEY=VALUE (e.g. packing.n=200), got {text!r}")
    key, raw = text.split("=", 1)
    parts = [p.strip() for p in key.strip().split(".")]
    if not all(parts):
        raise ValueError(f"--set key {key!r} is not a dotted key like packing.n")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return parts, value


def apply_overrides(data: dict[str, Any], overrides: Sequence[str]) -> dict[str, Any]:
    """A deep copy of ``data`` with ``--set`` overrides applied."""
    out = copy.deepcopy(data)
    for text in overrides:
        parts, value = parse_override(text)
        node = out
        for p in parts[:-1]:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise ValueError(f"--set {text!r}: {p!r} is not a table")
            node = nxt
        node[parts[-1]] = value
    return out


def _deep_merge(base: dict[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load_scene(path: str | Path, overrides: Sequence[str] = ()) -> Scene:
    """Read and validate a scene file; ``overrides`` are ``--set KEY=VALUE`` strings."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"scene file {str(p)!r} does not exist")
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"scene file {str(p)!r} is not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ValueError(f"scene file {str(p)!r} is not a UTF-8 text file") from None
    return scene_from_mapping(apply_overrides(data, overrides), name=p.stem, base_dir=p.resolve().parent)


def _check_effect_params(kind: str, data: Mapping[str, Any], effects: frozenset[str]) -> None:
    for (section, key), effect in PARAM_EFFECTS.items():
        table = data.get(section)
        if isinstance(table, Mapping) and key in table and effect not in effects:
            raise ValueError(f"[{section}].{key} is used only by effect {effect!r}, which is off; "
                             f"add {effect!r} to effects or remove the key")
    for section, effect in SECTION_EFFECTS.items():
        if section in data and effect not in effects:
            raise ValueError(f"[{section}] is used only by effect {effect!r}, which is off; "
                             f"add {effect!r} to effects or remove the section")
    for effect, needs in EFFECT_NEEDS.items():
        if effect not in effects:
            continue
        for section, key, why in needs:
            table = data.get(section)
            if not (isinstance(table, Mapping) and key in table):
                raise ValueError(f"effect {effect!r} needs [{section}].{key}: {why}")
    for effect in KIND_NEEDS.get(kind, ()):
        if effect not in effects:
            raise ValueError(f"kind = {kind!r} needs effect {effect!r}; add it to effects")


def _check_settings(data: Mapping[str, Any], section: str, obj: Any, effects: frozenset[str]) -> None:
    """Keys used only under another setting, and settings that mean an effect (both ways)."""
    table = data.get(section) or {}
    for (sec, key), (cond, value) in CONDITIONAL_KEYS.items():
        if sec == section and key in table and getattr(obj, cond) != value:
            raise ValueError(f"[{section}].{key} is used only with {cond} = {value!r} "
                             f"(this scene has {cond} = {getattr(obj, cond)!r}); remove it")
    for (sec, key, value), effect in SETTING_EFFECTS.items():
        if sec != section:
            continue
        on = getattr(obj, key) == value
        given = f" (the default)" if key not in table else ""
        if on and effect not in effects:
            raise ValueError(f"[{section}].{key} = {value!r}{given} needs effect {effect!r}; add it to effects"
                             + (" or set bc = 'border'" if key == "bc" else ""))
        if effect in effects and not on and not any(k2 == key and e2 == effect and getattr(obj, k2) == v2
                                                    for (s2, k2, v2), e2 in SETTING_EFFECTS.items()):
            raise ValueError(f"effect {effect!r} is unused: it needs [{section}].{key} = {value!r} "
                             f"(this scene has {getattr(obj, key)!r}); remove the effect or set the key")


def _material(value: Any, base_dir: Path):
    from dem.materials import Material, load_material

    if isinstance(value, str):
        p = Path(value)
        if p.suffix.lower() in (".toml", ".json") and not p.is_absolute():
            value = str(base_dir / p)
        return load_material(value)
    if not isinstance(value, Mapping):
        raise ValueError(f"[material] must be a preset name (e.g. \"zhang2011\"), a file, or a table; "
                         f"got {type(value).__name__}")
    table = dict(value)
    try:
        return Material.from_mapping(table, base=None if "preset" in table else Material(name="zhang2011"))
    except TypeError as exc:
        raise ValueError(f"[material] {exc}") from None


def _packing_file_has_forces(path: Path) -> bool:
    """True when a packing file carries contact forces (a frozen packing: mechanics is skipped)."""
    if not path.is_file():
        raise ValueError(f"[packing].file {str(path)!r} does not exist")
    try:
        from dem.io import load_packing  # noqa: F401  (when dem.io exists it is the authority)
        from . import runner

        return runner.read_packing_file(path)[1] is not None
    except ImportError:
        pass
    if path.suffix.lower() == ".npz":
        import numpy as np

        with np.load(path) as z:
            return any(k in z.files for k in ("normal_force", "contact_normal_force", "contacts_i"))
    return False


def scene_from_mapping(data: Mapping[str, Any], *, name: str = "scene", base_dir: Path | str = ".") -> Scene:
    """Validate a scene mapping (what ``tomllib`` returns) into a :class:`Scene`."""
    if not isinstance(data, Mapping):
        raise ValueError("a scene must be a TOML table")
    data = dict(data)
    base_dir = Path(base_dir)
    kind = data.get("kind")
    if kind is None:
        raise ValueError(f"scene has no 'kind'; set kind = one of {', '.join(KINDS)}")
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}{suggest(kind, KINDS)}; valid kinds: {', '.join(KINDS)}")
    raw_effects = data.get("effects", [])
    if not isinstance(raw_effects, list):
        raise ValueError(f"effects must be a list of effect names, e.g. effects = [\"friction\"]; "
                         f"got {raw_effects!r}")
    effects = validate_effects(raw_effects)
    if len(raw_effects) != len(effects):
        dup = sorted({e for e in raw_effects if raw_effects.count(e) > 1})
        raise ValueError(f"effect {dup[0]!r} is listed twice")
    bad = sorted(effects - KIND_EFFECTS[kind])
    if bad:
        raise ValueError(f"effect {bad[0]!r} is not used by kind = {kind!r}; effects of this kind: "
                         f"{', '.join(sorted(KIND_EFFECTS[kind]))}")
    for k in ("title", "description"):
        if k in data and not isinstance(data[k], str):
            raise ValueError(f"{k} must be a string")

    if kind == "bed":
        return _bed_scene(data, effects, name, base_dir)

    allowed = set(TOP_KEYS) | set(SECTIONS[kind])
    for key in data:
        if key not in allowed:
            raise unknown_key_error(f"kind = {kind!r} scene", key, allowed)

    if kind == "rve" and "cases" in data:
        return _study(data, effects, name, base_dir)

    _check_effect_params(kind, data, effects)

    kw: dict[str, Any] = {}
    kw["material"] = mat = _material(data.get("material", "zhang2011"), base_dir)
    if "rough-contact" in effects:
        if not mat.roughness > 0:
            raise ValueError("effect 'rough-contact' needs [material].roughness > 0 (m), the RMS surface roughness")
        if mat.vickers_microhardness is None and mat.brinell_hardness is None:
            raise ValueError("effect 'rough-contact' needs [material].vickers_microhardness or brinell_hardness (Pa)")
    if "packing" in data:
        kw["packing"] = build_dataclass(PackingSpec, data["packing"], "[packing]")
    kw["loading"] = build_dataclass(LoadingSpec, data.get("loading", {}), "[loading]")
    kw["output"] = build_dataclass(OutputSpec, data.get("output", {}), "[output]")
    if "law" in data:
        kw["law"] = build_dataclass(LawSpec, data["law"], "[law]")
    if "compare" in data or kind == "compare":
        kw["compare"] = build_dataclass(CompareSpec, data.get("compare", {}), "[compare]")
    for section in ("compression", "thermal"):
        if section in data and data[section] != {}:  # an empty table means the package defaults
            kw[section] = _from_mapping(section, data[section])
    if kind in ("rve",) and "contact-conduction" in effects:
        _check_settings(data, "thermal", kw.get("thermal") or factory("thermal").from_mapping({}), effects)
    if kind == "sweep" and "sweep" in data:
        from .runner import sweep_spec

        kw["sweep"] = sweep_spec(Scene(kind=kind, effects=effects, name=name, base_dir=base_dir, data=data))

    packing: PackingSpec | None = kw.get("packing")
    if kind in ("pack", "rve", "compare") and packing is None:
        raise ValueError(f"kind = {kind!r} needs a [packing] section (lattice = \"random\", \"sc\", ... or file)")
    if kind == "sweep" and "sweep" not in data:
        raise ValueError("kind = 'sweep' needs a [sweep] section (the grid of stresses, replicates, ...)")
    if kind == "compare" and packing is not None and packing.lattice != "random":
        raise ValueError("kind = 'compare' needs [packing].lattice = \"random\" (the DEM bed)")
    if packing is not None and packing.rough_pairs is not None and kind != "rve":
        raise ValueError("[packing].rough_pairs is only used by kind = 'rve'")
    frozen = False
    if packing is not None and packing.lattice == "file":
        frozen = _packing_file_has_forces(base_dir / packing.file if not Path(packing.file).is_absolute()
                                          else Path(packing.file))
    if frozen:
        for sec, key in (("loading", "stress"), ("compression", None)):
            table = data.get(sec)
            if isinstance(table, Mapping) and (key is None or key in table):
                what = f"[{sec}]" + (f".{key}" if key else "")
                raise ValueError(f"{what} is unused: the packing file has contact forces (a frozen packing), "
                                 f"so mechanics is skipped; remove it")
        mech = {"friction", "rolling-resistance", "gravity"} & effects
        if mech:
            raise ValueError(f"effect {sorted(mech)[0]!r} is unused: the packing file has contact forces "
                             "(a frozen packing), so mechanics is skipped; remove it")
    elif kind in ("pack", "rve", "compare") and kw["loading"].stress is None:
        raise ValueError(f"kind = {kind!r} needs [loading].stress (Pa), the target compressive wall stress")
    return Scene(kind=kind, effects=effects, name=name, base_dir=base_dir, data=data, frozen=frozen, **kw)


def _study(data: dict[str, Any], effects: frozenset[str], name: str, base_dir: Path) -> Scene:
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
        merged = _deep_merge(base, case)
        try:
            built.append(scene_from_mapping(merged, name=label, base_dir=base_dir))
        except ValueError as exc:
            raise ValueError(f"[[cases]] {label!r}: {exc}") from None
    first = built[0]
    return dataclasses.replace(first, name=name, data=data, effects=effects, cases=tuple(built),
                               output=build_dataclass(OutputSpec, data.get("output", {}), "[output]"))


#: bed effects -> the table of continuum.BedConfig that carries their parameters
BED_EFFECT_TABLES = {"transient": "time", "heat-source": "source"}


def _bed_scene(data: dict[str, Any], effects: frozenset[str], name: str, base_dir: Path) -> Scene:
    """A bed scene: effects checked against its tables, the rest handed to continuum.BedConfig."""
    other = sorted(effects - set(BED_EFFECT_TABLES))
    if other:
        raise ValueError(f"effect {other[0]!r} does not apply to kind = 'bed' (a continuum problem); "
                         f"bed effects: {', '.join(BED_EFFECT_TABLES)}")
    if "effects" in data:
        for effect, table in BED_EFFECT_TABLES.items():
            if table in data and effect not in effects:
                raise ValueError(f"[{table}] is used only by effect {effect!r}, which is off; "
                                 f"add {effect!r} to effects or remove the table")
            if effect in effects and table not in data:
                raise ValueError(f"effect {effect!r} needs a [{table}] table")
    else:  # no effects list: the tables given say which effects are on
        effects = frozenset(e for e, t in BED_EFFECT_TABLES.items() if t in data)
    cls = factory("bed")
    table = {k: v for k, v in data.items() if k not in ("effects", "title", "description")}
    try:
        bed = cls.from_mapping(table, base_dir=base_dir)
    except (TypeError, ValueError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"bed scene: {msg}") from None
    return Scene(kind="bed", effects=effects, name=name, base_dir=base_dir, data=data, bed=bed)


def dumps_scene(scene: Scene) -> str:
    """The scene's data as JSON (for summaries)."""
    return json.dumps(scene.data, sort_keys=True, default=str)
