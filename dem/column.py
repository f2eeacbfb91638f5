"""A gravity-settled column of spheres between walls: the DEM reference bed of issue 13 (SI units).

``settle_column(spec, material)`` fills a tall box of square cross-section with a loose random
packing (``dem.random_loose``, solid fraction 0.3), lets it fall and settle under gravity with
sphere-sphere and sphere-wall friction (``dem.simulate``, walls fixed) until static, optionally
lowers a servo lid onto the surface and loads it to ``spec.surcharge``, then restores the
material's own Young's modulus when the settling ran with a softer one (``spec.settle_modulus``:
the automatic time step grows as sqrt(E)). The modulus is restored in stages of at most a factor
10, each re-equilibrated until static: one jump of 10^4 at the soft overlaps would blow the bed
apart. Overlaps shrink, the structure stays (docs/dem.md, "The reference bed", measures both ways).

Restoring the modulus lifts the bed (the soft overlaps of every layer shrink by a factor ~(E/E_soft)^(2/3)),
and that upward slip along the side walls reverses their friction: the walls then push the bed down and the
bottom can carry more than the weight (measured: 1.06 W on 300 spheres; on 150 spheres 1.07 W, 1.00 W or 0.92 W
depending on the round-off of the platform and kernel: the outcome is chaotic), the opposite of Janssen. So the
restore stages run at ``reload_gravity`` (0.1) of gravity and a last stage ("reload") brings gravity back:
the bed compresses, slips down along the walls, and the wall friction holds it up again (0.92 W).
Intermediate stages stop at ``INTERMEDIATE_TOL_FACTOR`` (10) times the static tolerances; the last stage (and
``result.converged``) uses the given ones.

Without a lid the top of the box is lowered after settling to a plane 1e-3 mean diameters above
the highest sphere: no sphere touches it, and the box is the bed's envelope.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from ._mapping import reject_unknown_keys
from .compress import CompressionResult, CompressionSettings
from .generate import MAX_DIAMETER_STD, random_loose, truncated_normal_diameters
from .materials import Material
from .network import ContactNetwork
from .packing import Packing
from .simulate import SimulationState, simulate

__all__ = ["ColumnSpec", "ColumnBed", "settle_column", "run_stage", "FILL_SOLID_FRACTION", "COLUMN_FORMAT",
           "COLUMN_VERSION", "SETTLE_UNUSED_SETTINGS", "settle_settings_key"]

logger = logging.getLogger(__name__)

#: CompressionSettings fields settle_column does not read (dem.compress's own protocol: the minimiser, the
#: servo's settling phase, the adaptive time step); a cached bed's key leaves them out, so changing their
#: defaults does not re-settle a bed that would come out the same
SETTLE_UNUSED_SETTINGS = ("minimiser", "fire_dt_max_factor", "settle_stress_error", "settle_local_damping",
                          "max_time_step_factor", "contact_time_step_factor", "continuation_stress_ratio",
                          "continuation_min_factor", "settle_max_time_step_factor", "settle_contact_time_step_factor",
                          "ramp_max_time_step_factor", "spin_time_step_limit", "spin_stall_checks",
                          "spin_stall_progress", "mass_scaling_radius_factor",
                          "contact_limit_stiffness")


def settle_settings_key(settings: CompressionSettings | None) -> dict[str, Any]:
    """The resolved settings a settled bed depends on (JSON-ready): ``settings.to_dict()`` (every default filled
    in) without :data:`SETTLE_UNUSED_SETTINGS`."""
    d = (settings or CompressionSettings()).to_dict()
    return {k: v for k, v in d.items() if k not in SETTLE_UNUSED_SETTINGS}


#: solid fraction of the loose fill the column settles from (-)
FILL_SOLID_FRACTION = 0.3
#: width of the cross-section when ``ColumnSpec.width`` is None, in mean diameters (-)
DEFAULT_WIDTH_DIAMETERS = 15.0
#: largest modulus ratio of one restore stage (-)
RESTORE_STAGE_FACTOR = 10.0
#: gap between the highest sphere and the top plane of a bed without lid, in mean diameters (-)
TOP_GAP_DIAMETERS = 1e-3
#: the restore stages run at this fraction of gravity, then a last stage reloads the bed to full gravity
RELOAD_GRAVITY = 0.1
#: intermediate restore stages stop at this many times the unbalanced-force and kinetic-energy tolerances
INTERMEDIATE_TOL_FACTOR = 10.0
#: steps per chunk of a settling stage; the spins are zeroed between chunks (see ``settle_column``)
SPIN_QUENCH_STEPS = 20_000
COLUMN_FORMAT = "granetc-column-bed"
COLUMN_VERSION = 1
_EFFECTS = frozenset({"friction", "gravity"})


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class ColumnSpec:
    """What column to settle (SI units).

    Attributes:
        n: number of spheres.
        diameter: mean diameter (m).
        diameter_std: standard deviation of the diameter as a fraction of the mean (-), as in ``dem.random_loose``.
        width: side of the square x-y cross-section (m); None = 15 mean diameters.
        wall_friction: sphere-wall Coulomb friction coefficient (-); the Janssen effect needs > 0.
        surcharge: stress of a servo lid on the top (Pa); 0 = free surface, no lid.
        settle_modulus: Young's modulus the column is filled and settled with (Pa), below the material's;
            None = settle at the material's own modulus.
        seed: random seed of the fill (``np.random.default_rng``).
        periodic_sides: True: the cell is periodic in x and y (no side walls, no Janssen effect: a deposited RVE,
            ``dem.deposit``); the floor and the lid keep ``wall_friction``. False: the four side walls.
    """

    n: int = 20_000
    diameter: float = 6e-3
    diameter_std: float = 0.25
    width: float | None = None
    wall_friction: float = 0.3
    surcharge: float = 0.0
    settle_modulus: float | None = 5e6
    seed: int = 1
    periodic_sides: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.n, bool) or not isinstance(self.n, (int, np.integer)) or self.n < 2:
            raise ValueError(f"column n must be an integer >= 2 spheres, got {self.n!r}")
        object.__setattr__(self, "n", int(self.n))
        if not (_finite(self.diameter) and self.diameter > 0):
            raise ValueError(f"column diameter must be a finite number > 0 m, got {self.diameter!r}")
        if not (_finite(self.diameter_std) and 0 <= self.diameter_std <= MAX_DIAMETER_STD):
            raise ValueError(f"column diameter_std must be a fraction of the mean diameter in "
                             f"[0, {MAX_DIAMETER_STD}], got {self.diameter_std!r}")
        dmax = self.diameter * (1.0 + 2.0 * self.diameter_std)
        if self.width is not None and not (_finite(self.width) and self.width >= 2.0 * dmax):
            raise ValueError(f"column width must be a finite number >= two of the largest diameters "
                             f"({2.0 * dmax:g} m), or None for {DEFAULT_WIDTH_DIAMETERS:g} mean diameters; "
                             f"got {self.width!r}")
        if not (_finite(self.wall_friction) and self.wall_friction >= 0):
            raise ValueError(f"column wall_friction must be a finite number >= 0, got {self.wall_friction!r}")
        if not (_finite(self.surcharge) and self.surcharge >= 0):
            raise ValueError(f"column surcharge must be a finite number >= 0 Pa (0: free surface), "
                             f"got {self.surcharge!r}")
        if self.settle_modulus is not None and not (_finite(self.settle_modulus) and self.settle_modulus > 0):
            raise ValueError(f"column settle_modulus must be a finite number > 0 Pa, or None for the material's "
                             f"modulus; got {self.settle_modulus!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ValueError(f"column seed must be an integer >= 0, got {self.seed!r}")
        object.__setattr__(self, "seed", int(self.seed))
        if not isinstance(self.periodic_sides, (bool, np.bool_)):
            raise ValueError(f"column periodic_sides must be true or false, got {self.periodic_sides!r}")
        object.__setattr__(self, "periodic_sides", bool(self.periodic_sides))

    @property
    def side(self) -> float:
        """The side of the cross-section (m): ``width`` or 15 mean diameters."""
        return float(self.width) if self.width is not None else DEFAULT_WIDTH_DIAMETERS * self.diameter

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> "ColumnSpec":
        """Build from a TOML/JSON table; unknown keys are an error with a did-you-mean hint."""
        reject_unknown_keys(d, cls, "column")
        return cls(**dict(d))

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def fingerprint(self) -> str:
        """A stable hash of the spec (16 hex digits), for caches."""
        d = self.to_dict()
        if not d["periodic_sides"]:
            d.pop("periodic_sides")  # added later: left out at its default, so cached beds keep their key
        text = json.dumps({k: (None if v is None else (float(v) if isinstance(v, float) else v))
                           for k, v in sorted(d.items())}, sort_keys=True)
        return hashlib.sha256(f"{COLUMN_FORMAT}/{COLUMN_VERSION}:{text}".encode()).hexdigest()[:16]


@dataclass(frozen=True)
class ColumnBed:
    """A settled column.

    Attributes:
        spec: what was settled.
        packing: the final spheres; box_lo/box_hi: the side walls on x and y, the bottom at z-lo (0); z-hi is
            the lid (surcharge > 0) or a plane 1e-3 mean diameters above the highest sphere (no contacts).
        contacts: the final contact network (normal forces), with the sphere-wall contacts.
        result: the final averages and convergence of the last ``dem.simulate`` call (``result.converged``);
            its packing, stress and solid fraction refer to ``packing``'s box.
        surface_height: the bed's top above the bottom wall (m): the lid position, or for a free surface the mean
            over a grid of ~1-diameter cells of the cross-section of the highest sphere top in the cell.
        timings: seconds: "fill", "settle" (settling and lid), "restore" (the modulus stages), "total".
        info: JSON-ready details (steps and time step per stage, the restore moduli).
    """

    spec: ColumnSpec
    packing: Packing
    contacts: ContactNetwork
    result: CompressionResult
    surface_height: float
    timings: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def weight_of(self, material: Material, gravity: float = 9.81) -> float:
        """The bed's weight (N): sum of sphere masses times |g|."""
        return float(material.density * gravity * self.packing.solid_volume)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary."""
        return {"spec": self.spec.to_dict(), "fingerprint": self.spec.fingerprint(),
                "surface_height": float(self.surface_height), "timings": dict(self.timings), "info": self.info,
                **{k: v for k, v in self.result.summary().items() if k not in ("timings",)}}

    def save(self, path) -> Path:
        """Write the bed to one ``.npz`` file, atomically (``dem.io.atomic_write``)."""
        from .io import atomic_write, write_npz

        path = Path(path)
        if path.suffix.lower() != ".npz":
            raise ValueError(f"column bed files end in .npz, got {str(path)!r}")
        pk, c, r = self.packing, self.contacts, self.result
        data = {"format": np.array(COLUMN_FORMAT), "version": np.array(COLUMN_VERSION),
                "spec": np.array(json.dumps(self.spec.to_dict())),
                "surface_height": np.array(self.surface_height),
                "timings": np.array(json.dumps(self.timings)), "info": np.array(json.dumps(self.info))}
        for name in ("positions", "radii", "box_lo", "box_hi", "periodic", "material_ids"):
            data[f"packing.{name}"] = getattr(pk, name)
        for f in dataclasses.fields(ContactNetwork):
            data[f"contacts.{f.name}"] = getattr(c, f.name)
        meta = {}
        for f in dataclasses.fields(CompressionResult):
            if f.name in ("packing", "contacts"):
                continue
            v = getattr(r, f.name)
            if isinstance(v, np.ndarray):
                data[f"result.{f.name}"] = v
            elif v is None:
                meta[f.name] = None
            elif isinstance(v, frozenset):
                meta[f.name] = sorted(v)
            elif isinstance(v, tuple):
                meta[f.name] = list(v)
            elif isinstance(v, (bool, np.bool_)):
                meta[f.name] = bool(v)
            elif isinstance(v, (int, np.integer)):
                meta[f.name] = int(v)
            elif isinstance(v, (float, np.floating)):
                meta[f.name] = repr(float(v))  # repr keeps every bit (and nan/inf)
            else:
                meta[f.name] = v
        data["result_meta"] = np.array(json.dumps(meta))

        return atomic_write(path, lambda tmp: write_npz(tmp, data))

    @classmethod
    def load(cls, path) -> "ColumnBed":
        """Read a bed written by ``save``; a file of another format or version is a ValueError."""
        from .io import read_npz

        d = read_npz(path, "column bed file")
        if str(d.get("format", "")) != COLUMN_FORMAT:
            raise ValueError(f"{str(path)!r} is not a granetc column bed file (ColumnBed.save)")
        if int(d["version"]) != COLUMN_VERSION:
            raise ValueError(f"{str(path)!r} is a column bed file of version {int(d['version'])}; this granetc reads "
                             f"version {COLUMN_VERSION}: settle the column again")
        try:
            spec = ColumnSpec.from_mapping(json.loads(str(d["spec"])))
            pk = Packing(*(d[f"packing.{k}"] for k in ("positions", "radii", "box_lo", "box_hi", "periodic",
                                                          "material_ids")))
            net = ContactNetwork(*(d[f"contacts.{f.name}"] for f in dataclasses.fields(ContactNetwork)))
            meta = json.loads(str(d["result_meta"]))
            kw: dict[str, Any] = {}
            for f in dataclasses.fields(CompressionResult):
                if f.name in ("packing", "contacts"):
                    continue
                if f"result.{f.name}" in d:
                    kw[f.name] = d[f"result.{f.name}"]
                    continue
                if f.name not in meta and (f.default is not dataclasses.MISSING
                                           or f.default_factory is not dataclasses.MISSING):
                    # a record field added after the file was written (e.g. ``phases``): the bed itself is the
                    # same, so it keeps loading with the field's default instead of forcing a re-settle
                    kw[f.name] = f.default if f.default is not dataclasses.MISSING else f.default_factory()
                    continue
                v = meta[f.name]
                if f.name == "effects":
                    v = frozenset(v)
                elif f.name == "control":
                    v = tuple(v)
                elif isinstance(v, str) and f.name != "contact_model":
                    v = float(v)
                kw[f.name] = v
            res = CompressionResult(pk, net, **kw)
            return cls(spec, pk, net, res, float(d["surface_height"]), json.loads(str(d["timings"])),
                       json.loads(str(d["info"])))
        except KeyError as exc:
            raise ValueError(f"column bed file {str(path)!r} lacks key {exc}") from None


def _fill(spec: ColumnSpec) -> Packing:
    """The loose fill: random_loose in a box of the spec's cross-section (the height follows from phi = 0.3)."""
    w = spec.side
    # random_loose draws the diameters first from default_rng(seed): the same draw gives the box volume
    d = truncated_normal_diameters(spec.n, spec.diameter, spec.diameter_std, np.random.default_rng(spec.seed))
    volume = float(np.sum(math.pi / 6.0 * d ** 3)) / FILL_SOLID_FRACTION
    aspect = volume / w ** 3
    pk = random_loose(spec.n, spec.diameter, diameter_std=spec.diameter_std, solid_fraction=FILL_SOLID_FRACTION,
                      aspect=(1.0, 1.0, aspect), periodic=(spec.periodic_sides, spec.periodic_sides, False),
                      seed=spec.seed)
    if not np.allclose(pk.lengths[:2], w, rtol=1e-9, atol=0):  # pragma: no cover - guards the draw above
        raise RuntimeError(f"fill box {pk.lengths.tolist()} does not have the width {w} m")
    hi = pk.box_hi.copy()
    hi[:2] = w
    return Packing(pk.positions, pk.radii, pk.box_lo, hi, pk.periodic, pk.material_ids)


