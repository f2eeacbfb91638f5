"""The scene schema shared by the kinds: specs owned by the scene layer and the section builders.

A scene is one TOML file. Its top level holds ``kind`` and ``effects``; every other top-level
table is a *section* that maps one-to-one onto a parameter dataclass: physics sections onto the
packages' own dataclasses (through their ``from_mapping``), and the scene-owned sections
(``packing``, ``loading``, ``output``, ``law``) onto the small frozen dataclasses below. Which
sections a kind takes is the kind module's business (:mod:`granetc.kinds`); which parameters an
effect reads is the effect registry's (:mod:`dem.effects`). The scene layer defines no physics.

Units are SI throughout: m, Pa, K, W, s.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

__all__ = [
    "TOP_KEYS", "CONDITIONAL_KEYS", "DEFAULT_DIAMETER", "DEFAULT_STRESS", "LOADING_MODES",
    "PackingSpec", "LoadingSpec", "OutputSpec", "LawSpec",
    "build_dataclass", "suggest", "unknown_key_error", "package_section", "build_material",
]

#: top-level keys every kind accepts
TOP_KEYS = ("kind", "effects", "title", "description")

#: (section, key) used only when another key of the same section has a value: (key, value)
CONDITIONAL_KEYS: dict[tuple[str, str], tuple[str, str]] = {
    ("thermal", "border_thickness"): ("bc", "border"),
    ("thermal", "zeta"): ("solver", "explicit"),
    ("thermal", "dt_factor"): ("solver", "explicit"),
    ("thermal", "max_steps"): ("solver", "explicit"),
    ("thermal", "explicit_initial"): ("solver", "explicit"),
    ("thermal", "linear_solver"): ("solver", "steady"),
    ("thermal", "cg_tol"): ("solver", "steady"),
}

#: sphere diameter (m) of generated packings when [packing].diameter is not given
DEFAULT_DIAMETER = 6e-3
#: target compressive stress (Pa) when [loading].stress is not given and the packing is compressed
DEFAULT_STRESS = 1e5


def suggest(name: str, valid) -> str:
    """`` (did you mean 'x'?)`` for the closest valid name, or an empty string."""
    close = difflib.get_close_matches(str(name), list(valid), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def unknown_key_error(where: str, key: str, valid) -> ValueError:
    valid = sorted(valid)
    return ValueError(f"{where}: unknown key {key!r}{suggest(key, valid)}; valid keys: {', '.join(valid)}")


def _type_ok(value: Any, tp: Any) -> tuple[bool, Any]:
    """Check (and lightly coerce: int -> float, list -> tuple) a TOML value against an annotation."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        for arg in typing.get_args(tp):
            if arg is type(None):
                if value is None:
                    return True, None
                continue
            ok, v = _type_ok(value, arg)
            if ok:
                return True, v
        return False, value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False, value
        return True, float(value)
    if tp is int:
        return (isinstance(value, int) and not isinstance(value, bool)), value
    if tp is bool:
        return isinstance(value, bool), value
    if tp is str:
        return isinstance(value, str), value
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            return False, value
        if len(args) == 2 and args[1] is Ellipsis:
            items = [_type_ok(v, args[0]) for v in value]
        elif len(args) != len(value):
            return False, value
        else:
            items = [_type_ok(v, a) for v, a in zip(value, args)]
        if not all(ok for ok, _ in items):
            return False, value
        return True, tuple(v for _, v in items)
    return True, value


def _type_name(tp: Any) -> str:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in typing.get_args(tp) if a is not type(None))
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of {_type_name(args[0])}"
        return f"a list of {len(args)} {_type_name(args[0])}"
    return {float: "a number", int: "an integer", bool: "true or false", str: "a string"}.get(tp, str(tp))


