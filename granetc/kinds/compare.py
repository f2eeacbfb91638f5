"""Multiscale vs DEM-only on the DEM reference bed (``kind = "compare"`` scenes, issue 13).

**DEM-only.** The reference bed is a column of spheres filled and settled under gravity with wall friction
(:func:`dem.column.settle_column`, ``[column]`` = :class:`dem.column.ColumnSpec`, default 20,000 spheres of
6 mm), cached on disk keyed by the column spec's fingerprint, the material and the resolved ``[compression]`` settings
(``[compare].cache_dir``; the cached bed is the saved bed, so results are identical with and without the
cache). Heating ``"lateral"`` (default): the side wall x-lo is hot, x-hi cold, the other walls adiabatic;
``"vertical"``: the bottom is hot and the servo lid cold (needs ``[column].surcharge > 0``). The steady
contact-network temperatures are solved (:func:`dem.profiles.bed_heat`); binned profiles of T, sigma_v,
sigma_h, solid fraction and coordination, each with its spread over sub-columns (:func:`dem.profiles.bed_profiles`),
are taken along the heat axis and along the height; the wall coefficient alpha_w of each heated wall is fitted
(:func:`dem.profiles.wall_coefficient`); ``windows`` cubes at several depths give the ETC tensor inside the
bed, next to the law's K at the window's stress and solid fraction: ``window_estimator = "in-situ"`` (default:
the whole bed solved three times with an affine border, each window's K from its volume-averaged flux and
fitted gradient, :func:`dem.profiles.in_situ_windows`) or ``"border"`` (each window cut out and solved with
border regions of its own, :func:`dem.profiles.window_etc`).

**Multiscale.** A sweep of periodic RVEs covering the bed's measured stress range (``[compare.sweep]``, a
``[sweep]`` table over defaults derived from the bed: the column's diameter and material, 4 log-spaced
stresses, 6 replicates of 300 spheres; ``packing = [{kind = "deposit"}]`` takes deposited RVEs instead:
poured under gravity into a cell periodic in x and y, measured on an interior slab, fitted on the slab's
measured stress) gives a law (``law_form``) through :func:`upscale.cache.cached_law`, computed once per
sweep spec; ``law_blend = "deposit"`` adds a second sweep of deposited RVEs (``[compare.blend_sweep]`` over the
sweep's table, its own cache key) whose law holds below ``law_blend_stress`` and is blended in log sigma into the
sweep's law up to its upper end (:class:`upscale.laws.BlendLaw`); the law is queried with the porosity clipped into its band and, for a power law, the stress
extrapolated (sigma^m) past its rungs; the continuum solver solves the bed's box with the stress field ``"dem"`` (the
measured sigma_v, sigma_h profile along the height, ``kind = "profile"``) or ``"janssen"`` (Janssen's
solution with the lateral ratio fitted to the measured sigma_v), the law at the normal stress on the heat axis
(``stress_measure = "heat_axis"``) and at its branches' porosity at that stress (``law_porosity``), and the
measured porosity up to the surface (``porosity_field``), once with Dirichlet walls and once with a Robin
condition h = alpha_w, ambient = the wall temperature, on the hot and the cold wall (and a third time with the
wall-zone model, ``wall_layer``). Lateral heating: the adiabatic side walls' layers, measured
(:func:`dem.profiles.side_wall_zone`), are a multiplier across y, the law then at the interior's porosity
(``side_wall_layer``; summary ``side_walls`` with the models without them).

Reported (summary.json): ``heat_flow_relative_error``, ``profile_max_error_K`` and
``profile_fraction_within_spread`` (each ``{"with_alpha_w", "without_alpha_w"}``: the continuum against the
DEM bins along the heat axis, sampled as the bins are: the mean of T_FE over the bin's particle centres,
"within" = inside the bin's spread over sub-columns; ``profile_fraction_within_particle_scatter``: inside
the scatter of the bin's particle temperatures about the profile, :func:`particle_scatter`),
``windows_fraction_within_spread`` (|k_window - k_law| <= 2 sqrt(s_law^2 +
s_window^2), s_window the RVE spread scaled to the window's spheres) and ``window_estimator``), ``time_s`` (``dem_only``: settling + heat + profiles, the settling time as recorded when the bed was
made; ``law``: sweep + fit as recorded when the law was made; ``multiscale_per_bed``: fields + one continuum
solve with alpha_w; plus every stage), the profiles, the windows and alpha_w. The continuum needs dolfinx.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from dem.effects import THERMAL_EFFECTS
from dem.profiles import exact_model_fraction_within_spread, profile_chi2, spread_at_scale

from ..scene import stages
from ..scene.files import save_figure
from ..scene.options import add_common_arguments, overrides
from ..scene.schema import build_dataclass, finite_positive, package_section
from ..scene.templates import MATERIAL, OUTPUT

__all__ = ["CompareSpec", "TransverseLaw", "slab_average", "particle_scatter", "default_cache_dir", "default_sweep",
           "fit_janssen"]

NAME = "compare"
SUMMARY = "the DEM reference bed (settled column) vs the multiscale answer (periodic-RVE law + continuum)"
SECTIONS = ("material", "column", "compression", "thermal", "compare", "output") + stages.path_sections() \
    + ("packing", "loading")  # the tables of the old spec: refused in build with a pointer to [column]
#: the layers this kind runs (dem.effects.LAYERS): the column settles under gravity with friction by itself
LAYERS = ("mechanics", "thermal")
#: a steady comparison (no transient); the column always settles with gravity and friction (settle_column)
EFFECTS = frozenset({"friction"}) | (THERMAL_EFFECTS - {"transient"})
#: the ``granetc compare`` command writes the scene's output directory (else only what its options ask for)
CLI_OUT_DIR = True
NEEDS = ("friction", "contact-conduction", "wall-conduction")
HEATINGS = ("lateral", "vertical")
#: how the law's tensor is used: as fitted, or projected onto transverse isotropy about z (TransverseLaw)
LAW_SYMMETRIES = ("none", "transverse")
#: how a power law's branches are interpolated in porosity: "at_stress" (their porosities at the query's stress,
#: ``PowerLaw.fit(porosity_at_stress=True)``) or "mean" (their mean porosities over the rungs, the form before)
LAW_POROSITIES = ("at_stress", "mean")
#: the continuum's porosity field: "bulk" (the bins beyond wall_margin of the heated walls get their mean, the
#: others their own), "heat_axis" (each bin its own: the profile along the heat axis) or "height" (lateral
#: heating: the bulk's profile along the height, uniform across)
POROSITY_FIELDS = ("bulk", "heat_axis", "height")
#: the law at low stress (``[compare].law_blend``): "none" (the sweep's law everywhere) or "deposit" (a law of
#: deposited RVEs below ``law_blend_stress``, blended in log sigma into the sweep's law: upscale.laws.BlendLaw)
LAW_BLENDS = ("none", "deposit")
#: the default band of the blend (Pa, the law's stress variable): up to 450 Pa the deposits' advantage over the
#: periodic RVEs is measured against the bed's surface windows (280-420 Pa), from 2 kPa the periodic law against
#: the bulk's (2.1-3.0 kPa); the two laws' k cross at ~1.2 kPa, near the band's geometric mean (949 Pa)
LAW_BLEND_STRESS = (450.0, 2000.0)
STRESS_FIELDS = ("dem", "janssen")
#: the environment variable naming the default cache directory (else ~/.cache/granetc)
CACHE_ENV = "GRANETC_CACHE_DIR"
BED_CACHE_VERSION = 1
#: compression friction of the default sweep's loose packing branch (-)
LOOSE_BRANCH_FRICTION = 2.0
#: the least interior (mean diameters) across y that the side walls' layers are measured against: the column's
#: width less wall_margin at each side wall. The 7 d test column (wall_margin 1.5 d: 4 d of interior) scatters
#: 2.7-7.5 W/(m K) slab to slab there and its layers moved the heat flow to -5.4 % (+1.0 % without); the 15 d
#: reference bed (11 d of interior) measures the interior's k_x to the law's 1-2 % (docs/scenes.md)
MIN_SIDE_INTERIOR_DIAMETERS = 6.0


def default_cache_dir() -> Path:
    """``$GRANETC_CACHE_DIR``, else ``~/.cache/granetc``."""
    env = os.environ.get(CACHE_ENV)
    return Path(env).expanduser() if env else Path.home() / ".cache" / "granetc"


@dataclass(frozen=True, slots=True)
class CompareSpec:
    """The comparison on the reference bed (``[compare]``).

    Attributes:
        heating: ``"lateral"`` (hot wall x-lo, cold wall x-hi; no lid needed) or ``"vertical"`` (hot bottom,
            cold lid; needs ``[column].surcharge > 0``).
        hot_temperature: hot wall temperature (K).
        cold_temperature: cold wall temperature (K).
        bins: bins of the profiles along the heat axis.
        height_bins: bins of the profiles along the height (stress, solid fraction, coordination).
        groups: sub-columns of the cross-section whose bin means give the spread (std, ddof = 1).
        spread_groups: a finer split of the cross-section (more than ``groups``) for the spread's statistics: the
            same spread estimated with spread_groups - 1 degrees of freedom (``dem.profiles.spread_at_scale``),
            and the standard error of each bin's mean for the profile's chi-square (``dem.profiles.profile_chi2``).
        wall_margin: bins farther than this many mean diameters from both heated walls make the bulk line of
            the alpha_w fit.
        wall_layer: thickness delta of the wall-zone model's near-wall layer (mean diameters, at most
            ``wall_margin``; 0: no wall-zone model). Each heated wall gets a film alpha_film and a layer whose
            conductivity is layer_ratio times the law's, both measured from the DEM bed
            (:func:`dem.profiles.wall_zone`); reported under ``wall_zone`` next to the two-parameter model.
        side_wall_layer: thickness of the layer the continuum gets along each adiabatic side wall (the y walls,
            parallel to the heat flow of lateral heating; mean diameters, at most ``wall_margin``; 0: none). Its
            conductivity ratio to the interior is measured from the DEM solve (:func:`dem.profiles.side_wall_zone`:
            the band within ``wall_margin`` of the wall conducts what this layer at that ratio does), and with it
            the law takes the interior's porosity (farther than ``wall_margin`` from the side walls) instead of
            the section's: the side walls' looser layers count once, in the layer. Vertical heating: not used.
        windows: ETC windows at evenly spaced depths (0: none).
        window_size: side of the cubic windows (mean diameters).
        window_border: thickness of the border regions (mean diameters): the whole bed's affine border for
            ``window_estimator = "in-situ"``, each window's own for ``"border"`` (the ETC is measured inside).
        window_estimator: ``"in-situ"`` (default) or ``"border"`` (``dem.profiles.WINDOW_ESTIMATORS``).
        stress: the continuum's stress field: ``"dem"`` (the measured profile along the height) or
            ``"janssen"`` (Janssen fitted to it).
        stress_measure: the scalar of (sigma_v, sigma_h) the law takes (``continuum`` ``stress.measure``):
            ``"heat_axis"`` (default: the normal stress on the heat axis, sigma_h for lateral heating and sigma_v
            for vertical; the windows' trace(K)/3 against the law at the mean stress): periodic RVEs compressed
            to the bed's (sigma_h, sigma_h, sigma_v), sigma_h / sigma_v = 0.75, conduct across 4-5 % less than
            isotropic ones at the same mean stress, as the isotropic law at sigma_h does (docs/scenes.md); or
            "mean" (sigma_v + 2 sigma_h)/3 (the RVEs' own, the default of rounds 4-6), "vertical", "horizontal",
            "max", "min", also used for the windows' law values.
        law_stress_ratio: sigma_h / sigma_v of the law's RVEs (``upscale.SweepSpec.stress_ratio``): ``1``
            (default: isotropic RVEs; with ``stress_measure = "heat_axis"`` the isotropic law read at sigma_h),
            ``"bed"`` (the DEM bed's measured ratio, sum of sigma_h / sum of sigma_v over the height bins, to 0.01)
            or a number > 0. Not 1: the sweep's stress is the RVEs' mean stress, the law's tensor carries the
            anisotropy and ``heat_axis`` reads it at the bed's mean stress (sigma_v + 2 sigma_h)/3: K_xx is the
            heated axis's own.
        law_form: the law fitted to the sweep (``upscale.laws.FIT_FORMS``).
        law_blend: ``"none"`` (default: the sweep's law at every stress) or ``"deposit"``: a second sweep of
            deposited RVEs (``blend_sweep``) gives a law for low stress, blended into the sweep's law across
            ``law_blend_stress`` (:class:`upscale.laws.BlendLaw`: a smoothstep in log sigma; the RVEs' spread blended
            with the same weight). Near the free surface a poured bed keeps its deep coordination, a deposit has
            it, an isotropically compressed periodic RVE does not (docs/scenes.md).
        law_blend_stress: (lo, hi) (Pa, in the law's stress variable): the deposit law below lo, the sweep's law
            above hi (default :data:`LAW_BLEND_STRESS`).
        blend_sweep: a ``[sweep]`` table over the deposit sweep's defaults (the sweep's table with
            ``packing = [{kind = "deposit"}]``); cached and keyed as the sweep is (its own key). Only with
            ``law_blend = "deposit"``.
        law_porosity: ``"at_stress"`` (default; a power law's branches interpolated by their porosities at the
            query's stress, :class:`upscale.laws.PowerLaw` ``porosity_at_stress``) or ``"mean"`` (by their mean
            porosities over the rungs: the form of rounds 4-6). Other law forms: not used.
        porosity_field: the continuum's porosity (the section's, or the interior's with ``side_wall_layer``, up to
            the measured surface): ``"bulk"`` (default: the bins beyond ``wall_margin`` of the heated walls get
            their mean, the near-wall bins their own; the two-parameter and wall-zone models give those the bulk's
            too), ``"heat_axis"`` (every bin its own: the profile of rounds 4-6, whose bin-to-bin sampling noise,
            +-0.005, the law's branches turn into +-4 % of k) or ``"height"`` (lateral heating: the bulk's profile
            along the height, uniform across). Vertical heating: always the profile along the heat axis.
        law_symmetry: ``"none"`` (default: the law's tensor as fitted) or ``"transverse"`` (projected onto
            transverse isotropy about z, :class:`TransverseLaw`: exact for deposits, whose ensemble is symmetric
            about the gravity axis; removes the replicates' noise in K_xx - K_yy and the off-diagonal terms).
        mesh_cells: continuum cells along the heat axis.
        mesh_cells_height: continuum cells along the height for lateral heating (the stress varies with it).
        cache: keep the bed and the law in ``cache_dir`` (False: make both afresh in a temporary directory).
        cache_dir: the cache directory; default ``$GRANETC_CACHE_DIR``, else ``~/.cache/granetc``.
        workers: sweep worker processes (1: in this process; default: one per core).
        sweep: a ``[sweep]`` table (``upscale.SweepSpec``) over the defaults of :func:`default_sweep`.
    """

    heating: str = "lateral"
    hot_temperature: float = 283.0
    cold_temperature: float = 273.0
    bins: int = 16
    height_bins: int = 10
    groups: int = 4
    spread_groups: int = 16
    wall_margin: float = 2.0
    wall_layer: float = 1.0
    side_wall_layer: float = 1.0
    windows: int = 3
    window_size: float = 6.0
    window_border: float = 1.0
    window_estimator: str = "in-situ"
    stress: str = "dem"
    stress_measure: str = "heat_axis"
    law_form: str = "power"
    law_stress_ratio: float | str = 1.0
    law_symmetry: str = "none"
    law_porosity: str = "at_stress"
    law_blend: str = "none"
    law_blend_stress: tuple[float, float] = LAW_BLEND_STRESS
    porosity_field: str = "bulk"
    mesh_cells: int = 48
    mesh_cells_height: int = 12
    cache: bool = True
    cache_dir: str | None = None
    workers: int | None = None
    sweep: Mapping[str, Any] = field(default_factory=dict)
    blend_sweep: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from upscale.laws import FIT_FORMS

        from continuum.config import STRESS_MEASURES
        from dem.profiles import WINDOW_ESTIMATORS

        for name, choices in (("heating", HEATINGS), ("stress", STRESS_FIELDS), ("law_form", tuple(FIT_FORMS)),
                              ("stress_measure", STRESS_MEASURES + ("heat_axis",)),
                              ("window_estimator", WINDOW_ESTIMATORS),
                              ("law_symmetry", LAW_SYMMETRIES), ("law_porosity", LAW_POROSITIES),
                              ("law_blend", LAW_BLENDS),
                              ("porosity_field", POROSITY_FIELDS)):
            if getattr(self, name) not in choices:
                raise ValueError(f"[compare].{name} must be one of {', '.join(map(repr, choices))}, "
                                 f"got {getattr(self, name)!r}")
        r = self.law_stress_ratio
        if isinstance(r, str):
            if r != "bed":
                raise ValueError(f"[compare].law_stress_ratio must be \"bed\" (the bed's measured sigma_h / sigma_v) "
                                 f"or a number > 0, got {r!r}")
        else:
            finite_positive("[compare].law_stress_ratio", r, "(sigma_h / sigma_v)")
            object.__setattr__(self, "law_stress_ratio", float(r))
        if self.law_stress_ratio != 1.0 and "stress_ratio" in self.sweep:
            raise ValueError("[compare].law_stress_ratio sets the sweep's stress_ratio: remove "
                             "[compare.sweep].stress_ratio")
        finite_positive("[compare].hot_temperature", self.hot_temperature, "K")
        finite_positive("[compare].cold_temperature", self.cold_temperature, "K")
        if self.hot_temperature <= self.cold_temperature:
            raise ValueError(f"[compare].hot_temperature ({self.hot_temperature} K) must exceed cold_temperature "
                             f"({self.cold_temperature} K)")
        for k, least in (("bins", 4), ("height_bins", 2), ("groups", 2), ("windows", 0), ("mesh_cells", 2),
                         ("mesh_cells_height", 1)):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, int) or v < least:
                raise ValueError(f"[compare].{k} must be an integer >= {least}, got {v!r}")
        if isinstance(self.spread_groups, bool) or not isinstance(self.spread_groups, int) \
                or self.spread_groups <= self.groups:
            raise ValueError(f"[compare].spread_groups must be an integer above groups ({self.groups}), "
                             f"got {self.spread_groups!r}")
        finite_positive("[compare].wall_margin", self.wall_margin, "mean diameters")
        if isinstance(self.wall_layer, bool) or not isinstance(self.wall_layer, (int, float)) \
                or not 0.0 <= self.wall_layer <= self.wall_margin:
            raise ValueError(f"[compare].wall_layer must be a number of mean diameters in [0, wall_margin = "
                             f"{self.wall_margin:g}] (0: no wall-zone model), got {self.wall_layer!r}")
        if isinstance(self.side_wall_layer, bool) or not isinstance(self.side_wall_layer, (int, float)) \
                or not 0.0 <= self.side_wall_layer <= self.wall_margin:
            raise ValueError(f"[compare].side_wall_layer must be a number of mean diameters in [0, wall_margin = "
                             f"{self.wall_margin:g}] (0: no side-wall layer), got {self.side_wall_layer!r}")
        finite_positive("[compare].window_size", self.window_size, "mean diameters")
        finite_positive("[compare].window_border", self.window_border, "mean diameters")
        if self.window_estimator == "border" and not 2.0 * self.window_border < self.window_size:
            raise ValueError(f"[compare].window_border ({self.window_border:g}) must be less than half the "
                             f"window_size ({self.window_size:g} mean diameters): the ETC is measured inside it")
        if not isinstance(self.cache, bool):
            raise ValueError(f"[compare].cache must be true or false, got {self.cache!r}")
        if self.cache_dir is not None and not (isinstance(self.cache_dir, str) and self.cache_dir):
            raise ValueError(f"[compare].cache_dir must be a directory path, got {self.cache_dir!r}")
        if self.workers is not None and (isinstance(self.workers, bool) or not isinstance(self.workers, int)
                                         or self.workers < 1):
            raise ValueError(f"[compare].workers must be an integer >= 1, got {self.workers!r}")
        if not isinstance(self.sweep, Mapping):
            raise ValueError("[compare].sweep must be a table (a [sweep] table: stress, n_particles, replicates, ...)")
        bs = self.law_blend_stress
        if not (len(bs) == 2 and all(math.isfinite(v) and v > 0 for v in bs) and bs[0] < bs[1]):
            raise ValueError(f"[compare].law_blend_stress must be two stresses 0 < lo < hi (Pa), got {list(bs)!r}")
        if not isinstance(self.blend_sweep, Mapping):
            raise ValueError("[compare].blend_sweep must be a table (a [sweep] table over the deposit sweep's defaults)")
        if self.blend_sweep and self.law_blend == "none":
            raise ValueError("[compare].blend_sweep is read only with law_blend = \"deposit\": set it, or remove "
                             "[compare.blend_sweep]")

    @property
    def axis(self) -> int:
        """The heat axis: 0 (x) for lateral heating, 2 (z) for vertical."""
        return 0 if self.heating == "lateral" else 2

    @property
    def continuum_stress_measure(self) -> str:
        """The continuum's ``stress.measure``: ``heat_axis`` is the normal stress on the heat axis (sigma_h for
        lateral heating, sigma_v for vertical; with an anisotropic law, ``law_stress_ratio`` not 1, the mean stress:
        the law's own variable, its tensor the heat axis's K)."""
        if self.stress_measure != "heat_axis":
            return self.stress_measure
        if self.law_stress_ratio != 1.0:
            return "mean"
        return "horizontal" if self.heating == "lateral" else "vertical"

    @property
    def window_stress_measure(self) -> str:
        """The stress the windows' trace(K)/3 is compared at: the mean for ``heat_axis``, else stress_measure."""
        return "mean" if self.stress_measure == "heat_axis" else self.stress_measure

    @property
    def delta_t(self) -> float:
        return self.hot_temperature - self.cold_temperature


# ------------------------------------------------------------------------------------------- build
def default_sweep(column, material, effects: frozenset[str], stress_range: tuple[float, float] | None = None
                  ) -> dict[str, Any]:
    """The ``[sweep]`` table the multiscale side runs by default: periodic RVEs of the column's spheres and
    material, ``stress_range`` (Pa; the bed's measured mean stresses) in 4 log-spaced steps, two packing branches
    (compressed with the material's friction, and with friction 2: looser), 6 replicates of 300 spheres,
    seeded by the column's seed, with the scene's thermal effects (walls aside)."""
    lo, hi = stress_range if stress_range is not None else (1.0e3, 1.0e4)
    return {"name": "compare-law", "stress": {"min": float(lo), "max": float(hi), "num": 4},
            "diameter": [float(column.diameter)], "diameter_std": float(column.diameter_std),
            "material": [{k: v for k, v in dataclasses.asdict(material).items()}],
            # 6 replicates (48 RVEs, ~7 s at load 5): with 3 the law's realisation moved the 3 seeds' heat flow by up
            # to 1.8 points (docs/scenes.md, round 8)
            "n_particles": 300, "replicates": 6, "seed": int(column.seed),
            # the material's friction (dense) and a loose branch: a poured bed is looser than an isotropically
            # compressed periodic cell, so the law's porosity range should reach towards the bed's. No frictionless
            # (dense) branch: its RVEs (porosity 0.32-0.35, coordination 6.5-7.3) are not the bed's dense windows
            # (porosity 0.36-0.39 from sampling, coordination 5.2-5.4, as this branch's); with it the bulk windows
            # went from -7..+5 % to -17..+4 % of the law, the surface ones stayed +19..+21 % (docs/scenes.md)
            # A third, looser branch (friction 2 from a generation solid fraction 0.15: porosity 0.437 at 300 Pa,
            # 0.410 at 2.8 kPa; friction 5, 20, 1000 reach no more than friction 2's 0.43 / 0.40) covers the bed's
            # bulk bins (0.412-0.429) but its k at equal stress is friction 2's within +1..-3 %, and on the 3 seeds
            # it moved the heat flow by -0.2..-0.6 points and made the bulk profile's chi-square worse (p 0.5 /
            # 0.17 / 0.054 -> 0.14 / 0.003 / 0.017): not the default (docs/scenes.md, "The law's porosity band")
            "packing": [{"kind": "random"}, {"kind": "random", "friction": LOOSE_BRANCH_FRICTION}],
            "periodic": [True, True, True], "thermal": {"bc": "periodic"},
            "compression": {},
            "mechanics_effects": ["friction"],
            "thermal_effects": sorted(effects & THERMAL_EFFECTS - {"wall-conduction", "transient"})}


def _sweep_table(cmp: CompareSpec, column, material, effects, stress_range, stress_ratio: float = 1.0
                 ) -> dict[str, Any]:
    base = default_sweep(column, material, effects, stress_range)
    if stress_ratio != 1.0:
        base["stress_ratio"] = float(stress_ratio)
    user = dict(cmp.sweep)
    out = {**base, **user}
    for key in ("thermal", "compression"):
        if key in user and isinstance(user[key], Mapping):
            out[key] = {**base[key], **dict(user[key])}
    return out


def _blend_sweep_table(cmp: CompareSpec, column, material, effects, stress_range) -> dict[str, Any]:
    """The deposit sweep of ``law_blend = "deposit"``: the sweep's table (its defaults and ``[compare.sweep]``) with
    ``packing = [{kind = "deposit"}]`` and no stress ratio (a deposit's lid sets sigma_v alone), then
    ``[compare.blend_sweep]`` over it."""
    base = _sweep_table(cmp, column, material, effects, stress_range)
    base["packing"] = [{"kind": "deposit"}]
    user = dict(cmp.blend_sweep)
    out = {**base, **user}
    for key in ("thermal", "compression"):
        if key in user and isinstance(user[key], Mapping):
            out[key] = {**base[key], **dict(user[key])}
    return out


def check_side_interior(cmp: CompareSpec, column) -> None:
    """Refuse the side walls' layers on a column too narrow to measure them against an interior: lateral heating
    with ``side_wall_layer > 0`` needs ``width - 2 wall_margin >= MIN_SIDE_INTERIOR_DIAMETERS`` mean diameters."""
    if cmp.heating != "lateral" or cmp.side_wall_layer == 0 or column.periodic_sides:
        return
    interior = column.side / column.diameter - 2.0 * cmp.wall_margin
    if interior < MIN_SIDE_INTERIOR_DIAMETERS:
        raise ValueError(f"[compare].side_wall_layer = {cmp.side_wall_layer:g} needs an interior to measure the "
                         f"side walls' layers against: the column is {column.side / column.diameter:.3g} mean "
                         f"diameters wide, {interior:.3g} d after wall_margin = {cmp.wall_margin:g} d at each side "
                         f"wall, less than {MIN_SIDE_INTERIOR_DIAMETERS:g} d; set [compare].side_wall_layer = 0 "
                         f"or widen [column].width")


def build(data, effects, *, name, base_dir) -> dict:
    from dem import CompressionSettings
    from dem.column import ColumnSpec
    from upscale import SweepSpec

    from ..scene.core import check_effect_parameters
    from ..scene.schema import build_material, OutputSpec

    for old in ("packing", "loading"):
        if old in data:
            raise ValueError(f"[{old}] is not read by kind = 'compare': the DEM bed is the settled column [column] "
                             "(dem.column.ColumnSpec: n, diameter, width, wall_friction, surcharge, seed) under its "
                             "own weight; remove it")
    check_effect_parameters(NAME, data, effects, NEEDS)
    material = build_material(data.get("material", "zhang2011"), base_dir)
    if "rough-contact" in effects:
        if not material.roughness > 0:
            raise ValueError("effect 'rough-contact' needs [material].roughness > 0 (m), the RMS surface roughness")
    column_table = data.get("column", {})
    if not isinstance(column_table, Mapping):
        raise ValueError("[column] must be a table (dem.column.ColumnSpec: n, diameter, width, ...)")
    column = ColumnSpec.from_mapping(dict(column_table))
    stages.check_memory(int(column.n), "[column]")
    cmp = build_dataclass(CompareSpec, data.get("compare", {}), "[compare]")
    check_side_interior(cmp, column)
    if cmp.heating == "vertical" and not column.surcharge > 0:
        raise ValueError("[compare].heating = \"vertical\" needs a lid: set [column].surcharge > 0 (Pa), or use "
                         "heating = \"lateral\"")
    compression = None
    if data.get("compression"):
        compression = package_section("compression", CompressionSettings, data["compression"])
    thermal = dict(data.get("thermal") or {})
    for key in ("bc", "directions", "delta_t", "t0"):
        if key in thermal:
            raise ValueError(f"[thermal].{key} is set by the comparison itself (walls on the heat axis for the "
                             "bed, border regions for the windows, periodic RVEs for the law); remove it")
    bed_thermal, _ = stages.thermal_section(
        {"thermal": {**thermal, "bc": "walls", "directions": "xyz"[cmp.axis], "delta_t": cmp.delta_t,
                     "t0": 0.5 * (cmp.hot_temperature + cmp.cold_temperature)}}, effects)
    window_thermal, _ = stages.thermal_section({"thermal": {**thermal, "bc": "border", "directions": "xyz"}},
                                               effects - {"wall-conduction"})
    # the sweep table: validated now with a placeholder stress range (the real one comes from the bed)
    main = SweepSpec.from_mapping(_sweep_table(cmp, column, material, effects, None,
                                               0.75 if cmp.law_stress_ratio == "bed" else cmp.law_stress_ratio))
    if cmp.law_blend == "deposit":
        if any(pk.kind == "deposit" for pk in main.packing):
            raise ValueError("[compare].law_blend = \"deposit\" blends a deposit law into the sweep's: the sweep is "
                             "deposits already; set law_blend = \"none\" or give [compare.sweep] periodic packings")
        SweepSpec.from_mapping(_blend_sweep_table(cmp, column, material, effects, None))
    return {"material": material, "column": column, "compression": compression, "compare": cmp,
            "thermal": bed_thermal, "window_thermal": window_thermal,
            "path_settings": stages.path_settings_section(data, effects),
            "output": build_dataclass(OutputSpec, data.get("output", {}), "[output]")}


def default_out_dir(scene):
    return scene.output.dir


# ------------------------------------------------------------------------------------------- helpers
def slab_average(coord: np.ndarray, values: np.ndarray, lo: float, hi: float, n: int,
                 weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weighted mean of ``values`` in ``n`` equal slabs of [lo, hi] along one coordinate.

    Args:
        coord ((N,) ndarray): coordinate of each particle along the slab axis (m).
        values ((N,) ndarray): value per particle; NaN entries are skipped.
        lo, hi: slab range (m).
        n: number of slabs.
        weights ((N,) ndarray): weights (e.g. r^3); default 1.

    Returns:
        (centres (n,) m, weighted mean coordinate per slab (n,) m, mean value per slab (n,)); empty slabs NaN.
    """
    coord = np.asarray(coord, dtype=float)
    values = np.asarray(values, dtype=float)
    w = np.ones_like(values) if weights is None else np.asarray(weights, dtype=float)
    edges = np.linspace(lo, hi, n + 1)
    idx = np.clip(np.searchsorted(edges, coord, side="right") - 1, 0, n - 1)
    ok = np.isfinite(values)
    wsum = np.bincount(idx[ok], weights=w[ok], minlength=n)
    vsum = np.bincount(idx[ok], weights=(w * values)[ok], minlength=n)
    xsum = np.bincount(idx[ok], weights=(w * coord)[ok], minlength=n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 0.5 * (edges[1:] + edges[:-1]), xsum / wsum, vsum / wsum


def particle_scatter(coord: np.ndarray, temperatures: np.ndarray, lo: float, hi: float, means: np.ndarray,
                     x_means: np.ndarray) -> np.ndarray:
    """(bins,) the particle-scale scatter of each bin (K): the std (ddof = 1) of its particles' temperatures about
    the bins' mean profile through the bin (the bin's mean plus the profile's local slope times the particle's
    offset from the bin's mean coordinate, so the gradient across a bin is not counted as scatter). This is the
    spread a particle's temperature has around the continuum field, against the sub-column spread of the bin
    means (``Profile.std``), which says how well the bin's mean is known."""
    coord = np.asarray(coord, float)
    t = np.asarray(temperatures, float)
    n = len(means)
    idx = np.floor((coord - lo) / (hi - lo) * n).astype(np.int64)
    ok = np.isfinite(t) & (idx >= 0) & (idx < n)
    good = np.isfinite(means) & np.isfinite(x_means)
    slope = np.full(n, np.nan)
    if good.sum() >= 2:
        slope[good] = np.gradient(np.asarray(means, float)[good], np.asarray(x_means, float)[good])
    i = idx[ok]
    r = t[ok] - (np.asarray(means, float)[i] + slope[i] * (coord[ok] - np.asarray(x_means, float)[i]))
    cnt = np.bincount(i, minlength=n)[:n].astype(float)
    ss = np.bincount(i, weights=r * r, minlength=n)[:n]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(cnt > 1, np.sqrt(ss / (cnt - 1)), np.nan)


def _stable_key(*parts: Any) -> str:
    text = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def fit_janssen(depth: np.ndarray, sigma_v: np.ndarray, sigma_h: np.ndarray, *, bulk_density: float,
                gravity: float, hydraulic_radius: float, surcharge: float = 0.0) -> tuple[float, float]:
    """Janssen's solution fitted to measured stresses at ``depth`` (m) below the top: returns
    ``(lateral_ratio K, wall_friction mu)`` (-).

    K is the least-squares ratio of sigma_h = K sigma_v over the bins; mu is then the mobilised wall friction
    whose sigma_v(depth) (``continuum.fields.janssen_stress``) fits the measured sigma_v best in least
    squares (bounded to 0 ... 10; a wall friction that is not fully mobilised gives mu below the contact value).
    """
    from scipy.optimize import minimize_scalar

    from continuum.fields import janssen_stress

    d, sv, sh = (np.asarray(v, float) for v in (depth, sigma_v, sigma_h))
    ok = np.isfinite(d) & np.isfinite(sv) & np.isfinite(sh)
    if ok.sum() < 2:
        raise ValueError("a Janssen fit needs the stresses in at least two height bins")
    K = float(np.sum(sh[ok] * sv[ok]) / np.sum(sv[ok] ** 2))
    if not K > 0:
        raise ValueError("a Janssen fit needs compressive stresses (sigma_h / sigma_v > 0)")

    def cost(mu):
        model, _ = janssen_stress(d[ok], bulk_density=bulk_density, gravity=gravity, wall_friction=mu,
                                  lateral_ratio=K, hydraulic_radius=hydraulic_radius, surcharge=surcharge)
        return float(np.sum((model - sv[ok]) ** 2))

    res = minimize_scalar(cost, bounds=(0.0, 10.0), method="bounded", options={"xatol": 1e-7})
    return K, float(res.x)


def _profile_dict(p) -> dict[str, Any]:
    return {"name": p.name, "unit": p.unit, "centres_m": p.centres, "mean": p.mean, "std": p.std, "count": p.count}


# ------------------------------------------------------------------------------------------- the DEM bed
def _bed(scene, cache_root: Path | None, progress: bool) -> tuple[Any, dict[str, Any]]:
    """The settled column: loaded from the cache, or settled (and saved there)."""
    from dem import CompressionSettings
    from dem.column import ColumnBed, settle_column, settle_settings_key

    spec = scene.column
    # the resolved settings, not the table as written: a changed default must not reuse an old bed (and the
    # settings the settling does not read are left out: their defaults may change without re-settling)
    key = _stable_key(BED_CACHE_VERSION, spec.fingerprint(), dataclasses.asdict(scene.material),
                      settle_settings_key(scene.compression))
    path = None if cache_root is None else cache_root / "beds" / f"column-{key}.npz"
    t0 = time.perf_counter()
    if path is not None and path.is_file():
        bed = ColumnBed.load(path)
        return bed, {"cached": True, "key": key, "file": str(path), "load_s": time.perf_counter() - t0}
    if progress:
        from dem import CompressionSettings

        printer = stages._progress_printer(f"column {spec.n} spheres", scene.compression or CompressionSettings())
    else:
        printer = None
    bed = settle_column(spec, scene.material, settings=scene.compression, progress=printer)
    if not bed.result.converged and not scene.output.allow_unconverged:
        raise ValueError(f"the column of {spec.n} spheres did not settle to a static state; raise "
                         "[compression] limits (max_steps) or set [output].allow_unconverged = true")
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        bed.save(path)
    return bed, {"cached": False, "key": key, "file": None if path is None else str(path),
                 "settle_s": time.perf_counter() - t0}


def _walls(bed, axis: int) -> tuple[float, float]:
    """(lo, hi) (m) of the bed along ``axis``: the box, or bottom .. surface along z."""
    p = bed.packing
    lo = float(p.box_lo[axis])
    hi = float(p.box_hi[axis]) if axis != 2 else lo + float(bed.surface_height)
    return lo, hi


def _region(bed, axis: int, side_margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The cross-section the heat-axis profiles span: the box up to the measured surface (lateral heating), and
    with ``side_margin`` (m) > 0 only the interior that far from the side walls (y)."""
    p = bed.packing
    lo, hi = np.array(p.box_lo, float), np.array(p.box_hi, float)
    if axis != 2:
        hi[2] = lo[2] + float(bed.surface_height)
        lo[1 - axis] += side_margin
        hi[1 - axis] -= side_margin
    return lo, hi


def _dem_side(scene, bed) -> dict[str, Any]:
    from dem.profiles import bed_heat, bed_profiles, side_wall_zone, wall_coefficient, wall_zone

    cmp = scene.compare
    a = cmp.axis
    p, c = bed.packing, bed.contacts
    t0 = time.perf_counter()
    heat = bed_heat(bed, scene.material, axis=a, hot_temperature=cmp.hot_temperature,
                    cold_temperature=cmp.cold_temperature, effects=scene.effects & THERMAL_EFFECTS,
                    settings=scene.thermal, path_settings=scene.path_settings)
    t1 = time.perf_counter()
    lo, hi = _walls(bed, a)
    zlo, zhi = _walls(bed, 2)
    # the bins' volume ends at the measured surface (not at the box top above it)
    r_lo, r_hi = _region(bed, a)
    along = bed_profiles(p, c, axis=a, bins=cmp.bins, lo=lo, hi=hi, temperatures=heat.temperatures,
                         groups=cmp.groups, region_lo=r_lo, region_hi=r_hi)
    height = bed_profiles(p, c, axis=2, bins=cmp.height_bins, lo=zlo, hi=zhi,
                          temperatures=heat.temperatures if a == 2 else None, groups=cmp.groups)
    # the finer split of the cross-section: the spread's statistics (its std of T only)
    fine_std = bed_profiles(p, c, axis=a, bins=cmp.bins, lo=lo, hi=hi, temperatures=heat.temperatures,
                            groups=cmp.spread_groups, region_lo=r_lo, region_hi=r_hi)["T"].std
    # the mean particle coordinate of each heat-axis bin (where the continuum is sampled)
    _, x_mean, _ = slab_average(p.positions[:, a], heat.temperatures, lo, hi, cmp.bins)
    scatter = particle_scatter(p.positions[:, a], heat.temperatures, lo, hi, along["T"].mean, x_mean)
    t2 = time.perf_counter()
    walls = {}
    for side in ("hot", "cold"):
        w = wall_coefficient(p, heat, side=side, bins=cmp.bins, margin=cmp.wall_margin)
        walls[side] = w
    # the wall-zone model's film and layer of each heated wall; a bed whose first bin does not resolve them is
    # reported (the reason), not run
    zones: dict[str, Any] | None = None
    zone_error = None
    if cmp.wall_layer > 0:
        try:
            zones = {side: wall_zone(p, heat, side=side, bins=cmp.bins, margin=cmp.wall_margin,
                                     layer=cmp.wall_layer) for side in ("hot", "cold")}
        except ValueError as exc:
            zones, zone_error = None, str(exc)
    t3 = time.perf_counter()
    # the side walls' layers (lateral heating) and the interior's porosity profile the law then takes
    side, side_error, along_interior = None, None, None
    d = 2.0 * float(np.mean(p.radii))
    if cmp.side_wall_layer > 0 and a != 2:
        try:
            side = side_wall_zone(p, c, scene.material, heat, surface_height=bed.surface_height,
                                  wall_margin=cmp.wall_margin, margin=cmp.wall_margin, layer=cmp.side_wall_layer,
                                  effects=scene.effects & THERMAL_EFFECTS, settings=scene.thermal,
                                  path_settings=scene.path_settings)
            i_lo, i_hi = _region(bed, a, cmp.wall_margin * d)
            along_interior = bed_profiles(p, c, axis=a, bins=cmp.bins, lo=lo, hi=hi, groups=cmp.groups,
                                          region_lo=i_lo, region_hi=i_hi)
        except ValueError as exc:
            side, side_error = None, str(exc)
    # the bulk's porosity along the height (beyond wall_margin of the heated walls; the interior's with side layers)
    height_phi = {}
    if a != 2:
        for key, margin in (("section", 0.0), ("interior", cmp.wall_margin * d)):
            h_lo, h_hi = _region(bed, a, margin)  # across y: the section or the interior (z: the profile's own)
            h_lo[a], h_hi[a] = float(p.box_lo[a]) + cmp.wall_margin * d, float(p.box_hi[a]) - cmp.wall_margin * d
            height_phi[key] = bed_profiles(p, c, axis=2, bins=cmp.height_bins, lo=zlo, hi=zhi, groups=cmp.groups,
                                           region_lo=h_lo, region_hi=h_hi)["solid_fraction"]
    t4 = time.perf_counter()
    return {"height_phi": height_phi, "heat": heat, "along": along, "height": height, "x_mean": x_mean, "scatter": scatter, "walls": walls,
            "spread": {"groups": cmp.groups, "fine_groups": cmp.spread_groups, "fine_std": fine_std},
            "zones": zones, "zone_error": zone_error, "lo": lo, "hi": hi,
            "side": side, "side_error": side_error, "along_interior": along_interior,
            "timings": {"dem_heat": t1 - t0, "dem_profiles": t2 - t1, "dem_wall_coefficient": t3 - t2,
                        "dem_side_walls": t4 - t3}}


def _window_state(packing, contacts, lo, hi) -> dict[str, float]:
    """The window's own state: its Love-Weber stress with the branch segments cut by its faces (the weighting
    of the in-situ flux), sigma = (1/V) sum_c f_c F_n l (x) l / |l|, f_c the fraction of the segment between
    the two centres inside the window (compressive positive, Pa; counting only the contacts with both centres
    inside would leave out the contacts through the faces: ~30 % of a 6-diameter cube's), and its porosity
    (1 - the volume of the spheres with centres inside / V: the spheres cut by the faces in and out balance on
    average)."""
    from dem.frozen import crop
    from dem.profiles import segment_fractions

    sub, keep = crop(packing, lo, hi)
    vol = float(np.prod(np.asarray(hi, float) - np.asarray(lo, float)))
    br = np.asarray(contacts.branch, float)
    frac = segment_fractions(packing.positions[contacts.i], br, lo, hi)
    c = frac > 0
    br, w = br[c], frac[c]
    f = np.asarray(contacts.normal_force, float)[c]
    length = np.linalg.norm(br, axis=1)
    sigma = np.einsum("c,ci,cj->ij", w * f / length, br, br) / vol
    sv, sh = float(sigma[2, 2]), 0.5 * float(sigma[0, 0] + sigma[1, 1])
    return {"sigma_v_Pa": sv, "sigma_h_Pa": sh, "sigma_mean_Pa": (sv + 2.0 * sh) / 3.0,
            "porosity": 1.0 - float(sub.solid_volume) / vol, "n_spheres": int(sub.n)}


def _windows(scene, bed, height) -> list[dict[str, Any]]:
    """ETC windows (cubes of ``window_size`` mean diameters, centred on the cross-section) at evenly spaced
    depths; each with its own stress and porosity (:func:`_window_state`)."""
    from dem.profiles import in_situ_windows, window_etc

    cmp = scene.compare
    p = bed.packing
    d = 2.0 * float(np.mean(p.radii))
    side = cmp.window_size * d
    lo_xy = np.asarray(p.box_lo[:2], float)
    hi_xy = np.asarray(p.box_hi[:2], float)
    if np.any(hi_xy - lo_xy < side):
        raise ValueError(f"[compare].window_size ({cmp.window_size:g} mean diameters) is wider than the column "
                         f"({float(np.min(hi_xy - lo_xy)) / d:.3g} mean diameters); make it smaller or set windows = 0")
    zlo, zhi = _walls(bed, 2)
    z_first, z_last = zlo + 0.5 * side + d, zhi - 0.5 * side - d
    if z_last < z_first:
        raise ValueError(f"the column ({(zhi - zlo) / d:.3g} mean diameters high) is too low for windows of "
                         f"{cmp.window_size:g} mean diameters; make them smaller or set windows = 0")
    centres = np.linspace(z_first, z_last, cmp.windows) if cmp.windows > 1 else np.array([0.5 * (z_first + z_last)])
    mid = 0.5 * (lo_xy + hi_xy)
    boxes = [(np.array([mid[0] - side / 2, mid[1] - side / 2, zc - side / 2]),
              np.array([mid[0] + side / 2, mid[1] + side / 2, zc + side / 2])) for zc in centres]
    if cmp.window_estimator == "in-situ":
        # the windows' own sampling noise: the same-size windows tiling the cross-section inside the border at
        # each depth (the same solve), compared with the law each at its own state (see _run)
        border = cmp.window_border * d
        m = [max(1, int((hi_xy[a] - lo_xy[a] - 2.0 * border) // side)) for a in range(2)]
        grid_c = [lo_xy[a] + border + (np.arange(m[a]) + 0.5) * (hi_xy[a] - lo_xy[a] - 2.0 * border) / m[a]
                  for a in range(2)]
        tiles = [(np.array([x - side / 2, y - side / 2, zc - side / 2]), np.array([x + side / 2, y + side / 2,
                                                                                   zc + side / 2]))
                 for zc in centres for x in grid_c[0] for y in grid_c[1]]
        t0 = time.perf_counter()
        res, etc = in_situ_windows(p, bed.contacts, scene.material, boxes + tiles, region_hi=_region_top(bed),
                                   border_thickness=border, settings=scene.window_thermal,
                                   effects=scene.effects & THERMAL_EFFECTS - {"wall-conduction"},
                                   path_settings=scene.path_settings)
        each = (time.perf_counter() - t0) / len(boxes)
        per = m[0] * m[1]
        out = []
        for i, (zc, w) in enumerate(zip(centres, res)):
            tw = res[len(boxes) + i * per: len(boxes) + (i + 1) * per]
            out.append({"z_m": float(zc), "depth_m": float(zhi - zc), "lo_m": w.lo, "hi_m": w.hi, "K": w.tensor,
                        "k": w.k, "asymmetry": w.asymmetry, "estimator": "in-situ",
                        **_window_state(p, bed.contacts, w.lo, w.hi), "n_floating": int(etc.n_floating),
                        "seconds": each,
                        "tiles": [{"k": t.k, **_window_state(p, bed.contacts, t.lo, t.hi)} for t in tw]})
        return out
    out = []
    for lo, hi in boxes:
        zc = 0.5 * (lo[2] + hi[2])
        t0 = time.perf_counter()
        etc = window_etc(p, bed.contacts, scene.material, lo, hi,
                         settings=scene.window_thermal.replace(border_thickness=cmp.window_border * d),
                         effects=scene.effects & THERMAL_EFFECTS - {"wall-conduction"},
                         path_settings=scene.path_settings)
        K = np.asarray(etc.tensor, float)
        state = _window_state(p, bed.contacts, lo, hi)
        out.append({"z_m": float(zc), "depth_m": float(zhi - zc), "lo_m": lo, "hi_m": hi, "K": K,
                    "k": float(np.trace(K)) / 3.0, "asymmetry": float(etc.asymmetry), "estimator": "border", **state,
                    "n_floating": int(getattr(etc, "n_floating", 0)), "seconds": time.perf_counter() - t0})
    return out


def _region_top(bed) -> np.ndarray:
    """(3,) the upper corner of the region the bed fills (m): the box, with the top of its highest sphere on z."""
    p = bed.packing
    hi = np.asarray(p.box_hi, float).copy()
    hi[2] = min(hi[2], float(np.max(p.positions[:, 2] + p.radii)))
    return hi


def _janssen(scene, bed, height) -> dict[str, Any]:
    """Janssen fitted to the measured height profiles (see :func:`fit_janssen`), and its field for the continuum."""
    from continuum.fields import janssen_stress

    zlo, zhi = _walls(bed, 2)
    p = bed.packing
    rho_b = float(scene.material.density) * float(np.nanmean(height["solid_fraction"].mean))
    width = float(np.mean(np.asarray(p.box_hi[:2], float) - np.asarray(p.box_lo[:2], float)))
    rh = width / 4.0  # A/P of a square
    gravity = 9.81
    q = float(scene.column.surcharge)
    K, mu = fit_janssen(zhi - height["sigma_v"].centres, height["sigma_v"].mean, height["sigma_h"].mean,
                        bulk_density=rho_b, gravity=gravity, hydraulic_radius=rh, surcharge=q)
    zz = np.linspace(zlo, zhi, 60)
    sv, sh = janssen_stress(zhi - zz, bulk_density=rho_b, gravity=gravity, wall_friction=mu, lateral_ratio=K,
                            hydraulic_radius=rh, surcharge=q)
    return {"K": K, "wall_friction": mu, "contact_wall_friction": float(scene.column.wall_friction),
            "bulk_density_kg_m3": rho_b, "hydraulic_radius_m": rh, "z_m": zz, "sigma_v_Pa": sv, "sigma_h_Pa": sh,
            "field": {"bulk_density": rho_b, "gravity": gravity, "wall_friction": mu, "lateral_ratio": K,
                      "hydraulic_radius": rh, "surcharge": q, "top": zhi}}


# ------------------------------------------------------------------------------------------- the law
def _stress_range(height) -> tuple[float, float]:
    """(lo, hi) (Pa) of the bed's measured mean stress (sigma_v + 2 sigma_h)/3 over the height bins, two
    significant digits; lo at least hi/30 (the free surface's near-zero stresses clamp to it)."""
    sm = (np.asarray(height["sigma_v"].mean, float) + 2.0 * np.asarray(height["sigma_h"].mean, float)) / 3.0
    sm = sm[np.isfinite(sm) & (sm > 0)]
    if sm.size == 0:
        raise ValueError("the bed carries no compressive stress in any height bin; is it settled?")
    hi = float(f"{float(sm.max()):.2g}")
    lo = float(f"{max(float(sm.min()), hi / 30.0):.2g}")
    if not lo < hi / 1.5:
        lo = float(f"{hi / 3.0:.2g}")
    return lo, hi


def bed_stress_ratio(height) -> float:
    """The bed's sigma_h / sigma_v: the sum of sigma_h over the sum of sigma_v over the height bins where both are
    finite and > 0 (the deep bins weigh most, as their stress does), rounded to 0.01 (a stable sweep key)."""
    sv = np.asarray(height["sigma_v"].mean, float)
    sh = np.asarray(height["sigma_h"].mean, float)
    m = np.isfinite(sv) & np.isfinite(sh) & (sv > 0) & (sh > 0)
    if not m.any():
        raise ValueError("the bed carries no compressive stress in any height bin; is it settled?")
    return round(float(np.sum(sh[m]) / np.sum(sv[m])), 2)


def law_stress_ratio(cmp: CompareSpec, height) -> float:
    """The law's RVEs' sigma_h / sigma_v: ``law_stress_ratio``, the bed's (:func:`bed_stress_ratio`) for "bed"."""
    return bed_stress_ratio(height) if cmp.law_stress_ratio == "bed" else float(cmp.law_stress_ratio)


def _fitted_law(cmp: CompareSpec, table: Mapping[str, Any], cache_root: Path, progress: bool) -> dict[str, Any]:
    """The law of one sweep table through :func:`upscale.cache.cached_law`, with its branches' statistics."""
    from upscale import SweepSpec, cached_law
    from upscale.table import load_table

    spec = SweepSpec.from_mapping(table)
    # a deposit's lid meets its rung's stress within a few %, but a rung below the slab's own overburden stays
    # free (its stress is the weight's): deposits are fitted on the slab's measured stress
    deposits = any(pk.kind == "deposit" for pk in spec.packing)
    fit = {"stress_variable": "measured"} if deposits else {}
    if cmp.law_form == "power" and cmp.law_porosity == "at_stress":
        fit["porosity_at_stress"] = True
    law, info = cached_law(spec, cmp.law_form, cache_root, progress=progress, workers=cmp.workers, **fit)
    table = load_table(Path(info["dir"]) / "table.h5")
    pts = table.points
    sigma_col = "mean_stress_mean" if deposits else "target_stress"
    branches = []
    for label in dict.fromkeys(np.asarray(pts["packing"]).tolist()):
        m = np.asarray(pts["packing"]) == label
        order = np.argsort(np.asarray(pts[sigma_col], float)[m])
        col = {k: np.asarray(pts[c], float)[m][order] for k, c in (("sigma", sigma_col), ("k_mean", "k_mean"),
                                                                    ("k_std", "k_std"), ("porosity", "porosity_mean"),
                                                                    ("coordination", "coordination_mean"))}
        branches.append({"label": str(label), **col})
    # the spheres an RVE's K is measured on (a periodic cell: all; a deposit: its slab's), for the window spread
    n_measured = float(np.mean(np.asarray(table.rves["n_particles"], float)))
    return {"law": law, "info": info, "spec": spec, "branches": branches, "n_measured": n_measured,
            "stress_variable": fit.get("stress_variable", "target"),
            "cost_s": float(info.get("compute_time_s", info["time_s"]))}


def _law(scene, height, cache_root: Path, progress: bool) -> dict[str, Any]:
    """The sweep's law and, with ``law_blend = "deposit"``, the deposit law blended into it (``law``: the law the
    comparison uses; ``main``/``low``: each fitted law's record, :func:`_fitted_law`; ``cost_s``: both)."""
    from upscale.laws import BlendLaw

    cmp = scene.compare
    rng = _stress_range(height)
    ratio = law_stress_ratio(cmp, height)
    main = _fitted_law(cmp, _sweep_table(cmp, scene.column, scene.material, scene.effects, rng, ratio),
                       cache_root, progress)
    low, law = None, main["law"]
    if cmp.law_blend == "deposit":
        low = _fitted_law(cmp, _blend_sweep_table(cmp, scene.column, scene.material, scene.effects, rng),
                          cache_root, progress)
        law = BlendLaw(low["law"], main["law"], *cmp.law_blend_stress)
    return {**main, "law": law, "main": main, "low": low, "stress_range": rng, "stress_ratio": ratio,
            "cost_s": main["cost_s"] + (low["cost_s"] if low else 0.0)}


def law_spread(law_info: dict[str, Any], sigma: float, porosity: float, at_stress: bool,
               n_spheres: float | None = None) -> float:
    """The law's spread of k at (``sigma``, ``porosity``) (W/(m K); :func:`_law_spread` of its branches), or with
    ``n_spheres`` the RVE spread scaled to a window of that many spheres (times sqrt(n_measured / n_spheres)); a
    blend law's: the two laws' blended with the law's weight at ``sigma``."""
    def one(rec):
        s = _law_spread(rec["branches"], sigma, porosity, at_stress=at_stress)
        return s if n_spheres is None else s * math.sqrt(rec["n_measured"] / max(n_spheres, 1))

    if law_info.get("low") is None:
        return one(law_info["main"])
    law = law_info["law"]
    w = float(law.weight(sigma))
    return float(law.blend(sigma, one(law_info["low"]) if w < 1 else math.nan,
                           one(law_info["main"]) if w > 0 else math.nan))


class TransverseLaw:
    """A law whose tensor is projected onto transverse isotropy about z: K_xx = K_yy = their mean, K_zz as it is,
    every off-diagonal term zero (the projection that averages K over rotations about z; trace(K) is kept). Every
    other attribute (validity, clip, variables, extrapolates_stress) is the wrapped law's."""

    def __init__(self, law) -> None:
        self.law = law

    def K(self, stress, porosity, **kw) -> np.ndarray:
        K = np.asarray(self.law.K(stress, porosity, **kw), float)
        out = np.zeros_like(K)
        out[..., 0, 0] = out[..., 1, 1] = 0.5 * (K[..., 0, 0] + K[..., 1, 1])
        out[..., 2, 2] = K[..., 2, 2]
        return out

    def k(self, stress, porosity, **kw) -> np.ndarray:
        return np.trace(self.K(stress, porosity, **kw), axis1=-2, axis2=-1) / 3.0

    def to_dict(self) -> dict[str, Any]:
        return {**self.law.to_dict(),
                "projected": "transverse isotropy about z (granetc.kinds.compare.TransverseLaw)"}

    def __getattr__(self, name: str) -> Any:
        if name == "law":  # not yet set (copy, pickle): no recursion
            raise AttributeError(name)
        return getattr(self.law, name)


def _law_spread(branches: list[dict], sigma: float, porosity: float, at_stress: bool = False) -> float:
    """The RVEs' spread of k (std over replicates, W/(m K)) at ``sigma``: interpolated in log sigma on the
    branch whose mean porosity (``at_stress``: whose porosity at ``sigma``) is nearest ``porosity`` (clamped to
    the sweep's stresses)."""
    def phi(b):
        if not at_stress:
            return float(np.mean(b["porosity"]))
        return float(np.interp(np.log(np.clip(sigma, b["sigma"][0], b["sigma"][-1])), np.log(b["sigma"]), b["porosity"]))

    b = min(branches, key=lambda b: abs(phi(b) - porosity))
    s = float(np.clip(sigma, b["sigma"][0], b["sigma"][-1]))
    return float(np.interp(np.log(s), np.log(b["sigma"]), b["k_std"]))


def _law_k(law, sigma, phi) -> np.ndarray:
    import warnings

    from upscale.laws import LawRangeWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LawRangeWarning)
        return np.asarray(law.K(np.atleast_1d(sigma), np.atleast_1d(phi), clamp=_clamp(law)), float)


def _clamp(law):
    """How the law is queried outside its validity: the porosity clipped into its band and, for a power law,
    the stress extrapolated (sigma^m), else clipped too. The top diameters of a bed are below any RVE's
    stress (a deposit's slab lies >= 2 d below its surface: ~300 Pa for 6 mm spheres of 2700 kg/m^3), and
    clipping there gives those layers the lowest rung's k (on the 14 d test column: heat flow +16 %)."""
    return "porosity" if law.extrapolates_stress else True


# ------------------------------------------------------------------------------------------- the continuum
def _layer_steps(lo: float, hi: float, cells: int, layers: list[tuple[float, float, float]]) -> dict[str, Any]:
    """The ``k_multiplier`` steps (continuum ``KMultiplier``, one step per mesh cell of the uniform mesh of
    ``cells`` cells on [lo, hi]) of layers (a, b, m): the multiplier m on [a, b], 1 elsewhere. A cell that a layer
    cuts gets its series equivalent 1 / (sum_i f_i / m_i + 1 - sum_i f_i) (f_i the fraction of the cell in layer
    i): the cell then has the resistance along the axis that the layers give it (the DG0 conductivity is one value
    per cell), so the 1-D series resistance is the layers' exactly on any mesh."""
    edges = np.linspace(lo, hi, cells + 1)
    inv = np.ones(cells)
    for a, b, m in layers:
        f = np.clip((np.minimum(edges[1:], b) - np.maximum(edges[:-1], a)) / np.diff(edges), 0.0, 1.0)
        inv += f * (1.0 / m - 1.0)
    return {"kind": "steps", "edges": edges.tolist(), "values": (1.0 / inv).tolist()}


def _parallel_steps(lo: float, hi: float, cells: int, layers: list[tuple[float, float, float]]) -> dict[str, Any]:
    """The ``k_multiplier`` steps across the side axis (one per mesh cell of ``cells`` uniform cells on [lo, hi])
    of layers (a, b, m) parallel to the heat flow: a cell gets the mean of the multiplier over it,
    1 + sum_i f_i (m_i - 1), so its conductance along the heat axis is the layers' exactly on any mesh (one cell:
    the section's mean)."""
    edges = np.linspace(lo, hi, cells + 1)
    val = np.ones(cells)
    for a, b, m in layers:
        f = np.clip((np.minimum(edges[1:], b) - np.maximum(edges[:-1], a)) / np.diff(edges), 0.0, 1.0)
        val += f * (m - 1.0)
    return {"kind": "steps", "edges": edges.tolist(), "values": val.tolist()}


def _continuum(scene, bed, dem: dict, law, janssen: dict | None, model: str, out: Path | None,
               side_walls: bool = True) -> dict[str, Any]:
    """The continuum on the bed's box with the measured (or Janssen) stress and porosity profiles; ``model``:
    ``"dirichlet"`` (the wall temperatures on the walls), ``"robin"`` (the two-parameter model: the bulk up to the
    wall, Robin h = alpha_w) or ``"wall_zone"`` (Robin h = alpha_film, the layer's multiplier on the law's K within
    delta of each heated wall, the bulk porosity up to the wall). ``side_walls`` (and a measured side-wall zone in
    ``dem``): the side walls' layers as a multiplier across y, the law at the interior's porosity."""
    from continuum import BedConfig, solve_steady

    cmp = scene.compare
    a = cmp.axis
    p = bed.packing
    lo = np.asarray(p.box_lo, float).copy()
    hi = np.asarray(p.box_hi, float).copy()
    hi[2] = lo[2] + float(bed.surface_height)
    tags = ("xmin", "xmax") if a == 0 else ("bottom", "top")
    cells = [1, 1, cmp.mesh_cells_height] if a == 0 else [1, 1, cmp.mesh_cells]
    cells[a] = cmp.mesh_cells
    h = dem["height"]
    if cmp.stress == "dem":
        stress = {"kind": "profile", "coordinate": "z", "at": h["sigma_v"].centres.tolist(),
                  "values": np.maximum(h["sigma_v"].mean, 0.0).tolist(),
                  "horizontal_values": np.maximum(h["sigma_h"].mean, 0.0).tolist()}
    else:
        stress = {"kind": "janssen", **janssen["field"]}
    stress["measure"] = cmp.continuum_stress_measure
    side = dem.get("side") if side_walls else None
    sf = dem["along"]["solid_fraction"] if side is None else dem["along_interior"]["solid_fraction"]
    phi = np.clip(1.0 - np.asarray(sf.mean, float), 0.0, 0.99)
    robin = model != "dirichlet"
    bulk = _bulk_bins(scene, bed, dem)
    if robin:
        # the two-parameter model: the bulk up to the wall, the near-wall excess resistance all in alpha_w
        # (the bins wall_coefficient's bulk line ignores get the bulk porosity, else it would count twice)
        phi = np.where(bulk, phi, float(np.mean(phi[bulk])))
    if cmp.porosity_field == "bulk" and a != 2:
        phi = np.where(bulk, float(np.mean(phi[bulk])), phi)
    porosity = {"kind": "profile", "coordinate": "xyz"[a], "at": sf.centres.tolist(), "values": phi.tolist()}
    if cmp.porosity_field == "height" and a != 2:
        hz = dem["height_phi"]["section" if side is None else "interior"]
        porosity = {"kind": "profile", "coordinate": "z", "at": hz.centres.tolist(),
                    "values": np.clip(1.0 - np.asarray(hz.mean, float), 0.0, 0.99).tolist()}
    multiplier = {"kind": "uniform", "value": 1.0}
    if model == "wall_zone":
        z = dem["zones"]
        bcs = [{"tag": tags[0], "kind": "robin", "h": float(z["hot"].alpha_film), "ambient": cmp.hot_temperature},
               {"tag": tags[1], "kind": "robin", "h": float(z["cold"].alpha_film), "ambient": cmp.cold_temperature}]
        w_lo, w_hi = float(lo[a]), float(hi[a])
        multiplier = {"coordinate": "xyz"[a], **_layer_steps(w_lo, w_hi, cmp.mesh_cells, [
            (w_lo, w_lo + z["hot"].layer_thickness, z["hot"].layer_ratio),
            (w_hi - z["cold"].layer_thickness, w_hi, z["cold"].layer_ratio)])}
    elif robin:
        w = dem["walls"]
        bcs = [{"tag": tags[0], "kind": "robin", "h": float(w["hot"].alpha_w), "ambient": cmp.hot_temperature},
               {"tag": tags[1], "kind": "robin", "h": float(w["cold"].alpha_w), "ambient": cmp.cold_temperature}]
    else:
        bcs = [{"tag": tags[0], "kind": "dirichlet", "temperature": cmp.hot_temperature},
               {"tag": tags[1], "kind": "dirichlet", "temperature": cmp.cold_temperature}]
    if side is not None:
        s_ax = side.axis
        s_lo, s_hi = float(lo[s_ax]), float(hi[s_ax])
        dl = side.layer_thickness
        across = {"coordinate": "xyz"[s_ax], **_parallel_steps(s_lo, s_hi, cells[s_ax], [
            (s_lo, s_lo + dl, side.ratio_lo), (s_hi - dl, s_hi, side.ratio_hi)])}
        factors = [across] if multiplier["kind"] == "uniform" else [multiplier, across]
        multiplier = {"kind": "product", "factors": factors}
    label = model.replace("_", "-") + ("" if side_walls else "-no-side-walls")
    t0 = time.perf_counter()
    cfg = BedConfig.from_mapping({
        "kind": "bed", "name": f"{scene.name}-continuum-{label}",
        "geometry": {"kind": "box", "lower": lo.tolist(), "upper": hi.tolist(), "cells": cells},
        "material": {"law": law, "clamp_to_validity": _clamp(law)},
        "stress": stress, "porosity": porosity, "k_multiplier": multiplier, "bc": bcs,
        "output": {"directory": str((out or Path(".")) / f"continuum-{label}"),
                   "xdmf": out is not None and scene.output.vtu, "plots": False, "summary": out is not None},
    })
    sol = solve_steady(cfg, write=out is not None)
    V = sol.temperature.function_space
    xyz = V.tabulate_dof_coordinates()
    vals = np.asarray(sol.temperature.x.array, dtype=float)[: xyz.shape[0]]
    xs = np.round(xyz[:, a], 12)
    ux, inv = np.unique(xs, return_inverse=True)
    prof = np.bincount(inv, weights=vals) / np.bincount(inv)
    x = np.where(np.isfinite(dem["x_mean"]), dem["x_mean"], dem["along"]["T"].centres)
    flows = sol.summary["heat_flow_W"]
    return {"T_at_bins": _fe_at_bin_particles(xyz, vals, p.positions, dem["heat"].temperatures, a, dem["lo"],
                                              dem["hi"], cmp.bins),
            "T_at_bin_x": np.interp(x, ux, prof), "x_m": ux, "T_profile": prof,
            "heat_flow_W": {"hot": -float(flows[tags[0]]), "cold": float(flows[tags[1]])},
            "outside_validity_fraction": sol.summary.get("outside_validity_fraction"),
            "k_range": sol.summary.get("k_range"), "seconds": time.perf_counter() - t0}


def _fe_at_bin_particles(dof_xyz, dof_values, positions, temperatures, axis: int, lo: float, hi: float,
                         bins: int) -> np.ndarray:
    """(bins,) the continuum sampled as the DEM bins are: the mean of T_FE(x_p) over the particles whose centres
    lie in the bin (those with a temperature), T_FE linear between the dofs (Delaunay of the dof coordinates;
    exact for P1 on the box's vertex grid up to the choice of diagonals). Next to a wall the centres sit >= r
    from it, so the bin's mean is not the field at the bin's centre."""
    from scipy.interpolate import LinearNDInterpolator

    X = np.asarray(positions, float)
    ok = np.isfinite(np.asarray(temperatures, float))
    b = np.floor((X[:, axis] - lo) / (hi - lo) * bins).astype(np.int64)
    ok &= (b >= 0) & (b < bins)
    f = LinearNDInterpolator(np.asarray(dof_xyz, float)[:, :3], np.asarray(dof_values, float))
    t = f(X[ok])
    good = np.isfinite(t)  # a centre outside the FE box (above the mean surface): left out
    n = np.bincount(b[ok][good], minlength=bins)[:bins]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.bincount(b[ok][good], t[good], minlength=bins)[:bins] / n


def _errors(dem: dict, cont: dict, bulk: np.ndarray) -> dict[str, float]:
    """The continuum against the DEM: heat flow through the hot wall, and the profile along the heat axis over
    all bins and over the ``bulk`` bins (farther than wall_margin from both heated walls: the two-parameter model
    lumps the near-wall layer into alpha_w, it does not predict the temperatures inside that layer)."""
    T = dem["along"]["T"]
    diff = np.asarray(cont["T_at_bins"]) - np.asarray(T.mean)
    ok = np.isfinite(diff) & np.isfinite(T.std)
    ob = ok & bulk
    q_dem = float(dem["heat"].heat_flow_W["hot"])
    sp = dem["spread"]
    fine = np.asarray(sp["fine_std"], float)
    coarse_fine = spread_at_scale(fine, sp["fine_groups"], sp["groups"])
    okf = np.isfinite(diff) & np.isfinite(coarse_fine)
    return {"heat_flow_relative_error": (cont["heat_flow_W"]["hot"] - q_dem) / abs(q_dem),
            "profile_max_error_K": float(np.max(np.abs(diff[ok]))),
            "profile_rms_error_K": float(np.sqrt(np.mean(diff[ok] ** 2))),
            "profile_fraction_within_spread": float(np.mean(np.abs(diff[ok]) <= T.std[ok])),
            "profile_max_error_bulk_K": float(np.max(np.abs(diff[ob]))),
            "profile_fraction_within_spread_bulk": float(np.mean(np.abs(diff[ob]) <= T.std[ob])),
            "profile_fraction_within_particle_scatter": float(np.mean(np.abs(diff[ok]) <= dem["scatter"][ok])),
            # the spread's statistics (new keys; the ones above keep their meaning)
            "profile_fraction_within_spread_fine": float(np.mean(np.abs(diff[okf]) <= coarse_fine[okf])),
            "profile_chi2": profile_chi2(diff, fine, sp["fine_groups"]).to_dict(),
            "profile_chi2_bulk": profile_chi2(np.where(bulk, diff, np.nan), fine, sp["fine_groups"]).to_dict()}


def _spread_statistics(dem: dict) -> dict[str, Any]:
    """What the bins' spread can tell (summary.json ``profile_statistics``): how many bins an exact model would
    put within it, and how the coarse spread compares with the same spread from the finer split."""
    sp = dem["spread"]
    G, Gf = int(sp["groups"]), int(sp["fine_groups"])
    s = np.asarray(dem["along"]["T"].std, float)
    sf = spread_at_scale(sp["fine_std"], Gf, G)
    ok = np.isfinite(s) & np.isfinite(sf)
    n = int(ok.sum())
    p, pf = exact_model_fraction_within_spread(G), exact_model_fraction_within_spread(G, Gf - 1)
    return {"groups": G, "spread_groups": Gf, "bins": n,
            "exact_model_fraction_within_spread": p, "exact_model_probability_all_within": p ** n,
            "exact_model_fraction_within_spread_fine": pf, "exact_model_probability_all_within_fine": pf ** n,
            "spread_ratio_coarse_to_fine": float(np.sqrt(np.mean(s[ok] ** 2) / np.mean(sf[ok] ** 2))),
            "spread_fine_K": sf}


def _zone_summary(scene, dem: dict, zone: dict | None, bulk: np.ndarray, two_parameter: dict) -> dict[str, Any]:
    """The wall-zone model's block of summary.json: its parameters (measured), its errors (the keys of the
    two-parameter model's, one value each) and the near-wall bins of both models."""
    cmp = scene.compare
    out: dict[str, Any] = {"layer_thickness_diameters": cmp.wall_layer}
    if cmp.wall_layer == 0:
        return {**out, "status": "off ([compare].wall_layer = 0)"}
    if zone is None:
        return {**out, "status": f"not resolved: {dem['zone_error']}"}
    e = _errors(dem, zone, bulk)
    T = dem["along"]["T"]
    near = ~bulk & np.isfinite(T.std)

    def within_near(c):
        d = np.abs(np.asarray(c["T_at_bins"]) - np.asarray(T.mean))
        return float(np.mean(d[near] <= T.std[near])) if near.any() else None

    return {**out, "status": "ok",
            "walls": {side: z.to_dict() for side, z in dem["zones"].items()},
            **e,
            "profile_fraction_within_spread_near_wall": within_near(zone),
            "profile_fraction_within_spread_near_wall_two_parameter": within_near(two_parameter),
            "heat_flow_W": zone["heat_flow_W"], "T_at_bins_K": zone["T_at_bins"], "T_at_bin_x_K": zone["T_at_bin_x"],
            "outside_validity_fraction": zone["outside_validity_fraction"], "k_range": zone["k_range"],
            "measured": "alpha_film and layer_ratio (= layer_k / the DEM bulk k) of each heated wall, from the DEM "
                        "bins (dem.profiles.wall_zone)",
            "predicted": "the bulk K (the law), hence the heat flow and every bin's temperature; the layer's K is "
                         "layer_ratio times the law's"}


#: the figures of a model the side_walls block reports with and without the side walls' layers
_SIDE_KEYS = ("heat_flow_relative_error", "profile_max_error_K", "profile_fraction_within_spread",
              "profile_fraction_within_spread_bulk", "profile_fraction_within_spread_fine", "profile_chi2",
              "profile_chi2_bulk")


def _side_summary(scene, bed, dem: dict, law, janssen, bulk, out, timings, with_side: dict) -> dict[str, Any]:
    """summary.json ``side_walls``: the measured side-wall zone and, for the two-parameter and the wall-zone
    models, their errors with the layers (the defaults, as reported elsewhere) and without them."""
    cmp = scene.compare
    out_block: dict[str, Any] = {"layer_thickness_diameters": cmp.side_wall_layer}
    if cmp.axis == 2:
        return {**out_block, "status": "off (vertical heating: no side wall is parallel to the heat flow)"}
    if cmp.side_wall_layer == 0:
        return {**out_block, "status": "off ([compare].side_wall_layer = 0)"}
    if dem["side"] is None:
        return {**out_block, "status": f"not resolved: {dem['side_error']}"}
    models = {"with_alpha_w": "robin", **({"wall_zone": "wall_zone"} if "wall_zone" in with_side else {})}
    without = {}
    for label, model in models.items():
        c = _continuum(scene, bed, dem, law, janssen, model, None, side_walls=False)
        timings[f"continuum_{label}_no_side_walls"] = c["seconds"]
        e = _errors(dem, c, bulk)
        without[label] = {k: e[k] for k in _SIDE_KEYS}
    from continuum.fields import stress_measure

    phi_i = 1.0 - np.asarray(dem["along_interior"]["solid_fraction"].mean, float)
    phi_s = 1.0 - np.asarray(dem["along"]["solid_fraction"].mean, float)
    # the law's k along the heat axis where the continuum queries it (the height bins' stresses, the bulk porosity),
    # next to the DEM's k of the interior and of the section: the law against the bed it stands for
    h = dem["height"]
    sm = np.maximum(stress_measure(np.maximum(h["sigma_v"].mean, 0.0), np.maximum(h["sigma_h"].mean, 0.0),
                                   cmp.continuum_stress_measure), 1.0)
    a = cmp.axis
    law_k = {k: float(np.mean(_law_k(law, sm, np.full(sm.shape, float(np.mean(v[bulk]))))[:, a, a]))
             for k, v in (("interior", phi_i), ("section", phi_s))}
    z = dem["side"]
    return {**out_block, "status": "ok", "measured": z.to_dict(),
            "porosity_interior_bulk_bins": float(np.mean(phi_i[bulk])),
            "porosity_section_bulk_bins": float(np.mean(phi_s[bulk])),
            "law_k_heat_axis": law_k, "law_over_interior": law_k["interior"] / z.interior_k,
            "law_over_section": law_k["section"] / z.section_k,
            "with": {k: {n: v[n] for n in _SIDE_KEYS} for k, v in with_side.items()}, "without": without,
            "note": "with: the layers as a multiplier across y (dem.profiles.side_wall_zone) and the law at the "
                    "interior's porosity; without: no layer, the law at the section's porosity"}


def _bulk_bins(scene, bed, dem) -> np.ndarray:
    """Bins of the heat-axis profile farther than wall_margin mean diameters from both heated walls."""
    d = 2.0 * float(np.mean(bed.packing.radii))
    c = dem["along"]["T"].centres
    m = scene.compare.wall_margin * d
    return (c - dem["lo"] > m) & (dem["hi"] - c > m)


# ------------------------------------------------------------------------------------------- plots
def _plot_profiles(path: Path, name: str, dem: dict, conts: dict, axis: int, janssen: dict | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    T = dem["along"]["T"]
    fig, axs = plt.subplots(1, 3, figsize=(13.0, 4.0))
    ax = axs[0]
    x = np.where(np.isfinite(dem["x_mean"]), dem["x_mean"], T.centres)
    ax.errorbar(x * 1e3, T.mean, yerr=T.std, fmt="o", ms=4, capsize=2, label="DEM bins (spread over sub-columns)")
    for label, c in conts.items():
        ax.plot(c["x_m"] * 1e3, c["T_profile"], {"with_alpha_w": "-", "wall_zone": ":"}.get(label, "--"),
                label=f"continuum {label.replace('_', ' ')}")
    ax.set_xlabel(f"{'xyz'[axis]} (mm)")
    ax.set_ylabel("T (K)")
    ax.set_title(f"{name}: temperature along the heat flow", fontsize=9)
    ax.legend(fontsize=7)
    ax = axs[1]
    for key in ("sigma_v", "sigma_h"):
        pr = dem["height"][key]
        ax.errorbar(pr.centres * 1e3, pr.mean, yerr=pr.std, fmt="o", ms=4, capsize=2, label=f"DEM {key}")
    if janssen is not None:
        ax.plot(janssen["z_m"] * 1e3, janssen["sigma_v_Pa"], "-",
                label=f"Janssen fit sigma_v (K = {janssen['K']:.2f}, mu = {janssen['wall_friction']:.2f})")
        ax.plot(janssen["z_m"] * 1e3, janssen["sigma_h_Pa"], "--", label="Janssen sigma_h")
    ax.set_xlabel("height z (mm)")
    ax.set_ylabel("stress (Pa)")
    ax.legend(fontsize=7)
    ax = axs[2]
    sf = dem["along"]["solid_fraction"]
    ax.errorbar(sf.centres * 1e3, sf.mean, yerr=sf.std, fmt="o-", ms=4, capsize=2)
    ax.set_xlabel(f"{'xyz'[axis]} (mm)")
    ax.set_ylabel("solid fraction (-)")
    fig.tight_layout()
    save_figure(fig, path)


def _plot_windows(path: Path, name: str, windows: list[dict], law_info: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    s = np.array([w["law_sigma_Pa"] for w in windows])
    ax.plot(s, [w["k"] for w in windows], "o", label="windows in the bed: trace(K)/3")
    ax.errorbar(s, [w["law_k"] for w in windows], yerr=[w["law_k_std"] for w in windows], fmt="s", capsize=3,
                label="law K(sigma_local, phi_local) with the RVE spread")
    # the RVEs of every law the comparison reads (with law_blend: the deposits below the band too)
    laws = [("", law_info["main"])] + ([("deposits ", law_info["low"])] if law_info.get("low") else [])
    for prefix, rec in laws:
        for b in rec["branches"]:
            ax.errorbar(b["sigma"], b["k_mean"], yerr=b["k_std"], fmt="x:", capsize=2,
                        label=f"RVEs {prefix}{b['label']} (porosity {float(np.mean(b['porosity'])):.3f})")
    ax.set_xscale("log")
    ax.set_xlabel("the law's stress (stress_measure, Pa)")
    ax.set_ylabel("k (W/(m K))")
    ax.set_title(f"{name}: windows vs the law", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


# ------------------------------------------------------------------------------------------- run
def run(scene, out: Path | None, progress: bool) -> dict[str, Any]:
    """Run a ``kind = "compare"`` scene (see the module docstring); returns its summary."""
    cmp = scene.compare
    timings: dict[str, float] = {}
    tmp = None
    if cmp.cache:
        cache_root = Path(cmp.cache_dir).expanduser() if cmp.cache_dir else default_cache_dir()
        cache_root = scene.resolve(cache_root) if not cache_root.is_absolute() else cache_root
    else:
        tmp = tempfile.TemporaryDirectory(prefix="granetc-compare-")
        cache_root = Path(tmp.name)
    try:
        return _run(scene, out, progress, cache_root if cmp.cache else None, cache_root, timings)
    finally:
        if tmp is not None:
            tmp.cleanup()


def _run(scene, out, progress, bed_cache, law_cache, timings) -> dict[str, Any]:
    cmp = scene.compare
    a = cmp.axis
    t0 = time.perf_counter()
    bed, bed_info = _bed(scene, bed_cache, progress)
    timings["dem_bed_load" if bed_info["cached"] else "dem_settle"] = time.perf_counter() - t0
    dem = _dem_side(scene, bed)
    timings.update(dem["timings"])
    settle_s = float(bed.timings.get("total", timings.get("dem_settle", math.nan)))
    timings["dem_settle_recorded"] = settle_s
    t0 = time.perf_counter()
    law_info = _law(scene, dem["height"], law_cache, progress)
    timings["law_this_run"] = time.perf_counter() - t0
    law = law_info["law"] if cmp.law_symmetry == "none" else TransverseLaw(law_info["law"])
    law_cost = law_info["cost_s"]
    # windows: the ETC inside the bed next to the law at the local state
    t0 = time.perf_counter()
    windows = _windows(scene, bed, dem["height"]) if cmp.windows else []
    for w in windows:
        from continuum.fields import stress_measure

        w["law_sigma_Pa"] = float(stress_measure(np.array([w["sigma_v_Pa"]]), np.array([w["sigma_h_Pa"]]),
                                                 cmp.window_stress_measure)[0])
        w["law_K"] = _law_k(law, w["law_sigma_Pa"], w["porosity"])[0]
        w["law_blend_weight"] = (float(law_info["law"].weight(w["law_sigma_Pa"])) if law_info.get("low") is not None
                                 else None)
        w["law_k"] = float(np.trace(w["law_K"])) / 3.0
        at_stress = cmp.law_form == "power" and cmp.law_porosity == "at_stress"
        w["law_k_std"] = law_spread(law_info, w["law_sigma_Pa"], w["porosity"], at_stress)
        w["within_law_spread"] = bool(abs(w["k"] - w["law_k"]) <= w["law_k_std"])
        # the window's own sampling noise: RVEs of n spheres scatter as 1/sqrt(n), scaled from the sweep's; and
        # measured: the scatter of k / k_law over the same-size windows tiling the cross-section at its depth
        w["window_k_std_rve_scaled"] = law_spread(law_info, w["law_sigma_Pa"], w["porosity"], at_stress,
                                                  n_spheres=w["n_spheres"])
        ratios = []
        for t in w.get("tiles", []):
            ts = float(stress_measure(np.array([t["sigma_v_Pa"]]), np.array([t["sigma_h_Pa"]]),
                                      cmp.window_stress_measure)[0])
            t["law_k"] = float(np.trace(_law_k(law, ts, t["porosity"])[0])) / 3.0
            ratios.append(t["k"] / t["law_k"])
        w["window_k_std_tiles"] = (float(np.std(ratios, ddof=1)) * w["law_k"] if len(ratios) >= 3 else None)
        # the larger of the two: the tiles' scatter (a handful of windows) is itself uncertain
        w["window_k_std"] = max(w["window_k_std_rve_scaled"], w["window_k_std_tiles"] or 0.0)
        w["within_spread"] = bool(abs(w["k"] - w["law_k"])
                                  <= 2.0 * math.hypot(w["law_k_std"], w["window_k_std"]))
        w["within_spread_rve_scaled"] = bool(abs(w["k"] - w["law_k"])
                                             <= 2.0 * math.hypot(w["law_k_std"], w["window_k_std_rve_scaled"]))
    timings["windows"] = time.perf_counter() - t0
    janssen = _janssen(scene, bed, dem["height"])
    # the continuum, without and with alpha_w
    conts = {}
    for label, model in (("without_alpha_w", "dirichlet"), ("with_alpha_w", "robin")):
        conts[label] = _continuum(scene, bed, dem, law, janssen, model, out)
        timings[f"continuum_{label}"] = conts[label]["seconds"]
    bulk = _bulk_bins(scene, bed, dem)
    errors = {label: _errors(dem, c, bulk) for label, c in conts.items()}
    zone = None
    if dem["zones"] is not None:
        zone = _continuum(scene, bed, dem, law, janssen, "wall_zone", out)
        timings["continuum_wall_zone"] = zone["seconds"]
    # the side walls' layers: the same models without them (the law at the section's porosity), for comparison
    side_block = _side_summary(scene, bed, dem, law, janssen, bulk, out, timings,
                               {"with_alpha_w": errors["with_alpha_w"], **({"wall_zone": _errors(dem, zone, bulk)}
                                                                           if zone is not None else {})})
    # the same errors with the continuum sampled at each bin's mean particle coordinate (its y-z mean profile)
    errors_x = {label: _errors(dem, {**c, "T_at_bins": c["T_at_bin_x"]}, bulk) for label, c in conts.items()}
    dem_only = settle_s + timings["dem_heat"] + timings["dem_profiles"]
    if law_info.get("low") is not None:  # the law's cost is both sweeps'; each apart
        timings["law_periodic"], timings["law_deposit"] = law_info["main"]["cost_s"], law_info["low"]["cost_s"]
    time_s = {"dem_only": dem_only, "law": law_cost, "multiscale_per_bed": timings["continuum_with_alpha_w"],
              **timings}
    heat = dem["heat"]
    walls = {side: dataclasses.asdict(w) for side, w in dem["walls"].items()}
    summary = {
        "heating": cmp.heating, "axis": "xyz"[a], "stress_field": cmp.stress, "stress_measure": cmp.stress_measure,
        "stress_measure_continuum": cmp.continuum_stress_measure, "stress_measure_windows": cmp.window_stress_measure,
        "heat_flow_relative_error": {k: e["heat_flow_relative_error"] for k, e in errors.items()},
        "profile_max_error_K": {k: e["profile_max_error_K"] for k, e in errors.items()},
        "profile_rms_error_K": {k: e["profile_rms_error_K"] for k, e in errors.items()},
        "profile_fraction_within_spread": {k: e["profile_fraction_within_spread"] for k, e in errors.items()},
        "profile_max_error_bulk_K": {k: e["profile_max_error_bulk_K"] for k, e in errors.items()},
        "profile_fraction_within_spread_bulk": {k: e["profile_fraction_within_spread_bulk"]
                                                for k, e in errors.items()},
        "profile_fraction_within_particle_scatter": {k: e["profile_fraction_within_particle_scatter"]
                                                     for k, e in errors.items()},
        "profile_fraction_within_spread_fine": {k: e["profile_fraction_within_spread_fine"]
                                                for k, e in errors.items()},
        "profile_chi2": {k: e["profile_chi2"] for k, e in errors.items()},
        "profile_chi2_bulk": {k: e["profile_chi2_bulk"] for k, e in errors.items()},
        "profile_statistics": _spread_statistics(dem),
        "profile_sampling": "the mean of T_FE over each bin's particle centres",
        "profile_at_mean_x": {k: {n: e[n] for n in ("profile_max_error_K", "profile_fraction_within_spread",
                                                    "profile_fraction_within_spread_bulk")}
                              for k, e in errors_x.items()},
        "windows_fraction_within_law_spread": (float(np.mean([w["within_law_spread"] for w in windows]))
                                               if windows else None),
        "windows_fraction_within_spread": (float(np.mean([w["within_spread"] for w in windows]))
                                           if windows else None),
        "windows_fraction_within_spread_rve_scaled": (float(np.mean([w["within_spread_rve_scaled"]
                                                                     for w in windows])) if windows else None),
        "window_estimator": cmp.window_estimator,
        "time_s": time_s,
        "dem": {"n_particles": int(bed.packing.n), "surface_height_m": float(bed.surface_height),
                "box_lo_m": bed.packing.box_lo, "box_hi_m": bed.packing.box_hi, "converged": bool(bed.result.converged),
                "heat_flow_W": dict(heat.heat_flow_W), "alpha_w": walls,
                "profiles_heat_axis": {k: _profile_dict(v) for k, v in dem["along"].items()},
                "profiles_height": {k: _profile_dict(v) for k, v in dem["height"].items()},
                "T_bin_x_m": dem["x_mean"], "T_particle_scatter_K": dem["scatter"],
                "bed_cache": {k: v for k, v in bed_info.items() if k != "load_s"},
                "timings_recorded": dict(bed.timings)},
        "janssen": {k: v for k, v in janssen.items() if k not in ("field",)},
        "law": {"form": cmp.law_form, "symmetry": cmp.law_symmetry,
                "porosity": cmp.law_porosity if cmp.law_form == "power" else None,
                "cached": law_info["info"]["cached"],
                "key": law_info["info"]["key"],
                "dir": law_info["info"]["dir"], "n_rves": law_info["spec"].n_rves,
                "n_particles": law_info["spec"].n_particles, "n_measured_spheres": law_info["n_measured"],
                "packing": [pk.kind for pk in law_info["spec"].packing], "stress_variable": law_info["stress_variable"],
                "stress_range_Pa": list(law_info["stress_range"]), "stress_ratio": law_info["stress_ratio"],
                "stress_ratio_setting": cmp.law_stress_ratio, "bed_stress_ratio": bed_stress_ratio(dem["height"]),
                "branches": law_info["branches"], "validity": dict(law.validity),
                "cost_s": law_info["main"]["cost_s"], "blend": _blend_summary(cmp, law_info)},
        "wall_zone": _zone_summary(scene, dem, zone, bulk, conts["with_alpha_w"]),
        "side_walls": side_block,
        "windows": windows,
        "continuum": {k: {"heat_flow_W": c["heat_flow_W"], "T_at_bins_K": c["T_at_bins"],
                          "T_at_bin_x_K": c["T_at_bin_x"],
                          "outside_validity_fraction": c["outside_validity_fraction"], "k_range": c["k_range"]}
                      for k, c in conts.items()},
    }
    files = []
    if out is not None and scene.output.png:
        _plot_profiles(out / "profiles.png", scene.name, dem,
                       {**conts, **({"wall_zone": zone} if zone is not None else {})}, a, janssen)
        files.append("profiles.png")
        if windows:
            _plot_windows(out / "windows.png", scene.name, windows, law_info)
            files.append("windows.png")
    e_w, e_n = errors["with_alpha_w"], errors["without_alpha_w"]
    report = [
        f"DEM-only: {bed.packing.n} spheres ({'cached bed' if bed_info['cached'] else 'settled now'}), heating "
        f"{cmp.heating}, Q = {heat.heat_flow_W['hot']:.4g} W, alpha_w hot/cold = {dem['walls']['hot'].alpha_w:.4g}/"
        f"{dem['walls']['cold'].alpha_w:.4g} W/(m^2 K), {dem_only:.1f} s",
        f"law: {cmp.law_form}, {law_info['spec'].n_rves} RVEs ({'/'.join(pk.kind for pk in law_info['spec'].packing)}) "
        f"x {law_info['spec'].n_particles} spheres at "
        f"{law_info['stress_range'][0]:g} .. {law_info['stress_range'][1]:g} Pa "
        f"({'cached' if law_info['info']['cached'] else 'computed now'}; cost {law_cost:.1f} s)"
        + (f"; below {cmp.law_blend_stress[0]:g} Pa the law of {law_info['low']['spec'].n_rves} deposited RVEs, "
           f"blended in log sigma up to {cmp.law_blend_stress[1]:g} Pa" if law_info.get("low") else ""),
        f"multiscale with alpha_w: heat flow {100 * e_w['heat_flow_relative_error']:+.1f} %, profile max "
        f"{e_w['profile_max_error_K']:.3g} K, {100 * e_w['profile_fraction_within_spread']:.0f} % of bins within the "
        f"DEM spread ({100 * e_w['profile_fraction_within_spread_bulk']:.0f} % of the bulk bins); "
        f"{time_s['multiscale_per_bed']:.2f} s per bed",
        f"multiscale without alpha_w: heat flow {100 * e_n['heat_flow_relative_error']:+.1f} %, profile max "
        f"{e_n['profile_max_error_K']:.3g} K, {100 * e_n['profile_fraction_within_spread']:.0f} % within the spread",
    ]
    wz = summary["wall_zone"]
    if wz["status"] == "ok":
        report.append(
            f"multiscale wall-zone model (film + {cmp.wall_layer:g} d layer, ratio hot/cold "
            f"{wz['walls']['hot']['layer_ratio']:.3g}/{wz['walls']['cold']['layer_ratio']:.3g}): heat flow "
            f"{100 * wz['heat_flow_relative_error']:+.1f} %, profile max {wz['profile_max_error_K']:.3g} K, "
            f"{100 * wz['profile_fraction_within_spread']:.0f} % of bins within the DEM spread "
            f"({100 * wz['profile_fraction_within_spread_bulk']:.0f} % of the bulk bins)")
    else:
        report.append(f"wall-zone model: {wz['status']}")
    if windows:
        report.append(f"windows ({cmp.window_estimator}): " + "; ".join(
            f"depth {w['depth_m'] * 1e3:.0f} mm k = {w['k']:.3g} +- {w['window_k_std']:.2g} vs law "
            f"{w['law_k']:.3g} +- {w['law_k_std']:.2g} ({'within' if w['within_spread'] else 'outside'})"
            for w in windows))
    return {**summary, "files": files, "report": report, "timings": timings}


def _blend_summary(cmp: CompareSpec, law_info: dict[str, Any]) -> dict[str, Any] | None:
    """summary.json ``law.blend``: the deposit law's sweep and the band (None without ``law_blend``)."""
    low = law_info.get("low")
    if low is None:
        return None
    return {"kind": cmp.law_blend, "stress_Pa": list(cmp.law_blend_stress), "form": "blend",
            "cached": low["info"]["cached"], "key": low["info"]["key"], "dir": low["info"]["dir"],
            "n_rves": low["spec"].n_rves, "n_particles": low["spec"].n_particles,
            "n_measured_spheres": low["n_measured"], "stress_variable": low["stress_variable"],
            "packing": [pk.kind for pk in low["spec"].packing], "branches": low["branches"],
            "validity": dict(low["law"].validity), "cost_s": low["cost_s"]}


def plan(scene) -> dict[str, Any]:
    return {"continuum": {"transient": False, "heat_source": False}}


def template() -> str:
    return f"""kind = "compare"
# The DEM reference bed (a settled column) vs the multiscale chain (periodic-RVE law + continuum)
effects = ["friction", "contact-conduction", "wall-conduction"]

{MATERIAL}
[column]                # dem.column.ColumnSpec; omit for the reference bed (20,000 spheres of 6 mm)
n = 3000
diameter = 6.0e-3       # m
width = 0.06            # m, the square cross-section's side
wall_friction = 0.3     # sphere-wall friction: the Janssen effect
seed = 1

[compare]
heating = "lateral"     # hot wall x-lo, cold x-hi; "vertical": hot bottom, cold lid (needs [column].surcharge)
hot_temperature = 283.0 # K
cold_temperature = 273.0
bins = 16               # DEM bins along the heat flow
stress = "dem"          # the continuum's stress: the measured profile, or "janssen" fitted to it
law_form = "power"
wall_layer = 1.0        # the wall-zone model: film + a layer this many diameters thick, measured (0: off)
side_wall_layer = 1.0   # the side walls' layer (lateral heating), its ratio measured; the law at the interior's porosity
                        # (0 on a column narrower than 6 d + 2 wall_margin: no interior to measure it against)
# law_stress_ratio = "bed"  # the law's RVEs under the bed's sigma_h/sigma_v, read at the mean stress (default 1)
# law_blend = "deposit"     # a law of deposited RVEs below law_blend_stress = [450.0, 2000.0] Pa, blended into the
#                           # sweep's (the bed's connectivity near its surface); its sweep: [compare.blend_sweep]
windows = 3             # ETC windows at several depths
# cache_dir = "..."     # default $GRANETC_CACHE_DIR or ~/.cache/granetc: the bed and the law are made once

[compare.sweep]         # the periodic RVEs of the law (a [sweep] table; stress defaults to the bed's range)
# packing = [{{kind = "deposit"}}]  # RVEs poured under gravity instead (the bed's connectivity near its surface)
n_particles = 300
replicates = 6

{OUTPUT}"""


# ------------------------------------------------------------------------------------------- CLI
DESCRIPTION = ("Run a comparison scene (kind = \"compare\"): the DEM reference bed (a column settled under gravity "
               "with wall friction, heated from the side or from below) against the multiscale chain on the same "
               "geometry (a periodic-RVE sweep over the bed's stress range, its law, the continuum with the measured "
               "stress and porosity profiles, with and without the wall coefficient alpha_w); reports the heat-flow "
               "and profile errors and the time of each stage. The bed and the law are cached "
               "([compare].cache_dir, default $GRANETC_CACHE_DIR or ~/.cache/granetc). Same as granetc run.")
EPILOG = "example: granetc compare examples/compare.toml --out out_compare --json"


def add_arguments(p) -> None:
    p.add_argument("scene", help="compare scene TOML file (kind = \"compare\")")
    p.add_argument("--out", metavar="DIR", help="output directory [default: [output].dir, else out_<scene name>]")
    p.add_argument("--cache-dir", metavar="DIR", help="cache of beds and laws ([compare].cache_dir)")
    p.add_argument("--no-cache", action="store_true", help="make the bed and the law afresh ([compare].cache = false)")
    add_common_arguments(p)


def scene_from_args(args):
    from ..scene.core import read_toml

    path = Path(args.scene)
    data = read_toml(path)
    if args.out:
        data["output"] = {**dict(data.get("output") or {}), "dir": args.out}
    if args.cache_dir or args.no_cache:
        cmp = dict(data.get("compare") or {})
        if args.cache_dir:
            cmp["cache_dir"] = str(Path(args.cache_dir).resolve())
        if args.no_cache:
            cmp["cache"] = False
        data["compare"] = cmp
    return overrides(data, args), path.stem, path.resolve().parent


def finish_cli(scene, result: dict[str, Any], state: dict[str, Any], args) -> int:
    return 0