def _with_box(state: SimulationState, hi_z: float) -> SimulationState:
    pk = state.packing
    hi = pk.box_hi.copy()
    hi[2] = hi_z
    pk2 = Packing(pk.positions, pk.radii, pk.box_lo, hi, pk.periodic, pk.material_ids)
    wv = state.wall_velocities.copy()
    wv[5] = 0.0
    return dataclasses.replace(state, packing=pk2, wall_velocities=wv)


def free_surface_height(packing: Packing) -> float:
    """Mean over a grid of ~1-mean-diameter cells of the x-y cross-section of the highest sphere top in the cell,
    above the bottom wall (m); cells without a sphere centre are left out."""
    d = 2.0 * float(packing.radii.mean())
    lo, L = packing.box_lo, packing.lengths
    nc = np.maximum(1, np.floor(L[:2] / d)).astype(np.int64)
    c = np.clip(np.floor((packing.positions[:, :2] - lo[:2]) / L[:2] * nc).astype(np.int64), 0, nc - 1)
    cell = c[:, 0] * nc[1] + c[:, 1]
    top = np.full(int(np.prod(nc)), -np.inf)
    np.maximum.at(top, cell, packing.positions[:, 2] + packing.radii)
    top = top[np.isfinite(top)]
    return float(top.mean() - lo[2])