def build_dataclass(cls, table: Any, where: str):
    """Build a scene-owned dataclass from a TOML table: unknown keys, wrong types -> ValueError naming them."""
    if not isinstance(table, Mapping):
        raise ValueError(f"{where} must be a table, got {type(table).__name__}")
    hints = typing.get_type_hints(cls)
    fields = {f.name for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in table.items():
        if key not in fields:
            raise unknown_key_error(where, key, fields)
        ok, v = _type_ok(value, hints[key])
        if not ok:
            raise ValueError(f"{where}.{key} must be {_type_name(hints[key])}, got {value!r}")
        kwargs[key] = v
    try:
        return cls(**kwargs)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def finite_positive(where: str, v: float | None, unit: str, allow_zero: bool = False) -> None:
    if v is None:
        return
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"{where} must be a finite number {'>=' if allow_zero else '>'} 0 {unit}, got {v!r}")


#: generator -> the packing keys it uses (besides diameter, periodic, rough_pairs)
GENERATOR_KEYS: dict[str, tuple[str, ...]] = {
    "chain": ("n", "axis", "diameter", "periodic"),
    "sc": ("cells", "diameter", "periodic"),
    "bcc": ("cells", "diameter", "periodic"),
    "fcc": ("cells", "diameter", "periodic"),
    "random": ("n", "diameter", "diameter_std", "solid_fraction", "aspect", "periodic", "seed"),
    "file": ("file", "contacts", "region"),
}

#: [loading].mode values: how a packing reaches its mechanical state
LOADING_MODES = ("compress", "relax", "frozen")


