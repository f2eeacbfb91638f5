"""The scene schema: kinds, sections, the scene-owned parameter objects, and which effect uses which key.

A scene is one TOML file. Its top level holds ``kind`` and ``effects``; every
other top-level table is a *section* that maps one-to-one onto a parameter
dataclass: physics sections onto the packages' own dataclasses (through their
``from_mapping``), and the three scene-owned sections (``packing``, ``loading``,
``output``) onto the small frozen dataclasses below. The scene layer defines no
physics parameters of its own.

Units are SI throughout: m, Pa, K, W, s.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from dataclasses import dataclass
from typing import Any, Mapping

__all__ = [
    "KINDS", "SECTIONS", "PARAM_EFFECTS", "SECTION_EFFECTS", "EFFECT_NEEDS", "KIND_NEEDS", "KIND_EFFECTS", "CONDITIONAL_KEYS", "SETTING_EFFECTS",
    "PackingSpec", "LoadingSpec", "OutputSpec", "CompareSpec", "LawSpec",
    "build_dataclass", "suggest", "unknown_key_error",
]

#: kind -> what it does (``granetc scene new --help`` prints these)
KINDS: dict[str, str] = {
    "pack": "generate (or import) a packing and compress it to a target stress",
    "rve": "the ETC tensor (or the scalar k_e) of one RVE; [[cases]] runs a small study",
    "sweep": "many RVEs over a grid of stresses/...; tabulate and fit a law K(stress, porosity)",
    "bed": "bed-scale heat conduction (dolfinx) with a conductivity law",
    "compare": "a DEM-only bed vs the multiscale answer (RVE law + continuum) of the same box",
}

#: kind -> sections allowed at the top level (besides kind, effects, title, description)
SECTIONS: dict[str, tuple[str, ...]] = {
    "pack": ("material", "packing", "loading", "compression", "output"),
    "rve": ("material", "packing", "loading", "compression", "thermal", "output", "cases"),
    "sweep": ("material", "compression", "thermal", "sweep", "law", "output"),
    "bed": (),  # a bed scene is handed whole to continuum.BedConfig.from_mapping
    "compare": ("material", "packing", "loading", "compression", "thermal", "compare", "law", "output"),
}

#: top-level keys every kind accepts
TOP_KEYS = ("kind", "effects", "title", "description")

#: (section, key) -> the effect that uses it. Giving the key without the effect is an error.
PARAM_EFFECTS: dict[tuple[str, str], str] = {
    ("material", "friction"): "friction",
    ("material", "rolling_friction"): "rolling-resistance",
    ("material", "conductivity"): "contact-conduction",
    ("material", "specific_heat"): "contact-conduction",
    ("material", "expansion"): "thermal-expansion",
    ("material", "roughness"): "rough-contact",
    ("material", "slope"): "rough-contact",
    ("material", "vickers_microhardness"): "rough-contact",
    ("material", "brinell_hardness"): "rough-contact",
    ("compression", "gravity"): "gravity",
    ("packing", "rough_pairs"): "rough-contact",
}

#: sections that only make sense with an effect on (the whole table is "a parameter" of that effect)
SECTION_EFFECTS: dict[str, str] = {
    "thermal": "contact-conduction",
}

#: effect -> (section, key, why) that must be given when the effect is on
EFFECT_NEEDS: dict[str, tuple[tuple[str, str, str], ...]] = {
    "gravity": (("compression", "gravity", "the gravity vector (m/s^2), e.g. gravity = [0.0, 0.0, -9.81]"),),
    "thermal-expansion": (("material", "expansion", "the linear expansion coefficient beta (1/K)"),),
}

#: kind -> effects its packages implement (anything else named in a scene of that kind is an error)
KIND_EFFECTS: dict[str, frozenset[str]] = {
    "pack": frozenset({"gravity", "friction", "rolling-resistance"}),
    "rve": frozenset({"gravity", "friction", "rolling-resistance", "contact-conduction", "rough-contact",
                      "wall-conduction", "transient"}),
    "sweep": frozenset({"gravity", "friction", "rolling-resistance", "contact-conduction", "rough-contact",
                        "wall-conduction", "transient"}),
    "compare": frozenset({"gravity", "friction", "rolling-resistance", "contact-conduction", "rough-contact",
                          "wall-conduction"}),
    "bed": frozenset({"transient", "heat-source"}),
}

#: (section, key) used only when another key of the same section has a value: (key, value)
CONDITIONAL_KEYS: dict[tuple[str, str], tuple[str, str]] = {
    ("thermal", "border_thickness"): ("bc", "border"),
    ("thermal", "zeta"): ("solver", "explicit"),
    ("thermal", "dt_factor"): ("solver", "explicit"),
    ("thermal", "max_steps"): ("solver", "explicit"),
    ("thermal", "explicit_initial"): ("solver", "explicit"),
}

#: (section, key, value) -> the effect that setting means; on <=> that setting (for kinds with the section)
SETTING_EFFECTS: dict[tuple[str, str, str], str] = {
    ("thermal", "bc", "walls"): "wall-conduction",
    ("thermal", "solver", "explicit"): "transient",
}

#: kind -> effects it cannot run without
KIND_NEEDS: dict[str, tuple[str, ...]] = {
    "rve": ("contact-conduction",),
    "sweep": ("contact-conduction",),
    "compare": ("contact-conduction", "wall-conduction"),
}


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


def _finite_positive(where: str, v: float | None, unit: str, allow_zero: bool = False) -> None:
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
    "file": ("file",),
}


@dataclass(frozen=True, slots=True)
class PackingSpec:
    """Where the spheres come from: a lattice, a random loose packing, or a file.

    Attributes:
        lattice: ``chain``, ``sc``, ``bcc``, ``fcc``, ``random`` (random polydisperse, loose, then
            compressed), or ``file`` (imported; see ``file``).
        n: number of spheres (chain, random).
        cells: lattice sites/unit cells (nx, ny, nz) (sc, bcc, fcc).
        diameter: (mean) sphere diameter (m).
        diameter_std: standard deviation of the diameters as a fraction of ``diameter`` (-), random only;
            the normal distribution is truncated.
        solid_fraction: solid fraction of the loose random packing before compression (-).
        aspect: box edge ratios (x, y, z) of the random packing (-).
        periodic: periodic axes (x, y, z); walls bound the others.
        axis: chain axis, 0 = x.
        seed: random seed (random).
        file: packing file (.npz from ``granetc pack``, or a LAMMPS/LIGGGHTS dump). A file with contact
            forces is a frozen packing: mechanics is skipped.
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
        need = {"chain": ("n", "diameter"), "sc": ("cells", "diameter"), "bcc": ("cells", "diameter"),
                "fcc": ("cells", "diameter"), "random": ("n", "diameter"), "file": ("file",)}[self.lattice]
        for k in need:
            if getattr(self, k) is None:
                raise ValueError(f"lattice = {self.lattice!r} needs {k!r}")
        if self.n is not None and self.n < 1:
            raise ValueError(f"n must be >= 1 sphere, got {self.n}")
        if self.cells is not None and min(self.cells) < 1:
            raise ValueError(f"cells must be >= 1 on every axis, got {list(self.cells)}")
        _finite_positive("diameter", self.diameter, "m")
        _finite_positive("diameter_std", self.diameter_std, "(fraction of the diameter)", allow_zero=True)
        if self.solid_fraction is not None and not (0.0 < self.solid_fraction < 0.74):
            raise ValueError(f"solid_fraction must be in (0, 0.74), got {self.solid_fraction}")
        if self.aspect is not None:
            for a in self.aspect:
                _finite_positive("aspect", a, "(-)")
        if self.axis is not None and self.axis not in (0, 1, 2):
            raise ValueError(f"axis must be 0, 1 or 2, got {self.axis}")
        if self.rough_pairs is not None:
            for p in self.rough_pairs:
                if p[0] == p[1] or min(p) < 0:
                    raise ValueError(f"rough_pairs entries must be two different sphere indices >= 0, got {list(p)}")