#: the translational kinetic energy of a settled column is below this fraction of M |g| d_mean times the
#: kinetic-energy tolerance (the static criteria leave out spheres with fewer than two contacts: falling ones)
REST_ENERGY_FRACTION = 1e-3


def _at_rest(state: SimulationState, material: Material, settings: CompressionSettings) -> bool:
    pk = state.packing
    m = material.density * 4.0 / 3.0 * math.pi * pk.radii ** 3
    ke = 0.5 * float(np.sum(m * np.sum(state.velocities ** 2, axis=1)))
    scale = float(m.sum()) * abs(settings.gravity[2]) * 2.0 * float(pk.radii.mean())
    return ke <= REST_ENERGY_FRACTION * settings.kinetic_energy_tol * scale


def _restore_moduli(e_soft: float, e_real: float) -> list[float]:
    k = max(1, math.ceil(math.log(e_real / e_soft) / math.log(RESTORE_STAGE_FACTOR) - 1e-12))
    return [e_soft * (e_real / e_soft) ** (i / k) for i in range(1, k)] + [e_real]


def run_stage(state, material: Material, stage: str, settings: CompressionSettings, *, surcharge: float = 0.0,
              info: dict | None = None, progress: Callable[[int, dict], Any] | None = None):
    """One settling stage of a column: ``dem.simulate`` with friction and gravity until static and at rest.

    The walls are fixed (``surcharge`` 0) or the lid (the z-hi wall) is servo-loaded to ``surcharge`` (Pa). The
    stage runs in chunks of ``SPIN_QUENCH_STEPS`` steps with the spins zeroed between chunks (``settle_column``);
    it is over when the static criteria of ``settings`` hold and :func:`_at_rest`, or after ``settings.max_steps``.
    Appends the stage's steps, time step and convergence to ``info["stages"]`` (when given).

    Returns:
        the last ``dem.SimulationResult``.
    """
    cb = None if progress is None else (lambda step, st: progress(step, dict(st, stage=stage)))
    kw = dict(walls="servo", stress=(0.0, 0.0, float(surcharge))) if surcharge > 0 else dict(walls="fixed")
    # chunks of SPIN_QUENCH_STEPS steps with the spins zeroed between chunks: a sphere held by two contacts
    # can spin about the line through them with no torque to stop it (seen: its spin grew for 5e5 steps and
    # kept the kinetic-energy ratio above tolerance); a static state has no spin, so this only removes energy
    done, t_stage, quenches = 0, time.perf_counter(), 0
    offset, falling = 0, False
    while True:
        chunk = min(SPIN_QUENCH_STEPS, settings.max_steps - done)
        cb_k = None if cb is None else (lambda step, st, o=offset: cb(step + o, st))
        # static by the criteria but not at rest (spheres still falling): run a fixed stretch, not until static
        res = simulate(state, material, effects=_EFFECTS, settings=settings.replace(max_steps=chunk), progress=cb_k,
                       steps=min(chunk, 50 * settings.check_interval) if falling else None, **kw)
        done += res.n_steps
        offset = done
        rest = _at_rest(res.state, material, settings)
        if (res.static and rest) or done >= settings.max_steps:
            break
        falling = res.static and not rest
        state = dataclasses.replace(res.state, angular_velocities=np.zeros_like(res.state.angular_velocities))
        quenches += 1
    converged = bool(res.static and _at_rest(res.state, material, settings))
    if info is not None:
        info.setdefault("stages", []).append({
            "stage": stage, "youngs_modulus": float(material.youngs_modulus), "steps": done,
            "time_step": float(res.averages.time_step), "converged": converged, "spin_quenches": quenches,
            "seconds": time.perf_counter() - t_stage})
    if not converged:
        logger.warning("settle_column: stage %s not static after %d steps; raise settings.max_steps", stage, done)
    return res


