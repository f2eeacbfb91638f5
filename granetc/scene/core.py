"""The scene core: TOML reading, ``--set`` overrides, the :class:`Scene` object, validation and running.

Every front door ends here: ``granetc run FILE`` reads a TOML file, ``granetc pack|rve|...`` build
the same mapping from their options (:mod:`granetc.kinds`), and both call
:func:`scene_from_mapping` then :func:`run_scene`. Validation happens before anything runs; every
error is a ``ValueError`` with a one-line message that says where the problem is.
"""
from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

from dem.effects import EFFECTS, validate_effects

from .schema import CONDITIONAL_KEYS, TOP_KEYS, OutputSpec, suggest, unknown_key_error

__all__ = ["Scene", "read_toml", "load_scene", "scene_from_mapping", "parse_override", "apply_overrides",
           "deep_merge", "check_effect_parameters", "check_settings", "run_scene", "execute"]


@dataclass(frozen=True)
class Scene:
    """A validated scene.

    Attributes:
        kind: the kind's name (a key of :data:`granetc.kinds.KINDS`).
        effects: the enabled effects (names in :data:`dem.effects.EFFECTS`).
        name: scene name (file stem), used for the default output directory.
        base_dir: directory the scene's relative file paths are resolved against.
        data: the raw mapping (TOML after ``--set`` overrides, or built from CLI options).
        sections: the validated section objects of the kind, by name (None for a section not given);
            read them as attributes: ``scene.material``, ``scene.thermal``, ...
        cases: sub-scenes of a study (``[[cases]]`` of kind ``rve``).
    """

    kind: str
    effects: frozenset[str]
    name: str
    base_dir: Path
    data: Mapping[str, Any]
    sections: Mapping[str, Any] = field(default_factory=dict)
    cases: tuple["Scene", ...] = ()

    def __getattr__(self, name: str) -> Any:
        if not name.startswith("_"):
            sections = object.__getattribute__(self, "sections")
            if name in sections:
                return sections[name]
        raise AttributeError(f"a {object.__getattribute__(self, 'kind')!r} scene has no section {name!r}")

    def with_sections(self, **changes: Any) -> "Scene":
        """A copy with some section objects replaced."""
        return replace(self, sections={**self.sections, **changes})

    @property
    def output(self) -> OutputSpec:
        return self.sections.get("output") or OutputSpec()

    @property
    def out_dir(self) -> Path:
        from ..kinds import KINDS

        d = KINDS[self.kind].default_out_dir(self)
        return Path(d) if d else Path(f"out_{self.name}")

    def resolve(self, path: str | Path) -> Path:
        p = Path(path)
        return p if p.is_absolute() else self.base_dir / p


# ------------------------------------------------------------------------------------------- reading
def read_toml(path: str | Path, what: str = "scene file") -> dict[str, Any]:
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{what} {str(p)!r} does not exist")
    try:
        return tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{what} {str(p)!r} is not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ValueError(f"{what} {str(p)!r} is not a UTF-8 text file") from None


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


def apply_overrides(data: Mapping[str, Any], overrides: Sequence[str]) -> dict[str, Any]:
    """A deep copy of ``data`` with ``--set`` overrides applied."""
    out = copy.deepcopy(dict(data))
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


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(dict(base))
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load_scene(path: str | Path, overrides: Sequence[str] = ()) -> Scene:
    """Read and validate a scene file; ``overrides`` are ``--set KEY=VALUE`` strings."""
    p = Path(path)
    data = read_toml(p)
    return scene_from_mapping(apply_overrides(data, overrides), name=p.stem, base_dir=p.resolve().parent)


# ------------------------------------------------------------------------------------------- validation
def scene_from_mapping(data: Mapping[str, Any], *, name: str = "scene", base_dir: Path | str = ".") -> Scene:
    """Validate a scene mapping (what ``tomllib`` returns, or what a CLI adapter builds) into a :class:`Scene`."""
    from ..kinds import KINDS

    if not isinstance(data, Mapping):
        raise ValueError("a scene must be a TOML table")
    data = dict(data)
    kind = data.get("kind")
    if kind is None:
        raise ValueError(f"scene has no 'kind'; set kind = one of {', '.join(KINDS)}")
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}{suggest(kind, KINDS)}; valid kinds: {', '.join(KINDS)}")
    module = KINDS[kind]
    raw = data.get("effects", [])
    if not isinstance(raw, list):
        raise ValueError(f"effects must be a list of effect names, e.g. effects = [\"friction\"]; got {raw!r}")
    effects = validate_effects(raw)
    if len(raw) != len(effects):
        dup = sorted({e for e in raw if raw.count(e) > 1})
        raise ValueError(f"effect {dup[0]!r} is listed twice")
    bad = sorted(effects - module.EFFECTS)
    if bad:
        raise ValueError(f"effect {bad[0]!r} is not used by kind = {kind!r}; effects of this kind: "
                         f"{', '.join(sorted(module.EFFECTS))}")
    for k in ("title", "description"):
        if k in data and not isinstance(data[k], str):
            raise ValueError(f"{k} must be a string")
    if module.SECTIONS is not None:
        allowed = set(TOP_KEYS) | set(module.SECTIONS)
        for key in data:
            if key not in allowed:
                raise unknown_key_error(f"kind = {kind!r} scene", key, allowed)
    base_dir = Path(base_dir)
    built = module.build(data, effects, name=name, base_dir=base_dir)
    effects = built.pop("effects", effects)
    cases = built.pop("cases", ())
    return Scene(kind=kind, effects=effects, name=name, base_dir=base_dir, data=data, sections=built, cases=cases)