@dataclass(frozen=True, slots=True)
class LoadingSpec:
    """Mechanical loading (the ``stress`` argument of ``dem.compress``; gravity is [compression].gravity).

    Attributes:
        stress: target compressive wall stress (Pa): one number (isotropic) or [sx, sy, sz].
    """

    stress: float | tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.stress is not None:
            for s in (self.stress if isinstance(self.stress, tuple) else (self.stress,)):
                if not math.isfinite(s) or s <= 0:
                    raise ValueError(f"stress must be > 0 Pa (compressive positive), got {s!r}")

    @property
    def stress_xyz(self) -> tuple[float, float, float] | None:
        if self.stress is None:
            return None
        return self.stress if isinstance(self.stress, tuple) else (self.stress,) * 3


@dataclass(frozen=True, slots=True)
class OutputSpec:
    """What a run writes (into ``dir``; default ``out_<scene name>``).

    Attributes:
        dir: output directory, relative to the working directory.
        json: write summary.json.
        png: write PNG plots.
        vtu: write VTU files for ParaView.
        packing: write the final packing (.npz).
    """

    dir: str | None = None
    json: bool = True
    png: bool = True
    vtu: bool = True
    packing: bool = True


@dataclass(frozen=True, slots=True)
class LawSpec:
    """Which law to fit to a sweep's table (``granetc law fit`` options).

    Attributes:
        form: ``interp``, ``power``, ``series`` or ``constant`` (mean tensor of the table).
        file: file name of the saved law, inside the output directory.
    """

    form: str = "power"
    file: str = "law.json"

    def __post_init__(self) -> None:
        forms = ("interp", "power", "series", "constant")
        if self.form not in forms:
            raise ValueError(f"form {self.form!r} is not one of {', '.join(forms)}{suggest(self.form, forms)}")