def settle_column(spec: ColumnSpec, material: Material, *, settings: CompressionSettings | None = None,
                  progress: Callable[[int, dict], Any] | None = None,
                  reload_gravity: float | None = RELOAD_GRAVITY) -> ColumnBed:
    """Fill, settle under gravity and (optionally) load a column; restore the material's modulus.

    Args:
        spec: the column.
        material: the sphere material (its ``youngs_modulus`` is the final one).
        settings: numerical settings of ``dem.simulate`` (their tolerances define "static"); ``wall_friction``
            is set to ``spec.wall_friction``; gravity must point along -z.
        reload_gravity: the fraction of gravity the restore stages run at before the "reload" stage at full gravity
            (module doc); None: restore at full gravity, no reload. Unused without a restore.
        progress: passed through to every ``dem.simulate`` call: ``progress(step, info)``, ``info["stage"]`` naming
            the stage ("settle", "lid", "restore 1/k", ...).

    A stage is over when the static criteria of ``settings`` hold and the translational kinetic energy of all
    spheres (falling ones too) is below ``REST_ENERGY_FRACTION * kinetic_energy_tol * M |g| d_mean``. Each stage
    runs in chunks of ``SPIN_QUENCH_STEPS`` steps; between chunks the angular velocities
    are set to zero (a sphere held by two contacts can otherwise spin on without a torque to stop it, which keeps
    the kinetic-energy criterion from being met).

    Returns:
        ColumnBed (``result.converged`` False, with a warning logged, when a stage ran out of ``max_steps``).
    """
    t_start = time.perf_counter()
    if not isinstance(spec, ColumnSpec):
        raise ValueError("spec must be a dem.column.ColumnSpec")
    if not isinstance(material, Material):
        raise ValueError("material must be a dem.Material")
    settings = CompressionSettings() if settings is None else settings
    if not isinstance(settings, CompressionSettings):
        raise ValueError("settings must be a dem.CompressionSettings")
    g = settings.gravity
    if not (g[0] == 0.0 and g[1] == 0.0 and g[2] < 0.0):
        raise ValueError(f"a column settles along -z: settings.gravity must be (0, 0, -g) with g > 0, got {g}")
    if reload_gravity is not None and not (_finite(reload_gravity) and 0 < reload_gravity < 1):
        raise ValueError(f"reload_gravity must be a fraction of gravity in (0, 1), or None; got {reload_gravity!r}")
    if spec.settle_modulus is not None and spec.settle_modulus > material.youngs_modulus:
        raise ValueError(f"column settle_modulus {spec.settle_modulus:g} Pa is above the material's Young's modulus "
                         f"{material.youngs_modulus:g} Pa; use a softer one (or None)")
    settings = settings.replace(wall_friction=float(spec.wall_friction))
    soft = material if spec.settle_modulus is None else material.replace(youngs_modulus=float(spec.settle_modulus))
    info: dict[str, Any] = {"stages": []}
    timings: dict[str, float] = {}

    def run(state, mat, stage, settings=settings):
        surcharge = spec.surcharge if stage != "settle" else 0.0
        return run_stage(state, mat, stage, settings, surcharge=surcharge, info=info, progress=progress)

    t0 = time.perf_counter()
    pk = _fill(spec)
    timings["fill"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = run(pk, soft, "settle")
    state = res.state
    if spec.surcharge > 0:
        top = float(np.max(state.packing.positions[:, 2] + state.packing.radii))
        res = run(_with_box(state, top), soft, "lid")
        state = res.state
    timings["settle"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if spec.settle_modulus is not None and spec.settle_modulus < material.youngs_modulus:
        moduli = _restore_moduli(float(spec.settle_modulus), float(material.youngs_modulus))
        # intermediate stages only prepare the next one: looser static tolerances (the last stage has the given ones)
        loose = settings.replace(unbalanced_force_tol=INTERMEDIATE_TOL_FACTOR * settings.unbalanced_force_tol,
                                 kinetic_energy_tol=INTERMEDIATE_TOL_FACTOR * settings.kinetic_energy_tol)
        if reload_gravity is not None:
            loose = loose.replace(gravity=tuple(float(reload_gravity) * x for x in settings.gravity))
        for k, e in enumerate(moduli):
            last = k == len(moduli) - 1
            mat = material if last else material.replace(youngs_modulus=e)
            res = run(state, mat, f"restore {k + 1}/{len(moduli)}",
                      settings if (last and reload_gravity is None) else loose)
            state = res.state
        if reload_gravity is not None:
            res = run(state, material, "reload")
            state = res.state
    timings["restore"] = time.perf_counter() - t0
    final = state.packing
    if spec.surcharge > 0:
        pk_out = final
        surface = float(final.box_hi[2] - final.box_lo[2])
    else:
        d_mean = 2.0 * float(final.radii.mean())
        top = float(np.max(final.positions[:, 2] + final.radii))
        pk_out = _with_box(state, top + TOP_GAP_DIAMETERS * d_mean).packing
        surface = free_surface_height(pk_out)
    av = res.averages
    scale = av.packing.volume / pk_out.volume
    result = dataclasses.replace(av, packing=pk_out, stress_tensor=av.stress_tensor * scale,
                                 solid_fraction=pk_out.solid_fraction, porosity=pk_out.porosity,
                                 converged=bool(info["stages"][-1]["converged"]))
    timings["total"] = time.perf_counter() - t_start
    info["n_steps"] = int(sum(s["steps"] for s in info["stages"]))
    return ColumnBed(spec, pk_out, av.contacts, result, surface, timings, info)
