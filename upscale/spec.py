"""Sweep specification: the grid of RVE inputs, replicates and seeds.

A sweep is the product of its axes

    stress (Pa, ascending)  x  packing protocol  x  diameter (m)  x  material
    x  roughness (m)  x  hardness (Pa)  x  gas pressure (Pa)  x  temperature (K)  x  replicate

The stress axis is special: one packing is compressed step by step through the
increasing stresses. A *ladder* is all stresses of one replicate of one combination
of the other axes; every rung of a ladder is one RVE (one record in the store, one
row of one grid point). The gas-pressure and temperature axes do not change the
packing (its seed leaves them out), so the unit of work sent to a worker is a
:class:`Job`: one packing compressed once through the stresses, with every
(gas pressure, temperature) ladder of it evaluated at each rung (one heat-network
build and solve per state). Without gas axes a job is one ladder.

Seeds are derived from the base ``seed`` and the *values* of the non-stress axes
and the replicate number (SHA-256, see :func:`ladder_seed`), so they do not
depend on the order of the axes, on the number of workers, or on which other
points a sweep contains.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from ._mapping import canonical_json, check_keys, dataclass_keys, stable_hash

__all__ = ["PackingProtocol", "SweepSpec", "Ladder", "Job", "ladder_seed", "PACKING_KINDS", "LATTICE_KINDS",
           "POINT_FUNCTION_NAMES"]

#: packing kinds: a random polydisperse loose packing compressed by the servo, a lattice, or a deposit (poured and
#: settled under gravity in a cell periodic in x and y, loaded by a lid: ``dem.deposit``)
PACKING_KINDS = ("random", "sc", "bcc", "fcc", "deposit")
#: the lattice kinds
LATTICE_KINDS = ("sc", "bcc", "fcc")
#: PackingProtocol fields of the deposit kind only (left out of the seed derivation when None, so the seeds of
#: sweeps made before they existed stay the same)
_DEPOSIT_FIELDS = ("width", "slab")
#: sites per lattice unit cell
_SITES = {"sc": 1, "bcc": 2, "fcc": 4}
#: names accepted by ``SweepSpec.point`` (see upscale.sweep.POINT_FUNCTIONS)
POINT_FUNCTION_NAMES = ("dem", "synthetic")


def _finite_pos(name: str, v: Any, unit: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a finite number > 0 {unit}, got {v!r}")
    return float(v)


@dataclass(frozen=True, slots=True)
class PackingProtocol:
    """How a packing is generated and compressed; it sets the porosity branch.

    Attributes:
        kind: ``"random"`` (polydisperse loose packing from ``dem.random_loose``,
            compressed by the servo), a lattice ``"sc"``, ``"bcc"``, ``"fcc"``, or
            ``"deposit"``: ``n_particles`` spheres poured and settled under gravity in a
            cell periodic in x and y with a floor, each rung a servo lid giving the
            interior slab the rung's mean stress (``dem.deposit.deposit_ladder``); its
            records are the slab's measured state and in-situ K (docs/upscale.md).
        friction: Coulomb friction coefficient used *during compression* (-) (a deposit:
            during settling and loading); None keeps the material's. Low friction gives
            dense packings, high friction loose ones (the classic porosity control).
        solid_fraction: solid fraction of the loose random packing before
            compression (-), passed to ``dem.random_loose``; None uses its default.
            (It is the generation fraction, not the final one: the final solid
            fraction is measured and tabulated.)
        label: name of the branch in tables and plots; default from the fields.
        width: deposit only: side of the periodic cross-section in mean diameters (-); None: 6.
        slab: deposit only: thickness of the measured slab in mean diameters (-); None: 3.
    """

    kind: str = "random"
    friction: float | None = None
    solid_fraction: float | None = None
    label: str | None = None
    width: float | None = None
    slab: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in PACKING_KINDS:
            raise ValueError(f"packing kind must be one of {', '.join(PACKING_KINDS)}, got {self.kind!r}")
        if self.friction is not None:
            if isinstance(self.friction, bool) or not isinstance(self.friction, (int, float)) \
                    or not math.isfinite(self.friction) or self.friction < 0:
                raise ValueError(f"packing friction must be a number >= 0 (-), got {self.friction!r}")
        if self.solid_fraction is not None:
            if self.kind != "random":
                raise ValueError(f"solid_fraction applies to random packings only, not to {self.kind!r}")
            if not (isinstance(self.solid_fraction, (int, float)) and 0 < self.solid_fraction < 0.74):
                raise ValueError(f"packing solid_fraction must be in (0, 0.74), got {self.solid_fraction!r}")
        for name in _DEPOSIT_FIELDS:
            v = getattr(self, name)
            if v is None:
                continue
            if self.kind != "deposit":
                raise ValueError(f"packing {name} applies to kind = \"deposit\" only, not to {self.kind!r}")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ValueError(f"packing {name} must be a number > 0 (mean diameters), got {v!r}")
            object.__setattr__(self, name, float(v))
        if self.label is None:
            parts = [self.kind]
            if self.friction is not None:
                parts.append(f"mu{self.friction:g}")
            if self.solid_fraction is not None:
                parts.append(f"phi0{self.solid_fraction:g}")
            if self.width is not None:
                parts.append(f"w{self.width:g}")
            if self.slab is not None:
                parts.append(f"slab{self.slab:g}")
            object.__setattr__(self, "label", "-".join(parts))
        elif not isinstance(self.label, str) or not self.label:
            raise ValueError(f"packing label must be a non-empty string, got {self.label!r}")

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any] | str) -> "PackingProtocol":
        """From a TOML table, or a bare kind string (``"sc"``)."""
        if isinstance(d, str):
            return cls(kind=d)
        check_keys("packing", d, dataclass_keys(cls))
        return cls(**dict(d))


def _stress_axis(v: Any) -> tuple[float, ...]:
    if isinstance(v, Mapping):
        check_keys("stress", v, ("min", "max", "num"))
        missing = [k for k in ("min", "max", "num") if k not in v]
        if missing:
            raise ValueError(f"stress table needs min, max (Pa) and num; missing {', '.join(missing)}")
        lo = _finite_pos("stress.min", v["min"], "Pa")
        hi = _finite_pos("stress.max", v["max"], "Pa")
        num = v["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise ValueError(f"stress.num must be an integer >= 1, got {num!r}")
        if hi < lo or (num > 1 and hi == lo):
            raise ValueError(f"stress.max must be > stress.min, got min={lo:g} max={hi:g} Pa")
        vals = [lo] if num == 1 else np.geomspace(lo, hi, num).tolist()
        # geomspace ends are exact; round the interior so seeds/keys print stably
        return tuple(float(f"{x:.12g}") for x in vals)
    vals = (v,) if isinstance(v, (int, float)) else tuple(v)
    if not vals:
        raise ValueError("stress needs at least one value (Pa)")
    out = tuple(_finite_pos("stress", x, "Pa") for x in vals)
    if any(b <= a for a, b in zip(out, out[1:])):
        raise ValueError(f"stress values must be strictly increasing (one packing is compressed step by step), "
                         f"got {list(out)}")
    return out


def _axis(name: str, v: Any, *, unit: str, allow_none: bool = False) -> tuple[Any, ...]:
    vals = tuple(v) if isinstance(v, (list, tuple)) else (v,)
    if not vals:
        raise ValueError(f"{name} needs at least one value")
    out = []
    for x in vals:
        if x is None and allow_none:
            out.append(None)
        else:
            out.append(_finite_pos(name, x, unit))
    if len(set(out)) != len(out):
        raise ValueError(f"{name} values must be distinct, got {list(out)}")
    return tuple(out)


@dataclass(frozen=True, slots=True)
class Ladder:
    """One series of RVEs: one packing at every stress of the sweep, in one (gas pressure, temperature) state.

    The records of the store are per ladder and rung; the ladders that differ only in the gas
    axes share their packing and are computed together (a :class:`Job`).

    Attributes:
        key: file-name-safe identifier of the ladder (``p0-d0-m0-r0-h0-rep0``; with gas-pressure or
            temperature axes ``p0-d0-m0-r0-h0-g0-t0-rep0``).
        index: (packing, diameter, material, roughness, hardness, gas_pressure, temperature) axis indices.
        replicate: replicate number (0-based).
        seed: packing seed derived by :func:`ladder_seed`.
    """

    key: str
    index: tuple[int, int, int, int, int, int, int]
    replicate: int
    seed: int


@dataclass(frozen=True, slots=True)
class Job:
    """The unit of work: one packing compressed once through every stress, its ladders evaluated at each rung.

    Attributes:
        key: identifier of the job: the ladder key without the ``g<i>-t<j>-`` part
            (``p0-d0-m0-r0-h0-rep0``); it names no file (records and failures are per ladder).
        ladders: the ladders sharing the packing, one per (gas pressure, temperature) state, in the
            order of :meth:`SweepSpec.ladders`; all have the same seed and replicate.
    """

    key: str
    ladders: tuple[Ladder, ...]

    @property
    def seed(self) -> int:
        return self.ladders[0].seed

    @property
    def replicate(self) -> int:
        return self.ladders[0].replicate


def _seed_packing(p: PackingProtocol) -> dict[str, Any]:
    """The protocol's fields as the seed derivation sees them: the deposit-only fields only when set."""
    return {k: v for k, v in dataclasses.asdict(p).items() if k not in _DEPOSIT_FIELDS or v is not None}