@dataclass(frozen=True, slots=True)
class PackingSpec:
    """Where the spheres come from: a lattice, a random loose packing, or a file.

    Attributes:
        lattice: ``chain``, ``sc``, ``bcc``, ``fcc``, ``random`` (random polydisperse, loose, then
            compressed), or ``file`` (imported; see ``file``).
        n: number of spheres (chain, random).
        cells: lattice sites/unit cells (nx, ny, nz) (sc, bcc, fcc).
        diameter: (mean) sphere diameter (m); default ``DEFAULT_DIAMETER`` (6 mm).
        diameter_std: standard deviation of the diameters as a fraction of ``diameter`` (-), random only;
            the normal distribution is truncated.
        solid_fraction: solid fraction of the loose random packing before compression (-).
        aspect: box edge ratios (x, y, z) of the random packing (-).
        periodic: periodic axes (x, y, z); walls bound the others.
        axis: chain axis, 0 = x.
        seed: random seed (random).
        file: packing file (.npz from ``granetc pack``, a LAMMPS/LIGGGHTS dump, or a LAMMPS data file
            ``.data``, atom_style sphere/granular). What is done with
            it is [loading].mode; a file without contact forces needs an explicit mode (or a stress).
        contacts: per-contact file next to a dump (LIGGGHTS ``compute pair/gran/local id force
            [contactArea]`` written by ``dump local``): the contacts and forces of ``mode = "frozen"``.
        region: [xlo, ylo, zlo, xhi, yhi, zhi] (m): the spheres whose centres are inside are the RVE, and
            the region's faces are its box (walls, border averaging). Default: a dump's box shrunk to the
            particles' extent (min/max of centre -+ radius); a .npz file's box.
        rough_pairs: sphere pairs [[i, j], ...] (0-based) whose contact is rough; the other contacts are
            smooth. Needs ``rough-contact``; without it every contact is rough when ``rough-contact`` is on.
    """

    lattice: str = "random"
    n: int | None = None
    cells: tuple[int, int, int] | None = None
    diameter: float | None = None
    diameter_std: float | None = None
    solid_fraction: float | None = None
    aspect: tuple[float, float, float] | None = None
    periodic: tuple[bool, bool, bool] | None = None
    axis: int | None = None
    seed: int | None = None
    file: str | None = None
    contacts: str | None = None
    region: tuple[float, float, float, float, float, float] | None = None
    rough_pairs: tuple[tuple[int, int], ...] | None = None

    def __post_init__(self) -> None:
        if self.lattice not in GENERATOR_KEYS:
            raise ValueError(f"lattice {self.lattice!r} is not one of {', '.join(GENERATOR_KEYS)}"
                             f"{suggest(self.lattice, GENERATOR_KEYS)}")
        used = set(GENERATOR_KEYS[self.lattice]) | {"lattice", "rough_pairs"}
        for f in dataclasses.fields(self):
            if getattr(self, f.name) is not None and f.name not in used:
                users = [g for g, keys in GENERATOR_KEYS.items() if f.name in keys]
                raise ValueError(f"key {f.name!r} is not used by lattice = {self.lattice!r} "
                                 f"(only by {', '.join(users)}); remove it")
        need = {"chain": ("n",), "sc": ("cells",), "bcc": ("cells",), "fcc": ("cells",), "random": ("n",),
                "file": ("file",)}[self.lattice]
        for k in need:
            if getattr(self, k) is None:
                raise ValueError(f"lattice = {self.lattice!r} needs {k!r}")
        if self.n is not None and self.n < 1:
            raise ValueError(f"n must be >= 1 sphere, got {self.n}")
        if self.cells is not None and min(self.cells) < 1:
            raise ValueError(f"cells must be >= 1 on every axis, got {list(self.cells)}")
        finite_positive("diameter", self.diameter, "m")
        finite_positive("diameter_std", self.diameter_std, "(fraction of the diameter)", allow_zero=True)
        if self.solid_fraction is not None and not (0.0 < self.solid_fraction < 0.74):
            raise ValueError(f"solid_fraction must be in (0, 0.74), got {self.solid_fraction}")
        if self.aspect is not None:
            for a in self.aspect:
                finite_positive("aspect", a, "(-)")
        if self.axis is not None and self.axis not in (0, 1, 2):
            raise ValueError(f"axis must be 0, 1 or 2, got {self.axis}")
        if self.region is not None:
            lo, hi = self.region[:3], self.region[3:]
            if not all(math.isfinite(v) for v in self.region) or any(h <= l for l, h in zip(lo, hi)):
                raise ValueError(f"region must be [xlo, ylo, zlo, xhi, yhi, zhi] (m) with hi > lo on every axis, "
                                 f"got {list(self.region)}")
        if self.contacts is not None and self.file is not None and Path(self.file).suffix.lower() == ".npz":
            raise ValueError("contacts (a per-contact file) goes with a LAMMPS/LIGGGHTS dump; a .npz packing "
                             "stores its own contacts")
        if self.rough_pairs is not None:
            for p in self.rough_pairs:
                if p[0] == p[1] or min(p) < 0:
                    raise ValueError(f"rough_pairs entries must be two different sphere indices >= 0, got {list(p)}")