def check_effect_parameters(kind: str, data: Mapping[str, Any], effects: frozenset[str], needs=()) -> None:
    """The registry's rules: a parameter or table read only by an effect that is off is an error, and a kind
    cannot run without the effects in ``needs``."""
    for effect in EFFECTS.values():
        if effect.name in effects:
            continue
        for section, key in effect.params:
            table = data.get(section)
            if isinstance(table, Mapping) and key in table:
                raise ValueError(f"[{section}].{key} is used only by effect {effect.name!r}, which is off; "
                                 f"add {effect.name!r} to effects or remove the key")
        for section in effect.sections:
            if section in data:
                raise ValueError(f"[{section}] is used only by effect {effect.name!r}, which is off; "
                                 f"add {effect.name!r} to effects or remove the section")
    for effect in needs:
        if effect not in effects:
            raise ValueError(f"kind = {kind!r} needs effect {effect!r}; add it to effects")


def check_settings(data: Mapping[str, Any], section: str, obj: Any, effects: frozenset[str]) -> None:
    """Keys used only under another setting, and settings that *are* an effect (both ways)."""
    table = data.get(section) or {}
    for (sec, key), (cond, value) in CONDITIONAL_KEYS.items():
        if sec == section and key in table and getattr(obj, cond) != value:
            raise ValueError(f"[{section}].{key} is used only with {cond} = {value!r} "
                             f"(this scene has {cond} = {getattr(obj, cond)!r}); remove it")
    for effect in EFFECTS.values():
        if effect.setting is None or effect.setting[0] != section:
            continue
        _, key, value = effect.setting
        on = getattr(obj, key) == value
        if on and effect.name not in effects:
            given = " (the default)" if key not in table else ""
            raise ValueError(f"[{section}].{key} = {value!r}{given} needs effect {effect.name!r}; add it to effects"
                             + (" or set bc = 'border'" if key == "bc" else ""))
        if effect.name in effects and not on:
            raise ValueError(f"effect {effect.name!r} is unused: it needs [{section}].{key} = {value!r} "
                             f"(this scene has {getattr(obj, key)!r}); remove the effect or set the key")


# ------------------------------------------------------------------------------------------- running
def run_scene(scene: Scene, out: Path | None | str = "default", progress: bool = False) -> dict[str, Any]:
    """Run a validated scene through its kind; returns the JSON-able summary.

    ``out`` is the output directory (default: ``scene.out_dir``); ``None`` writes no files (the CLI
    adapters, which write only what their options ask for). With a directory and ``[output].json``,
    the summary is also written to ``<out>/summary.json``.
    """
    return execute(scene, out, progress)[0]


def execute(scene: Scene, out: Path | None | str = "default", progress: bool = False):
    """:func:`run_scene`, also returning the kind's in-memory state (keys starting with ``_``: packings,
    results) for the CLI adapters."""
    import time

    from ..kinds import KINDS
    from .describe import plan
    from .files import plain, write_json

    module = KINDS[scene.kind]
    out_dir = scene.out_dir if out == "default" else (None if out is None else Path(out))
    created = False
    if out_dir is not None:
        from .files import check_writable

        check_writable(out_dir, directory=True)
        created = not out_dir.exists()
        out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        res = module.run(scene, out_dir, progress)
    except BaseException:
        if created and out_dir.is_dir() and not any(out_dir.iterdir()):
            out_dir.rmdir()  # a run that failed before writing anything leaves no empty directory
        raise
    state = {k: res.pop(k) for k in list(res) if k.startswith("_")}
    res = {"scene": scene.name, "kind": scene.kind, "plan": plan(scene), **res}
    res.setdefault("timings", {})["total"] = time.perf_counter() - t0
    res.setdefault("files", [])
    res.setdefault("status", "ok")
    if out_dir is not None and scene.output.json and res.get("rank", 0) == 0:
        res["files"].append("summary.json")
        write_json(out_dir / "summary.json", res)
    return plain(res), state