@dataclass(frozen=True, slots=True)
class CompareSpec:
    """The multiscale vs DEM-only comparison: a DEM bed between a hot and a cold wall, and RVEs.

    The DEM bed is the ``[packing]`` (random) compressed to ``[loading].stress``; the RVEs are smaller
    random packings of the same material at the same stress, with border-region averages.

    Attributes:
        axis: heat-flow axis (0 = x) between the hot and the cold wall.
        hot_temperature: hot wall temperature (K).
        cold_temperature: cold wall temperature (K).
        slabs: number of slabs along ``axis`` in which particle temperatures are averaged.
        rve_n: spheres per RVE.
        rve_replicates: number of RVEs (different seeds) averaged into the law.
        mesh_cells: continuum cells along ``axis`` (the box is meshed with hexahedra/tetrahedra).
    """

    axis: int = 0
    hot_temperature: float = 283.0
    cold_temperature: float = 273.0
    slabs: int = 10
    rve_n: int = 500
    rve_replicates: int = 2
    mesh_cells: int = 20

    def __post_init__(self) -> None:
        if self.axis not in (0, 1, 2):
            raise ValueError(f"axis must be 0, 1 or 2, got {self.axis}")
        _finite_positive("hot_temperature", self.hot_temperature, "K")
        _finite_positive("cold_temperature", self.cold_temperature, "K")
        if self.hot_temperature <= self.cold_temperature:
            raise ValueError(f"hot_temperature ({self.hot_temperature} K) must exceed cold_temperature "
                             f"({self.cold_temperature} K)")
        for k in ("slabs", "rve_n", "rve_replicates", "mesh_cells"):
            if getattr(self, k) < 1:
                raise ValueError(f"{k} must be >= 1, got {getattr(self, k)}")