@dataclass(frozen=True, slots=True)
class LoadingSpec:
    """How the packing reaches its mechanical state (gravity is [compression].gravity).

    Attributes:
        mode: ``compress`` (servo walls to ``stress``), ``relax`` (re-equilibrate the packing as it is,
            walls fixed), or ``frozen`` (no mechanics: the packing as it is, contacts from its overlaps
            or from [packing].contacts). Default: ``compress`` when ``stress`` is given or the packing
            is generated (and no ``steps``), ``relax`` when only ``steps`` is given, ``frozen`` for a .npz file that stores
            contact forces; a file without forces and none of these is an error.
        stress: target compressive wall stress (Pa) of ``compress``: one number (isotropic) or
            [sx, sy, sz]; default ``DEFAULT_STRESS`` (1e5 Pa). A chain is loaded along its axis only.
        steps: run exactly this many time steps (``dem.simulate``) instead of until static
            (compress, relax).
        gap_tolerance: ``frozen`` from overlaps: spheres closer than this gap (m) count as touching
            (zero force); default 0.
    """

    mode: str | None = None
    stress: float | tuple[float, float, float] | None = None
    steps: int | None = None
    gap_tolerance: float | None = None

    def __post_init__(self) -> None:
        if self.mode is not None and self.mode not in LOADING_MODES:
            raise ValueError(f"mode {self.mode!r} is not one of {', '.join(LOADING_MODES)}"
                             f"{suggest(self.mode, LOADING_MODES)}")
        if self.stress is not None:
            for s in (self.stress if isinstance(self.stress, tuple) else (self.stress,)):
                if not math.isfinite(s) or s <= 0:
                    raise ValueError(f"stress must be > 0 Pa (compressive positive), got {s!r}")
            if self.mode in ("relax", "frozen"):
                raise ValueError(f"stress is unused with mode = {self.mode!r} (only compress applies a stress); "
                                 "remove it or use mode = \"compress\"")
        if self.steps is not None:
            if self.steps < 0:
                raise ValueError(f"steps must be >= 0, got {self.steps}")
            if self.mode == "frozen":
                raise ValueError("steps is unused with mode = \"frozen\" (no mechanics runs); remove it")
        if self.gap_tolerance is not None:
            finite_positive("gap_tolerance", self.gap_tolerance, "m", allow_zero=True)
            if self.mode != "frozen":
                raise ValueError("gap_tolerance is only used with mode = \"frozen\" (contacts from overlaps)")

    def resolved_mode(self, generated: bool, file_has_forces: bool) -> str | None:
        """The mode this spec means for a packing that is generated or read (None: the file needs one)."""
        if self.mode is not None:
            return self.mode
        if self.stress is not None:
            return "compress"
        if self.steps is not None:
            return "relax"
        if generated:
            return "compress"
        return "frozen" if file_has_forces else None

    @property
    def stress_xyz(self) -> tuple[float, float, float]:
        """(sx, sy, sz) in Pa; ``DEFAULT_STRESS`` on every axis when not given."""
        s = DEFAULT_STRESS if self.stress is None else self.stress
        return s if isinstance(s, tuple) else (s,) * 3


@dataclass(frozen=True, slots=True)
class OutputSpec:
    """What a run writes (into ``dir``; default ``out_<scene name>``).

    Attributes:
        dir: output directory, relative to the working directory.
        json: write summary.json.
        png: write PNG plots.
        vtu: write VTU files for ParaView.
        packing: write the final packing (.npz).
        allow_unconverged: still compute and report the ETC of a packing that did not reach a static
            state (the result stays marked ``converged: false`` and the exit code is 1).
    """

    dir: str | None = None
    json: bool = True
    png: bool = True
    vtu: bool = True
    packing: bool = True
    allow_unconverged: bool = False


@dataclass(frozen=True, slots=True)
class LawSpec:
    """Which law to fit to a sweep's table (``granetc law fit`` options).

    Attributes:
        form: a fit form of ``upscale.laws.FIT_FORMS`` (``interp``, ``power``, ``series``).
        file: file name of the saved law, inside the output directory.
    """

    form: str = "power"
    file: str = "law.json"

    def __post_init__(self) -> None:
        from upscale.laws import FIT_FORMS as forms  # the law registry decides which forms can be fitted

        if self.form not in forms:
            raise ValueError(f"form {self.form!r} is not one of {', '.join(forms)}{suggest(self.form, forms)}")


def _first_line(exc: Exception) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def package_section(section: str, cls, table: Any):
    """A package's parameter object from its TOML table through ``cls.from_mapping`` (errors name the section)."""
    if not isinstance(table, Mapping):
        raise ValueError(f"[{section}] must be a table, got {type(table).__name__}")
    try:
        return cls.from_mapping(dict(table))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"[{section}] {_first_line(exc)}") from None


def build_material(value: Any, base_dir: Path):
    """``[material]``: a preset name, a .toml/.json file (relative to the scene), or an inline table."""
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