def ladder_seed(base_seed: int, axis_values: Mapping[str, Any], replicate: int) -> int:
    """Deterministic packing seed from the base seed, the point's axis values and the replicate.

    ``int(sha256(canonical_json([base_seed, axis_values, replicate]))[:15], 16)``: a
    60-bit integer, identical on every machine and independent of the axis order.
    """
    text = canonical_json([int(base_seed), dict(axis_values), int(replicate)])
    return int(hashlib.sha256(text.encode()).hexdigest()[:15], 16)


@dataclass(frozen=True, slots=True)
class SweepSpec:
    """A grid of RVEs to compute (the ``[sweep]`` table of a scene).

    Attributes:
        name: label used in the table provenance.
        stress: target stresses (Pa), strictly increasing; in TOML a list or
            ``{min, max, num}`` for log-spaced values.
        packing: packing protocols (porosity branches), see :class:`PackingProtocol`.
        diameter: mean particle diameters (m).
        diameter_std: standard deviation of the diameters relative to the mean (-)
            (the paper: 0.25); ignored by lattices.
        material: materials, each a preset name (``"zhang2011"``), a path to a
            TOML/JSON material file, or a table of Material fields
            (``preset`` key allowed).
        roughness: RMS surface roughness overrides (m); ``None`` (TOML: omit the
            key) keeps the material's value.
        hardness: Vickers microhardness overrides (Pa), same convention.
        gas_pressure: gas pressure in the pores (Pa); ``None`` = vacuum: the ``gas-conduction``
            effect is off for that column (TOML: ``gas_pressure = [100.0, 1.0e5]``; a vacuum column
            needs the Python API or omitting the key). With point = "dem" a pressure needs the
            thermal effect ``gas-conduction``; it overrides ``gas.pressure``.
        temperature: temperature of the RVE (K) seen by the gas and radiation paths; ``None`` keeps
            ``gas.temperature`` / ``radiation.temperature`` (their defaults, 300 K). With point = "dem" a
            temperature needs ``gas-conduction`` or ``radiation``.
        stress_ratio: sigma_h / sigma_v of the compression (-), > 0: the lateral (x, y) over the vertical (z)
            normal stress. 1 (default): isotropic. Otherwise each rung's stress s is the MEAN compressive stress
            tr(sigma)/3 and the target tensor is (3 s / (1 + 2 r)) (r, r, 1), so the stress axis, the records'
            ``mean_stress`` and a law's stress all mean the same thing (a law of such a sweep is queried at the
            mean stress; its tensor carries the anisotropy, K_xx = K_yy < K_zz for r < 1). Random and lattice
            packings only (a deposit's lid sets sigma_v alone); the packings' seeds do not depend on it (the
            RVEs of a sweep at another ratio are the same packings, compressed otherwise: paired). In the
            fingerprint only when not 1 (the keys of isotropic sweeps stay those of before it existed).
        n_particles: particles per RVE (lattices: rounded to whole unit cells).
        replicates: packings per grid point with different seeds (the paper: 10).
        seed: base seed of the seed derivation (:func:`ladder_seed`).
        periodic: periodic axes of the RVE (x, y, z).
        aspect: box aspect ratio of random packings (x, y, z).
        mechanics_effects: effects of ``dem.compress`` (e.g. ``["friction"]``).
        thermal_effects: effects of ``dem.thermal.compute_etc``
            (``["contact-conduction"]``, add ``"rough-contact"`` for rough surfaces).
        compression: table for ``dem.CompressionSettings.from_mapping``.
        thermal: table for ``dem.thermal.ThermalSettings.from_mapping``.
        gas: table for ``dem.thermal.GasSettings.from_mapping`` (species, conductivity,
            accommodation, cutoff; pressure and temperature come from the axes when given).
        radiation: table for ``dem.thermal.RadiationSettings.from_mapping`` (emissivity, cutoff;
            temperature from the axis when given).
        point: the RVE function: ``"dem"`` (real DEM + thermal) or ``"synthetic"``
            (a known analytic law with seeded noise, for testing the machinery).
        synthetic: parameters of the synthetic point function (see ``upscale.synthetic``).
    """

    name: str = "sweep"
    stress: tuple[float, ...] = (1.0e4, 1.0e5, 1.0e6, 1.0e7)
    packing: tuple[PackingProtocol, ...] = (PackingProtocol(),)
    diameter: tuple[float, ...] = (6.0e-3,)
    diameter_std: float = 0.25
    material: tuple[Any, ...] = ("zhang2011",)
    roughness: tuple[float | None, ...] = (None,)
    hardness: tuple[float | None, ...] = (None,)
    gas_pressure: tuple[float | None, ...] = (None,)
    temperature: tuple[float | None, ...] = (None,)
    stress_ratio: float = 1.0
    n_particles: int = 500
    replicates: int = 3
    seed: int = 0
    periodic: tuple[bool, bool, bool] = (False, False, False)
    aspect: tuple[float, float, float] = (1.0, 1.0, 1.0)
    mechanics_effects: tuple[str, ...] = ("friction",)
    thermal_effects: tuple[str, ...] = ("contact-conduction",)
    compression: Mapping[str, Any] = field(default_factory=dict)
    thermal: Mapping[str, Any] = field(default_factory=dict)
    gas: Mapping[str, Any] = field(default_factory=dict)
    radiation: Mapping[str, Any] = field(default_factory=dict)
    point: str = "dem"
    synthetic: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        s = object.__setattr__
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"sweep name must be a non-empty string, got {self.name!r}")
        s(self, "stress", _stress_axis(self.stress))
        pk = self.packing if isinstance(self.packing, (list, tuple)) else (self.packing,)
        pk = tuple(p if isinstance(p, PackingProtocol) else PackingProtocol.from_mapping(p) for p in pk)
        if not pk:
            raise ValueError("packing needs at least one protocol")
        labels = [p.label for p in pk]
        if len(set(labels)) != len(labels):
            raise ValueError(f"packing protocols must have distinct labels, got {labels}; set label = ...")
        s(self, "packing", pk)
        s(self, "diameter", _axis("diameter", self.diameter, unit="m"))
        if not (isinstance(self.diameter_std, (int, float)) and 0 <= self.diameter_std < 1):
            raise ValueError(f"diameter_std must be in [0, 1) (relative to the mean), got {self.diameter_std!r}")
        mats = tuple(self.material) if isinstance(self.material, (list, tuple)) else (self.material,)
        if not mats:
            raise ValueError("material needs at least one entry")
        for m in mats:
            if not isinstance(m, (str, Mapping)):
                raise ValueError(f"material entries must be preset names, file paths or tables, got {m!r}")
        s(self, "material", tuple(dict(m) if isinstance(m, Mapping) else m for m in mats))
        s(self, "roughness", _axis("roughness", self.roughness, unit="m", allow_none=True))
        s(self, "hardness", _axis("hardness", self.hardness, unit="Pa", allow_none=True))
        s(self, "gas_pressure", _axis("gas_pressure", self.gas_pressure, unit="Pa", allow_none=True))
        s(self, "temperature", _axis("temperature", self.temperature, unit="K", allow_none=True))
        s(self, "stress_ratio", _finite_pos("stress_ratio", self.stress_ratio, "(sigma_h / sigma_v)"))
        if self.stress_ratio != 1.0:
            if self.point != "dem":
                raise ValueError(f"stress_ratio = {self.stress_ratio:g} needs point = \"dem\" (the synthetic law "
                                 "has no stress tensor); remove stress_ratio")
            dep = [p.label for p in pk if p.kind == "deposit"]
            if dep:
                raise ValueError(f"stress_ratio = {self.stress_ratio:g} does not apply to the deposit packing "
                                 f"{dep[0]!r} (its lid sets sigma_v; sigma_h is the bed's own): use a random or "
                                 "lattice packing, or remove stress_ratio")
        for name in ("n_particles", "replicates"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {v!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")
        per = tuple(bool(x) for x in self.periodic)
        if len(per) != 3:
            raise ValueError(f"periodic must have 3 entries (x, y, z), got {self.periodic!r}")
        s(self, "periodic", per)
        asp = tuple(self.aspect)
        if len(asp) != 3:
            raise ValueError(f"aspect must have 3 entries (x, y, z), got {self.aspect!r}")
        s(self, "aspect", tuple(_finite_pos("aspect", a, "(-)") for a in asp))
        for name in ("mechanics_effects", "thermal_effects"):
            v = getattr(self, name)
            if isinstance(v, str) or not all(isinstance(e, str) for e in v):
                raise ValueError(f"{name} must be a list of effect names, got {v!r}")
            s(self, name, tuple(sorted(set(v))))
        for name in ("compression", "thermal", "gas", "radiation", "synthetic"):
            v = getattr(self, name)
            if not isinstance(v, Mapping):
                raise ValueError(f"{name} must be a table, got {type(v).__name__}")
            s(self, name, dict(v))
        if self.point not in POINT_FUNCTION_NAMES:
            raise ValueError(f"point must be one of {', '.join(POINT_FUNCTION_NAMES)}, got {self.point!r}")
        if self.point == "dem":
            self._check_gas_effects()

    def _check_gas_effects(self) -> None:
        """The gas/radiation axes and tables of a DEM sweep need their thermal effects."""
        gas = "gas-conduction" in self.thermal_effects
        rad = "radiation" in self.thermal_effects
        if any(p is not None for p in self.gas_pressure) and not gas:
            raise ValueError("a gas_pressure value needs the thermal effect 'gas-conduction' "
                             "(add it to effects, or drop the gas_pressure axis)")
        if any(t is not None for t in self.temperature) and not (gas or rad):
            raise ValueError("a temperature value needs the thermal effect 'gas-conduction' or 'radiation' "
                             "(conduction through solid contacts does not depend on it here)")
        if self.gas and not gas:
            raise ValueError("the gas table is read only by the effect 'gas-conduction', which is off")
        if self.radiation and not rad:
            raise ValueError("the radiation table is read only by the effect 'radiation', which is off")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> "SweepSpec":
        """From a TOML table; unknown keys are an error (with a did-you-mean hint)."""
        check_keys("sweep", d, dataclass_keys(cls))
        return cls(**dict(d))

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON/TOML-able); ``SweepSpec.from_mapping(spec.to_dict()) == spec``. ``stress_ratio`` only when
        it is not 1."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name == "packing":
                v = [{k: x for k, x in dataclasses.asdict(p).items() if x is not None} for p in v]
            elif isinstance(v, tuple):
                v = list(v)
            elif isinstance(v, Mapping):
                v = dict(v)
            if f.name == "stress_ratio" and v == 1.0:
                continue  # at its default left out: the plain data (stores' manifests) of isotropic sweeps as before
            out[f.name] = v
        return out

    def replace(self, **changes: Any) -> "SweepSpec":
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ grid
    @property
    def axes(self) -> dict[str, tuple[Any, ...]]:
        """The non-stress axes in index order."""
        return {"packing": tuple(p.label for p in self.packing), "diameter": self.diameter,
                "material": tuple(m if isinstance(m, str) else canonical_json(m) for m in self.material),
                "roughness": self.roughness, "hardness": self.hardness,
                "gas_pressure": self.gas_pressure, "temperature": self.temperature}

    @property
    def n_points(self) -> int:
        """Grid points (stress x the other axes), each with ``replicates`` RVEs."""
        return len(self.stress) * len(self.packing) * len(self.diameter) * len(self.material) \
            * len(self.roughness) * len(self.hardness) * len(self.gas_pressure) * len(self.temperature)

    @property
    def n_rves(self) -> int:
        return self.n_points * self.replicates

    @property
    def has_gas_axes(self) -> bool:
        """True when the gas-pressure or temperature axis is not the default ``(None,)``."""
        return self.gas_pressure != (None,) or self.temperature != (None,)

    def ladders(self) -> list[Ladder]:
        """Every unit of work, in a fixed order."""
        out = []
        ax = self.axes
        long_key = self.has_gas_axes
        for ip, pl in enumerate(ax["packing"]):
            for idd, dv in enumerate(self.diameter):
                for im, mv in enumerate(ax["material"]):
                    for ir, rv in enumerate(self.roughness):
                        for ih, hv in enumerate(self.hardness):
                            # not the gas axes: every (pressure, temperature) column has the same packings
                            values = {"packing": _seed_packing(self.packing[ip]), "diameter": dv,
                                      "material": mv, "roughness": rv, "hardness": hv,
                                      "n_particles": self.n_particles, "diameter_std": self.diameter_std}
                            for ig in range(len(self.gas_pressure)):
                                for it in range(len(self.temperature)):
                                    for rep in range(self.replicates):
                                        key = f"p{ip}-d{idd}-m{im}-r{ir}-h{ih}-" + \
                                            (f"g{ig}-t{it}-" if long_key else "") + f"rep{rep}"
                                        out.append(Ladder(key, (ip, idd, im, ir, ih, ig, it), rep,
                                                          ladder_seed(self.seed, values, rep)))
        return out

    def jobs(self, *, share_packings: bool = True) -> list[Job]:
        """The units of work: the ladders grouped by packing (same non-gas axes and replicate).

        ``share_packings=False`` gives one job per ladder (the layout before the (p, T) states
        shared a compression: every state recompresses the same packing; for comparisons).
        """
        lads = self.ladders()
        if not share_packings:
            return [Job(L.key, (L,)) for L in lads]
        groups: dict[tuple[Any, ...], list[Ladder]] = {}
        for L in lads:
            groups.setdefault(L.index[:5] + (L.replicate,), []).append(L)
        out = []
        for (ip, idd, im, ir, ih, rep), ls in groups.items():
            out.append(Job(f"p{ip}-d{idd}-m{im}-r{ir}-h{ih}-rep{rep}", tuple(ls)))
        return out

    def lattice_cells(self, kind: str) -> tuple[int, int, int]:
        """Unit cells per axis giving about ``n_particles`` lattice sites."""
        c = max(1, round((self.n_particles / _SITES[kind]) ** (1.0 / 3.0)))
        return (c, c, c)

    def fingerprint(self) -> str:
        """Hash of everything that changes the results (not ``name``)."""
        d = self.to_dict()
        d.pop("name")
        # fields added after stores existed: left out at their defaults, so old stores resume
        for key in ("gas_pressure", "temperature"):
            if d[key] == [None]:
                d.pop(key)
        for key in ("gas", "radiation"):
            if not d[key]:
                d.pop(key)
        return stable_hash(d)  # stress_ratio: in d only when not 1 (to_dict)

    def resolved_settings(self) -> dict[str, Any]:
        """The compression and thermal settings the DEM workers will use, every default filled in (JSON-ready;
        ``{}`` for the synthetic point). The fingerprint hashes the tables as written, so old stores keep their
        key; a default that changes between versions changes this instead (checked when a store resumes)."""
        if self.point != "dem":
            return {}
        import json

        import dem
        import dem.thermal as thermal

        from .point import thermal_mapping

        d = {"compression": dem.CompressionSettings.from_mapping(self.compression).to_record(),
             "thermal": thermal.ThermalSettings.from_mapping(thermal_mapping(self.thermal)).to_dict()}
        return json.loads(json.dumps(d))

    def cache_key(self) -> str:
        """Key of a cached result of this sweep: the fingerprint, plus a hash of the resolved settings for the
        DEM point (a cache must not serve results made with other defaults)."""
        r = self.resolved_settings()
        return self.fingerprint() if not r else f"{self.fingerprint()}-{stable_hash(r)[:8]}"

    def task(self, job: Job | Ladder, out_dir: str | None = None) -> dict[str, Any]:
        """The plain-dict job sent to a worker (picklable, JSON-able); a :class:`Ladder` is a one-ladder job.

        ``states`` lists the job's ladders: ``{"key", "index", "gas_pressure", "temperature"}``.
        """
        if isinstance(job, Ladder):
            job = Job(job.key, (job,))
        ip, idd, im, ir, ih = job.ladders[0].index[:5]
        return {
            "key": job.key, "replicate": job.replicate, "seed": job.seed,
            "states": [{"key": L.key, "index": list(L.index), "gas_pressure": self.gas_pressure[L.index[5]],
                        "temperature": self.temperature[L.index[6]]} for L in job.ladders],
            "point": self.point, "stress": list(self.stress),
            "packing": dataclasses.asdict(self.packing[ip]),
            "cells": (list(self.lattice_cells(self.packing[ip].kind)) if self.packing[ip].kind in LATTICE_KINDS
                      else None),
            "diameter": self.diameter[idd], "diameter_std": self.diameter_std,
            "material": self.material[im], "roughness": self.roughness[ir], "hardness": self.hardness[ih],
            "n_particles": self.n_particles, "stress_ratio": self.stress_ratio,
            "periodic": list(self.periodic), "aspect": list(self.aspect),
            "mechanics_effects": list(self.mechanics_effects), "thermal_effects": list(self.thermal_effects),
            "compression": dict(self.compression), "thermal": dict(self.thermal),
            "gas": dict(self.gas), "radiation": dict(self.radiation),
            "synthetic": dict(self.synthetic), "out_dir": out_dir,
        }
