"""Compression of a packing to a target stress until static (DEM mechanics, paper section 2).

``compress(packing, materials, stress)`` drives servo walls on the non-periodic axes and the
lengths of a periodic cell (affine remapping) on periodic axes to the target stress and
integrates Newton's equations (Eq. 1) with the contact law of Eq. (2)-(3) until the packing is static: the unbalanced-force ratio, the kinetic-energy ratio and the
stress error (walls and servo cell axes) are all below their tolerances.

Time step: dt = b r_min / lambda (paper section 2) with lambda the Rayleigh wave speed
lambda_R = (0.1631 nu + 0.8766) sqrt(G / rho) (Li, Xu & Thornton 2005), the smallest over
the materials. With b = 1 the step is 1/pi of the Rayleigh time pi r_min / lambda_R; a
user time step above that bound (b > 1) is refused.
"""
from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from . import averages
from .contact import contact_law, pair_tables
from ._mapping import reject_unknown_keys
from .effects import MECHANICS_EFFECTS, validate_effects
from .materials import Material
from .network import ContactNetwork
from .neighbours import build_pairs, check_periodic_box, pair_list
from .packing import Packing

__all__ = ["CompressionSettings", "CompressionResult", "compress", "detect_contacts", "rayleigh_wave_speed",
           "critical_time_step", "auto_time_step", "MECHANICS_EFFECTS"]

logger = logging.getLogger(__name__)

#: effects the mechanics engine compiles in or out

#: values of ``CompressionSettings.minimiser``
MINIMISERS = ("none", "fire", "fire-settle")
#: values of ``CompressionSettings.spin_time_step_limit``: off, in every phase, in the settling phase, in the settling
#: phase once it has stalled (round 9's rule: no new all-time lowest), in each settling stage once it has stalled
#: since its highest check (round 10's rule)
SPIN_TIME_STEP_LIMITS = (None, "always", "settle", "stall", "stall-peak")
#: what the adaptive step's contact limits take as a contact's stiffness: 1.5 F / delta of the elastic normal force
#: at its overlap ("elastic", round 11), or of the whole normal force, the dashpot's part included (None, rounds 1-10)
CONTACT_LIMIT_STIFFNESSES = ("elastic", None)


def _from_mapping(cls, d: Mapping[str, Any]):
    reject_unknown_keys(d, cls, cls.__name__)
    d = dict(d)
    # TOML has no null: "none" sets a field that may be None to None (e.g. round 10's protocol, ROUND10, in a scene)
    optional = {f.name for f in dataclasses.fields(cls) if "None" in str(f.type)}
    for k in optional & set(d):
        if isinstance(d[k], str) and d[k].lower() == "none":
            d[k] = None
    if "gravity" in d:
        d["gravity"] = tuple(float(x) for x in d["gravity"])
    return cls(**d)


@dataclass(frozen=True, slots=True)
class CompressionSettings:
    """Numerical settings of ``compress`` (SI units).

    Attributes:
        contact_model: a key of ``dem.contact.CONTACT_MODELS``: ``"hertz"`` (Hertz-Mindlin) or ``"linear"``
            spring-dashpot (Eq. 2).
        time_step_factor: b in dt = b r_min / lambda_R (-), in (0, 1].
        time_step: fixed time step (s); None = automatic. Above the bound r_min/lambda_R it is an error.
        max_steps: give up (result.converged = False) after this many steps.
        unbalanced_force_tol: static when mean |net force| / mean |contact force| is below this (-).
        kinetic_energy_tol: static when the kinetic energy of the non-rattlers (>= 2 contacts)
            / sum_c f_n delta is below this (-).
        stress_tol: static when every servo wall's stress, and the Love-Weber stress sigma_aa on every servo
            periodic axis, is within this relative error of its target (-).
        check_interval: steps between convergence checks (and progress calls).
        local_damping: Cundall's non-viscous local damping coefficient alpha on particles (-), in [0, 1):
            a numerical device that removes kinetic energy; it does not change a static state.
        wall_damping: the same for the walls (-), in [0, 1).
        wall_mass_factor: wall mass as a multiple of the mass of one layer of particles on the wall,
            rho_solid * phi * A * d_mean (-).
        servo_gain: the wall equation is m_w dv/dt = servo_gain (F_contact - sigma A) (-), > 0.
        max_wall_speed: wall speed limit (m/s); None = ``wall_speed_factor`` lambda_R. A servo periodic
            length changes at most at twice this speed (as the two walls of an axis); its inertia is
            ``wall_mass_factor`` times one layer of particles on the cell face, its damping ``wall_damping``.
        wall_speed_factor: wall speed limit as a fraction of the Rayleigh wave speed (-).
        gravity: gravity vector g (m/s^2), used with the ``gravity`` effect. The wall that gravity
            pushes the particles against is held fixed on each axis where g is non-zero.
        skin: Verlet skin (m); None = ``skin_factor`` * mean diameter.
        skin_factor: skin as a fraction of the mean diameter (-).
        wall_friction: friction coefficient of sphere-wall contacts (-); 0 (default) makes the walls
            frictionless, so at equilibrium the wall stress equals the Love-Weber stress of the packing.
        threads: Numba threads (None = Numba's default).
        parallel_min_particles: packings with fewer particles use the serial kernel (thread start-up per step
            costs more than it gains below a few thousand particles).
        minimiser: ``"none"`` (plain damped time stepping), ``"fire"``: FIRE (``dem.fire``, Bitzek et al.
            2006) on top of it from the first step, with a time step that adapts between 0.02 and
            ``fire_dt_max_factor`` times the one above, or ``"fire-settle"``: plain damped stepping until the
            packing carries the load (the stress error first below ``settle_stress_error`` at a check),
            FIRE for the final settling from there. Same static criteria; see docs/dem.md for the replicate
            statistics and times.
        fire_dt_max_factor: FIRE's longest time step as a multiple of the Rayleigh-based one (-), >= 1.
        settle_stress_error: the settling phase starts at the first check with every servo stress within this
            relative error of its target (-), in (0, 1): there ``"fire-settle"`` switches to FIRE and
            ``settle_local_damping`` takes effect.
        settle_local_damping: Cundall local damping of the particles in the settling phase (-), in [0, 1);
            None = ``local_damping`` throughout (damping by phase).
        max_time_step_factor: the time step may grow up to this multiple of the Rayleigh-based one (-), >= 1
            (default 2 with ``contact_time_step_factor`` 0.4, which passed the replicate test of issue 12 at 100 kPa
            and 1 MPa, see docs/dem.md; 1 = the fixed step of before, with the settling cap
            ``settle_max_time_step_factor`` = None as well. 3 with 0.6 passes it too on walls but lets a
            servo-controlled periodic cell collapse along one axis, with or without the servo walls' and cell's own
            limit in the step control: docs/dem.md). Above 1 the step is set at every check to
            min(max_time_step_factor dt_R, contact limit), dt_R the Rayleigh-based step, the contact limit being
            ``contact_time_step_factor`` min_p sqrt(m_p / sum_c k_c) over the particles with contacts
            (k_c = 1.5 F_n / delta, the tangent stiffness of a Hertz contact, an upper bound for a linear
            one; wall contacts included) and ``contact_time_step_factor`` sqrt(m_w / K_w) over the servo walls and
            servo cell axes, and never below dt_R. Same static criteria. Not used
            with a fixed ``time_step`` nor with a FIRE minimiser (``minimiser`` other than ``"none"``: FIRE
            sets the step itself).
        contact_time_step_factor: the contact limit above, as a fraction of min_p sqrt(m_p / sum_c k_c) (-),
            in (0, 1]. The servo walls and servo cell axes count as well: C sqrt(m_w / K_w) with K_w the
            stiffness of that degree of freedom (``dem._timestep.servo_limit_ratio``).
        continuation_stress_ratio: stress-following stiffness continuation (-), > 0, or None (off): compress and
            settle with every Young's modulus times f = max(``continuation_min_factor``, min(1, sigma /
            (continuation_stress_ratio E_min))), sigma the largest target stress and E_min the smallest modulus,
            i.e. at the strain level sigma / E_soft of a packing at continuation_stress_ratio x E, then restore
            the moduli as ``compress(..., soft_modulus_factor=f)`` does; off where f = 1 (high stresses) and
            when the packing starts with touching spheres (a ladder's rung from the static state of the one
            before: there is no loose packing to consolidate, and softening it un-jams it: docs/dem.md). A FIRE
            ``minimiser`` ignores it (as it ignores ``max_time_step_factor``). An explicit ``soft_modulus_factor``
            argument of ``compress`` overrides it. Off by default (None).
        continuation_min_factor: the smallest f of ``continuation_stress_ratio`` (-), in (0, 1).
        settle_max_time_step_factor: ``max_time_step_factor`` in the settling phase (from the first check with
            every servo stress within ``settle_stress_error``), >= 1, or None (the same throughout). Default 3 with
            ``settle_contact_time_step_factor`` 0.6 (the settling cap, issue 12 round 7: cap 3 for the settling
            only, cap 2 for the densification; it passed the 10-seed replicate test at 10 kPa, 100 kPa, 1 MPa and
            10 MPa, docs/dem.md). It applies with ``max_time_step_factor`` = 1 too: the fixed step of before issue
            12 is ``max_time_step_factor = 1, settle_max_time_step_factor = None,
            settle_contact_time_step_factor = None`` (``FIXED_STEP``, with ``ramp_max_time_step_factor`` and
            ``spin_time_step_limit`` None too, and since round 11 ``mass_scaling_radius_factor``, whose scaled
            masses double dt_R);
            None for both = the protocol of round 6 (cap 2 throughout, with ``ramp_max_time_step_factor`` None).
        settle_contact_time_step_factor: ``contact_time_step_factor`` in the settling phase, in (0, 1], or None
            (the same throughout). Default 0.6.
        ramp_max_time_step_factor: ``max_time_step_factor`` in the ramp (until the first check with every servo
            stress within ``RAMP_STRESS_ERROR`` = 0.5 of its target: the walls or cell close on the loose packing and
            the spheres collide at up to the wall speed cap), >= 1, or None (the same as the approach's). Default 1,
            the Rayleigh-based step (issue 12 round 8: cap 2 in both the ramp and the approach shifted phi at 10 kPa by
            +0.0022 against the fixed step on 20 seeds, a step-size effect of the dynamic densification; the fixed
            step in the ramp removes it, at 0.86-1.09x round 7's steps from 10 kPa to 10 MPa, docs/dem.md). None =
            round 7's protocol. Above 1 with ``max_time_step_factor`` 1 it turns the step control on by itself.
        spin_time_step_limit: the spheres' spin on their tangential springs in the adaptive step's contact limit:
            ``"stall-peak"`` (the default since issue 12 round 10: in each settling stage from the check at which it
            has stalled, i.e. ``spin_stall_checks`` checks in a row without progress, a check below (1 -
            ``spin_stall_progress``) x the lowest m = max(unbalanced force ratio / its tolerance, kinetic energy
            ratio / its tolerance) since the stage's highest m; then to the stage's end; each restore stage of the
            stiffness continuation judged on its own), ``"stall"`` (round 9's default: from ``spin_stall_checks``
            checks in a row without a new all-time lowest m of the settling, one tracker over all stages; it fired in
            the opening transient of ordinary settlings, where m starts low and rises while the packing rearranges:
            the 18k assembly 2,200 steps into its settling), ``"settle"`` (the whole settling phase), ``"always"``
            (every phase) or None (off: round 8's protocol and record). The contact limit then also takes
            ``contact_time_step_factor``
            (``settle_contact_time_step_factor`` in the settling) sqrt(min_p I_p / (r_p^2 sum_c k_t,c)) over the
            particles with touching contacts (``dem._timestep.rotation_limit_ratio``: the Mindlin k_t = 8 G*
            sqrt(R* delta), computed as 4 G*/E* x 1.5 F_n / delta, an upper bound for the linear law as the normal
            term is; wall contacts with ``wall_friction`` > 0 count; frictional packings only). With I = 0.4 m r^2
            and k_t / k_n ~ 0.86 this term is ~0.47 of the translational one, so the settling cap's step (set by the
            normal stiffnesses) was ~1.5x too long for the spin modes, where the sign-based local damping of the
            torques drove a spin limit cycle (a jittered FCC lattice never came to rest; docs/dem.md "round 9").
            "stall-peak", "stall" and "settle" passed the replicate test at 10 kPa (20 seeds), 100 kPa, 1 MPa and
            10 MPa; on round 9's FMA kernel (round 10, 1 thread) "stall-peak" takes 1.06 / 1.00 / 1.00 / 1.00x
            round 8's steps there, "stall" 1.22 / 1.03 / 1.02 / 1.00x (docs/dem.md "round 10"); the jittered
            lattice is static 3,300 steps in ("stall": 2,200). Only with the adaptive step (not with
            ``FIXED_STEP``, a fixed ``time_step`` or a FIRE minimiser).
        spin_stall_checks: the checks in a row without progress after which ``"stall-peak"`` / ``"stall"`` turn
            the spin limit on (an int >= 1; default 30 since round 10, i.e. 3000 steps at ``check_interval`` 100;
            round 9's ``"stall"`` had 20).
        spin_stall_progress: the relative progress a check must bring under ``"stall-peak"`` (-), in [0, 1):
            below (1 - this) x the lowest m since the stage's highest (default 0.05; with 0 the lattice's cycle,
            whose m decays by ~1e-4 per check, never stalls). ``"stall"`` does not read it (nor records it).
        mass_scaling_radius_factor: density scaling of the small spheres (-), > 0, or None (off, the real masses;
            round 10's protocol with ``contact_limit_stiffness`` None). Default 1 since issue 12 round 11:
            a sphere smaller than r_s = this x the mean radius gets the density rho (r_s / r)^2, so that its
            Rayleigh time and its contact limit in the adaptive step (both ~ r sqrt(rho)) are those of a sphere of
            radius r_s; the time step's bound dt_R (and so every cap) is then set by r_s instead of the smallest
            radius (with diameter_std 0.25, r_min ~ 0.5 x the mean: 1 doubles dt_R). The static state does not
            depend on the masses (force and moment balance), the way to it does. Ignored under gravity (the body
            force m g would move the static state) and by a FIRE ``minimiser`` (it sets its own step). The
            kinetic-energy criterion uses the scaled masses.
            With the elastic contact limit it passed the replicate test at 10 kPa (20 seeds), 100 kPa, 1 MPa and
            10 MPa (20 seeds) in 0.55 / 0.69 / 0.71 / 0.63x round 10's steps on 500 spheres, 0.42x on the
            18,112-sphere assembly (docs/dem.md "round 11").
        contact_limit_stiffness: the stiffness of a contact in the adaptive step's contact limits (particles, servo
            walls and cell, spin): ``"elastic"`` (the default since issue 12 round 11) 1.5 F_el / delta with F_el
            the contact law's elastic normal force at the overlap delta (for Hertz its tangent 2 E* sqrt(R* delta),
            an upper bound for the linear law), or None: 1.5 F_n / delta of the stored normal force, the dashpot
            c_n v_n included (rounds 1-10: c_n v_n / (k_n delta) grows as v delta^(-5/4) for Hertz; the stored force
            is 1.4x the elastic one at 2 m/s relative and 1.8x at 4 m/s for 2 mm spheres at delta = 4 um, and far
            more in an impact's first steps, so an impacting contact looked many times stiffer than its spring; on
            the 18,112-sphere assembly such impacts held the step near dt_R for much of the settling).
    """

    contact_model: str = "hertz"
    time_step_factor: float = 0.7
    time_step: float | None = None
    max_steps: int = 2_000_000
    unbalanced_force_tol: float = 5e-3
    kinetic_energy_tol: float = 1e-3
    stress_tol: float = 2e-3
    check_interval: int = 100
    local_damping: float = 0.3
    wall_damping: float = 0.3
    wall_mass_factor: float = 0.2
    servo_gain: float = 1.0
    max_wall_speed: float | None = None
    wall_speed_factor: float = 3e-3
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    skin: float | None = None
    skin_factor: float = 0.1
    wall_friction: float = 0.0
    threads: int | None = None
    parallel_min_particles: int = 4000
    minimiser: str = "none"
    fire_dt_max_factor: float = 3.0
    settle_stress_error: float = 0.05
    settle_local_damping: float | None = None
    max_time_step_factor: float = 2.0
    contact_time_step_factor: float = 0.4
    continuation_stress_ratio: float | None = None
    continuation_min_factor: float = 0.01
    settle_max_time_step_factor: float | None = 3.0
    settle_contact_time_step_factor: float | None = 0.6
    ramp_max_time_step_factor: float | None = 1.0
    spin_time_step_limit: str | None = "stall-peak"
    spin_stall_checks: int = 30
    spin_stall_progress: float = 0.05
    mass_scaling_radius_factor: float | None = 1.0
    contact_limit_stiffness: str | None = "elastic"

    def __post_init__(self) -> None:
        contact_law(self.contact_model)  # ValueError naming the keys of dem.contact.CONTACT_MODELS

        def pos(name, unit, upper=None, allow_none=False, inclusive_upper=True):
            v = getattr(self, name)
            if v is None and allow_none:
                return
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0
            if ok and upper is not None:
                ok = v <= upper if inclusive_upper else v < upper
            if not ok:
                rng = f"in (0, {upper}{']' if inclusive_upper else ')'}" if upper is not None else "> 0"
                raise ValueError(f"{name} must be a finite number {rng} {unit}, got {v!r}")

        pos("time_step_factor", "(-)", 1.0)
        pos("time_step", "s", allow_none=True)
        for name in ("unbalanced_force_tol", "kinetic_energy_tol", "stress_tol"):
            pos(name, "(-)")
        pos("wall_mass_factor", "(-)")
        pos("servo_gain", "(-)")
        pos("max_wall_speed", "m/s", allow_none=True)
        pos("wall_speed_factor", "(-)")
        pos("skin", "m", allow_none=True)
        pos("skin_factor", "(-)")
        for name in ("local_damping", "wall_damping", "settle_local_damping"):
            v = getattr(self, name)
            if v is None and name == "settle_local_damping":
                continue
            if not (isinstance(v, (int, float)) and 0.0 <= v < 1.0):
                raise ValueError(f"{name} must be in [0, 1), got {v!r}")
        if not (isinstance(self.wall_friction, (int, float)) and math.isfinite(self.wall_friction)
                and self.wall_friction >= 0):
            raise ValueError(f"wall_friction must be a finite number >= 0, got {self.wall_friction!r}")
        for name in ("max_steps", "check_interval", "parallel_min_particles"):
            v = getattr(self, name)
            if not (isinstance(v, int) and not isinstance(v, bool) and v >= 1):
                raise ValueError(f"{name} must be an integer >= 1, got {v!r}")
        if self.threads is not None and not (isinstance(self.threads, int) and self.threads >= 1):
            raise ValueError(f"threads must be an integer >= 1 or None, got {self.threads!r}")
        if self.minimiser not in MINIMISERS:
            raise ValueError(f"minimiser must be one of {', '.join(repr(m) for m in MINIMISERS)}, "
                             f"got {self.minimiser!r}")
        pos("settle_stress_error", "(-)", 1.0, inclusive_upper=False)
        if not (isinstance(self.fire_dt_max_factor, (int, float)) and math.isfinite(self.fire_dt_max_factor)
                and self.fire_dt_max_factor >= 1.0):
            raise ValueError(f"fire_dt_max_factor must be a finite number >= 1, got {self.fire_dt_max_factor!r}")
        if not (isinstance(self.max_time_step_factor, (int, float)) and not isinstance(self.max_time_step_factor, bool)
                and math.isfinite(self.max_time_step_factor) and self.max_time_step_factor >= 1.0):
            raise ValueError(f"max_time_step_factor must be a finite number >= 1 (1 = fixed time step), got "
                             f"{self.max_time_step_factor!r}")
        pos("contact_time_step_factor", "(-)", 1.0)
        pos("continuation_stress_ratio", "(-)", allow_none=True)
        pos("continuation_min_factor", "(-)", 1.0, inclusive_upper=False)
        pos("mass_scaling_radius_factor", "(-)", allow_none=True)
        pos("settle_contact_time_step_factor", "(-)", 1.0, allow_none=True)
        for name in ("settle_max_time_step_factor", "ramp_max_time_step_factor"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                                      and v >= 1.0):
                raise ValueError(f"{name} must be a finite number >= 1, or None; got {v!r}")
        if not (isinstance(self.spin_stall_checks, int) and not isinstance(self.spin_stall_checks, bool)
                and self.spin_stall_checks >= 1):
            raise ValueError(f"spin_stall_checks must be an integer >= 1 (checks), got {self.spin_stall_checks!r}")
        v = self.spin_stall_progress
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and 0.0 <= v < 1.0):
            raise ValueError(f"spin_stall_progress must be a number in [0, 1) (-), got {v!r}")
        if self.contact_limit_stiffness not in CONTACT_LIMIT_STIFFNESSES:
            raise ValueError(f"contact_limit_stiffness must be one of "
                             f"{', '.join(repr(m) for m in CONTACT_LIMIT_STIFFNESSES)}, got "
                             f"{self.contact_limit_stiffness!r}")
        if self.spin_time_step_limit not in SPIN_TIME_STEP_LIMITS:
            raise ValueError(f"spin_time_step_limit must be one of {', '.join(repr(m) for m in SPIN_TIME_STEP_LIMITS)},"
                             f" got {self.spin_time_step_limit!r}")
        g = tuple(self.gravity)
        if len(g) != 3 or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in g):
            raise ValueError(f"gravity must be three finite numbers (m/s^2), got {self.gravity!r}")
        object.__setattr__(self, "gravity", tuple(float(x) for x in g))

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> "CompressionSettings":
        """Build from a TOML/JSON table; unknown keys are an error with a did-you-mean hint."""
        return _from_mapping(cls, d)

    def replace(self, **changes: Any) -> "CompressionSettings":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def to_record(self) -> dict[str, Any]:
        """``to_dict`` without the opt-in fields that are off (``OPT_IN_SETTINGS``): what a store or cache key
        records. A field added later whose off value reproduces the behaviour from before it existed must not
        change the key of results made before it (nor stop their store from resuming)."""
        d = self.to_dict()
        for key, dependents in OPT_IN_SETTINGS.items():
            if d[key] is None:
                for k in (key, *dependents):
                    d.pop(k)
        if d.get("spin_time_step_limit") != "stall-peak":  # only round 10's rule reads it (round 9's record without)
            d.pop("spin_stall_progress", None)
        return d


#: the ``CompressionSettings`` changes that give the fixed Rayleigh-based step of before issue 12 (no adaptive step,
#: the settling cap off)
FIXED_STEP: dict[str, Any] = {"max_time_step_factor": 1.0, "settle_max_time_step_factor": None,
                              "settle_contact_time_step_factor": None, "ramp_max_time_step_factor": None,
                              "spin_time_step_limit": None, "mass_scaling_radius_factor": None,
                              "contact_limit_stiffness": None}
#: the ``CompressionSettings`` changes that give round 10's protocol and record (issue 12): real masses, the stored
#: normal force's stiffness in the contact limits
ROUND10: dict[str, Any] = {"mass_scaling_radius_factor": None, "contact_limit_stiffness": None}

#: fields of ``CompressionSettings`` that are off at None (round 6, issue 12), with the fields only they read;
#: left out of ``to_record`` while off, so a store or key made before the field existed matches the field set off.
#: The settling cap (settle_*) is on by default since round 7: the default record has it, so a store or cache key
#: of round 6's defaults is refused / moves, and the same settings with both set to None match it again
OPT_IN_SETTINGS: dict[str, tuple[str, ...]] = {
    "continuation_stress_ratio": ("continuation_min_factor",),
    "settle_max_time_step_factor": (),
    "settle_contact_time_step_factor": (),
    "ramp_max_time_step_factor": (),  # on (1) by default since round 8: None = round 7's protocol and record
    # round 9: None = no spin limit (round 8's protocol and record)
    "spin_time_step_limit": ("spin_stall_checks", "spin_stall_progress"),
    "mass_scaling_radius_factor": (),  # round 11: None = the real masses (round 10's protocol and record)
    "contact_limit_stiffness": (),  # round 11: None = the dashpot in the stiffness (round 10's protocol and record)
}


@dataclass(frozen=True)
class CompressionResult:
    """A static packing and its contact state.

    Attributes:
        packing: final positions; box_lo/box_hi are the wall positions on non-periodic axes (m).
        contacts: contact network of the touching pairs (overlap > 0) with their normal forces.
        stress_tensor ((3, 3) ndarray): Love-Weber stress with the full contact forces (Pa), compressive +.
        solid_fraction, porosity: of the box (-).
        coordination_number: mechanical coordination number, rattlers excluded (-).
        n_rattlers: particles excluded as rattlers.
        fabric_tensor ((3, 3) ndarray): <n (x) n> (-).
        unbalanced_force_ratio: mean |net force| / mean |contact force| at the end (-).
        kinetic_energy: translational + rotational kinetic energy at the end (J).
        kinetic_energy_ratio: kinetic energy of the particles with >= 2 force-carrying contacts
            / sum_c f_n delta (-); rattlers (0 or 1 contact) are left out, their motion (often a spin
            that no torque stops) cannot load the skeleton.
        converged: all tolerances met.
        n_steps: time steps taken. time_step: dt (s), the last one (it adapts with max_time_step_factor > 1).
        target_stress ((3,) ndarray): target stress per axis (Pa); NaN on periodic axes of fixed length.
        wall_stress ((3,) ndarray): mean stress of the two walls of each axis (Pa); NaN without walls.
        contact_forces ((M, 3) ndarray): full force that i exerts on j for each contact (N).
        wall_contact_forces ((W, 3) ndarray): full force each sphere exerts on its wall (N).
        contact_model, effects: what was simulated.
        timings: wall-clock seconds per stage (setup, time_integration, neighbour_lists, averages, total;
            checks: the part of time_integration spent in the convergence checks and the step control) and
            n_checks.
        frozen: True when no mechanics ran (imported packing with known forces).
        n_neighbour_builds: Verlet list builds.
        phases: where the steps went (``dem.compress`` only; empty otherwise): for each of "ramp" (until the
            first check with every servo stress within ``RAMP_STRESS_ERROR`` = 0.5 of its target), "approach"
            (the servo approach, until the first check within ``settle_stress_error``) and "settling" (from there
            until static) a dict {"steps", "time" (simulated s)}; "last_failed": per static criterion
            (``stress_tol``, ``unbalanced_force_tol``, ``kinetic_energy_tol``) the step of the last check at
            which it did not hold (0: never failed at a check).
        control: how each axis is loaded: "walls" (servo walls), "fixed walls" (target 0), "cell" (periodic,
            length servo-controlled to the target with affine remapping), "fixed cell" (periodic, target 0);
            empty when no mechanics ran (frozen).
    """

    packing: Packing
    contacts: ContactNetwork
    stress_tensor: np.ndarray
    solid_fraction: float
    porosity: float
    coordination_number: float
    n_rattlers: int
    fabric_tensor: np.ndarray
    unbalanced_force_ratio: float
    kinetic_energy: float
    kinetic_energy_ratio: float = 0.0
    converged: bool = True
    n_steps: int = 0
    time_step: float = 0.0
    target_stress: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    wall_stress: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    contact_forces: np.ndarray | None = None
    wall_contact_forces: np.ndarray | None = None
    contact_model: str = "hertz"
    effects: frozenset = frozenset()
    timings: dict = field(default_factory=dict)
    frozen: bool = False
    n_neighbour_builds: int = 0
    control: tuple = ()
    phases: dict = field(default_factory=dict)

    @property
    def mean_stress(self) -> float:
        """tr(sigma)/3 (Pa)."""
        return averages.mean_stress(self.stress_tensor)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary (SI units)."""
        def num(x):
            x = float(x)
            return x if math.isfinite(x) else None

        return {
            "n_particles": self.packing.n,
            "n_contacts": self.contacts.n_contacts,
            "n_wall_contacts": self.contacts.n_wall_contacts,
            "solid_fraction": float(self.solid_fraction),
            "porosity": float(self.porosity),
            "coordination_number": float(self.coordination_number),
            "n_rattlers": int(self.n_rattlers),
            "stress_tensor": [[float(v) for v in row] for row in self.stress_tensor],
            "mean_stress": float(self.mean_stress),
            "target_stress": [num(v) for v in self.target_stress],
            "wall_stress": [num(v) for v in self.wall_stress],
            "fabric_tensor": [[float(v) for v in row] for row in self.fabric_tensor],
            "unbalanced_force_ratio": num(self.unbalanced_force_ratio),
            "kinetic_energy": float(self.kinetic_energy),
            "kinetic_energy_ratio": float(self.kinetic_energy_ratio),
            "converged": bool(self.converged),
            "frozen": bool(self.frozen),
            "n_steps": int(self.n_steps),
            "time_step": float(self.time_step),
            "n_neighbour_builds": int(self.n_neighbour_builds),
            "contact_model": self.contact_model,
            "effects": sorted(self.effects),
            "box_lo": [float(v) for v in self.packing.box_lo],
            "box_hi": [float(v) for v in self.packing.box_hi],
            "periodic": [bool(v) for v in self.packing.periodic],
            "control": list(self.control),
            "timings": {k: float(v) for k, v in self.timings.items()},
        }


# ----------------------------------------------------------------------------- time step

def rayleigh_wave_speed(material: Material) -> float:
    """Rayleigh wave speed lambda_R = (0.1631 nu + 0.8766) sqrt(G / rho) (m/s)."""
    return (0.1631 * material.poisson_ratio + 0.8766) * math.sqrt(material.shear_modulus / material.density)


def critical_time_step(radii: np.ndarray, materials: Sequence[Material], material_ids=None) -> float:
    """The bound r_min / lambda_R (s) (b = 1), minimised over the materials in use."""
    radii = np.asarray(radii, float)
    mids = np.zeros(len(radii), np.int64) if material_ids is None else np.asarray(material_ids)
    best = math.inf
    for m in np.unique(mids):
        best = min(best, float(radii[mids == m].min()) / rayleigh_wave_speed(materials[int(m)]))
    return best


def mass_scaling(radii: np.ndarray, settings: "CompressionSettings", gravity: bool) -> np.ndarray:
    """Per sphere, the radius r_dt (m) whose Rayleigh time the density scaling of
    ``settings.mass_scaling_radius_factor`` gives it: with r_s = that factor x the mean radius, a sphere with
    r < r_s gets the density rho (r_s / r)^2, i.e. the mass m (r_dt / r)^2 with r_dt = r_s, so that its Rayleigh
    time r sqrt(rho' / G) and its contact limit sqrt(m' / sum k) (~ r for Hertz contacts) are those of a sphere of
    radius r_s; r_dt = r for the others, and for every sphere with the setting off, under gravity (a body force
    m g would move the static state; without it the static state does not depend on the masses) or with a FIRE
    minimiser (which sets its own step, as it ignores the adaptive one)."""
    r = np.asarray(radii, float)
    f = settings.mass_scaling_radius_factor
    if f is None or gravity or settings.minimiser != "none" or r.size == 0:
        return r.copy()
    return np.maximum(r, f * float(r.mean()))


def auto_time_step(radii, materials, material_ids=None, factor: float = 0.5) -> float:
    """dt = b r_min / lambda_R (s)."""
    return factor * critical_time_step(radii, materials, material_ids)


# ----------------------------------------------------------------------------- helpers

def _check_materials(packing: Packing, materials) -> tuple[Material, ...]:
    if isinstance(materials, Material):
        materials = (materials,)
    materials = tuple(materials)
    if not materials or not all(isinstance(m, Material) for m in materials):
        raise ValueError("materials must be a non-empty tuple of dem.Material")
    top = int(packing.material_ids.max())
    if top >= len(materials):
        raise ValueError(f"packing uses material id {top} but only {len(materials)} material(s) were given")
    return materials


def _stress_vector(stress) -> np.ndarray:
    s = np.atleast_1d(np.asarray(stress, dtype=float))
    if s.shape == (1,):
        s = np.repeat(s, 3)
    if s.shape != (3,):
        raise ValueError(f"stress must be a number or three numbers (sx, sy, sz) in Pa, got {stress!r}")
    if not np.all(np.isfinite(s)) or np.any(s < 0) or not np.any(s > 0):
        raise ValueError(f"target stress must be finite and > 0 Pa (compressive positive; 0 on an axis holds its "
                         f"walls fixed), got {s.tolist()}")
    return s


def _mechanics_flags(effects) -> tuple[frozenset, bool, bool, bool]:
    eff = validate_effects(effects)
    mech = eff & MECHANICS_EFFECTS
    return mech, "friction" in mech, "gravity" in mech, "rolling-resistance" in mech


def _network_from_pairs(n, order, pos, rad, length, periodic, pi, pj, pfn, pov, pf, wp, ww, wfn, wov, wf,
                        wall_pos):
    """Contacts with overlap > 0 in the original particle numbering; also the full force vectors."""
    act = pov > 0
    i = order[pi[act]]
    j = order[pj[act]]
    br = pos[pj[act]] - pos[pi[act]]
    per = np.asarray(periodic, bool)
    br = np.where(per, br - length * np.floor(br / length + 0.5), br)
    fvec = -pf[act]                      # force that i exerts on j
    swap = i > j
    i2 = np.where(swap, j, i)
    j2 = np.where(swap, i, j)
    br[swap] *= -1.0
    fvec[swap] *= -1.0
    o = np.lexsort((j2, i2))
    wact = wov > 0
    p = wp[wact]
    w = ww[wact]
    axis = w // 2
    sg = np.where(w % 2 == 0, -1.0, 1.0)
    h = rad[p] - wov[wact]
    wbr = np.zeros((p.shape[0], 3))
    wbr[np.arange(p.shape[0]), axis] = sg * h
    wfv = -wf[wact]
    wo = np.lexsort((w, order[p]))
    net = ContactNetwork(i2[o], j2[o], br[o], pfn[act][o], pov[act][o], order[p][wo], w[wo], wbr[wo],
                         wfn[wact][wo], wov[wact][wo])
    return net, fvec[o], wfv[wo]


# ----------------------------------------------------------------------------- engine

def _cell_keys(pos, lo, cell_size: float) -> np.ndarray:
    """Linear index (x-major: lexicographic in the cell's (x, y, z)) of each position's cell of edge
    ``cell_size`` (m), the grid anchored at ``lo`` (m)."""
    cells = np.floor((pos - lo) / cell_size).astype(np.int64)
    cells -= cells.min(0)
    nc = cells.max(0) + 1
    return (cells[:, 0] * nc[1] + cells[:, 1]) * nc[2] + cells[:, 2]


class _Engine:
    """Arrays and kernels of one compression (private; ``compress`` is the API).

    Particles are held sorted by cell for memory locality (``order[q]`` is the packing index of engine
    particle q). A list rebuild re-sorts them when more than a fraction ``resort_disorder`` of them are out
    of cell order (every per-particle array, the spring history and ``order`` permuted together; the arrays
    keep their identity, so references to ``pos``, ``vel``, ... stay valid); everything handed back goes
    through ``order``. The default 0.01 re-sorts once 1 % are out of order (a re-sort costs less than the
    list build it precedes; ``math.inf`` keeps the first order). A new order changes the summation order of
    the contact forces, i.e. the round-off, not the physics.
    """

    resort_disorder = 0.01  # re-sort at a rebuild once > 1 % of the particles are out of cell order

    def __init__(self, packing: Packing, materials, target, mech_effects, settings: CompressionSettings,
                 speed_materials=None):
        from .kernels import make_advance

        self.s = settings
        self.packing = packing
        n = packing.n
        self.periodic = np.ascontiguousarray(packing.periodic, dtype=np.bool_)
        rad0 = packing.radii
        # spatial sort for memory locality
        dmax = 2.0 * float(rad0.max())
        self.skin = settings.skin if settings.skin is not None else settings.skin_factor * 2.0 * float(rad0.mean())
        check_periodic_box(packing.lengths, self.periodic, dmax, self.skin)
        key = _cell_keys(packing.positions, packing.box_lo, dmax + self.skin)
        self.order = np.argsort(key, kind="stable").astype(np.int64)
        self.n_resorts = 0
        o = self.order
        self.pos = np.ascontiguousarray(packing.positions[o])
        self.rad = np.ascontiguousarray(rad0[o])
        self.mat = np.ascontiguousarray(packing.material_ids[o])
        rho = np.array([m.density for m in materials])[self.mat]
        self.mass = 4.0 / 3.0 * math.pi * self.rad ** 3 * rho
        real_mass = float(np.sum(self.mass))
        # density scaling of the small spheres (mass_scaling_radius_factor): each sphere gets the Rayleigh time of
        # radius r_dt (the time step's bound below) and the mass m (r_dt / r)^2
        self.rad_dt = mass_scaling(self.rad, settings, "gravity" in mech_effects)
        self.mass *= (self.rad_dt / self.rad) ** 2
        self.inv_inertia = 1.0 / (0.4 * self.mass * self.rad ** 2)
        self.vel = np.zeros((n, 3))
        self.omg = np.zeros((n, 3))
        self.frc = np.zeros((n, 3))
        self.trq = np.zeros((n, 3))
        self._contact_tables(materials)
        self.lo = packing.box_lo.copy()
        self.length = packing.lengths.copy()
        self.wall_pos = np.zeros(6)
        self.wall_vel = np.zeros(6)
        self.wall_mode = np.zeros(6, np.int64)     # 0 none, 1 servo, 2 fixed
        self.wall_force = np.zeros(6)
        self.target = np.asarray(target, float).copy()
        g = np.asarray(settings.gravity, float) if "gravity" in mech_effects else np.zeros(3)
        self.grav = g
        lam = min(rayleigh_wave_speed(m) for m in (speed_materials or materials))
        self.vmax = settings.max_wall_speed if settings.max_wall_speed is not None else \
            settings.wall_speed_factor * lam
        dmean = 2.0 * float(self.rad.mean())
        phi = packing.solid_fraction
        rho_mean = real_mass / packing.solid_volume  # (the walls' and cell's masses: real densities)
        self.wall_mass = np.zeros(6)
        for a in range(3):
            if self.periodic[a]:
                continue
            area = float(np.prod(np.delete(packing.lengths, a)))
            for side in (0, 1):
                w = 2 * a + side
                self.wall_pos[w] = packing.box_hi[a] if side else packing.box_lo[a]
                self.wall_mode[w] = 1
                self.wall_mass[w] = settings.wall_mass_factor * rho_mean * max(phi, 0.3) * area * dmean
            if self.target[a] == 0.0:  # zero target stress: walls of this axis stay where they are
                self.wall_mode[2 * a] = self.wall_mode[2 * a + 1] = 2
            if g[a] != 0.0:  # the wall gravity pushes towards is fixed
                self.wall_mode[2 * a + (0 if g[a] < 0 else 1)] = 2
        # servo-controlled periodic cell: a periodic axis with a target stress > 0 (0 keeps its length)
        self.cell_mode = np.where(self.periodic & (self.target > 0.0), 1, 0).astype(np.int64)
        self.cell_vel = np.zeros(3)
        self.cell_stress = np.zeros(3)
        self.cell_mass = np.array([settings.wall_mass_factor * rho_mean * max(phi, 0.3)
                                   * float(np.prod(np.delete(packing.lengths, a))) * dmean for a in range(3)])
        self.cell_vmax = 2.0 * self.vmax  # the two walls of an axis close at 2 vmax
        self.dmax = dmax
        # Verlet bound: two particles within reach (|l| < d_max + skin) approach by at most their own
        # displacements plus the cell strain times |l|; with a servo cell the skin is split 3/8 + 3/8 + 1/4
        cell = bool(self.cell_mode.any())
        self.half_skin2 = float(((0.375 if cell else 0.5) * self.skin) ** 2)
        self.cell_strain_max = 0.25 * self.skin / (dmax + self.skin)
        self.ref_length = self.length.copy()
        # time step
        self.materials = tuple(materials)
        bound = critical_time_step(self.rad_dt, materials, self.mat)
        if settings.time_step is not None:
            if settings.time_step > bound:
                raise ValueError(f"time_step {settings.time_step:g} s is above the stability bound r_min/lambda_R = "
                                 f"{bound:g} s (b = 1); use a smaller time_step or leave it unset for the automatic "
                                 f"{settings.time_step_factor * bound:g} s")
            self.dt = float(settings.time_step)
        else:
            self.dt = settings.time_step_factor * bound
        self.damp = float(settings.local_damping)  # Cundall local damping now (a phase may change it)
        self.friction = "friction" in mech_effects
        self.rolling = "rolling-resistance" in mech_effects
        import numba

        parallel = n >= settings.parallel_min_particles and numba.get_num_threads() > 1
        self.parallel = parallel
        self.advance = make_advance(settings.contact_model, self.friction, "gravity" in mech_effects, self.rolling,
                                    parallel)
        self.ptr = np.zeros(n + 1, np.int64)
        self.pj = np.zeros(0, np.int64)
        self.shear = np.zeros((0, 3))
        self.wkey = np.zeros(0, np.int64)
        self.wshear = np.zeros((0, 3))
        self.n_rebuilds = 0
        self.rebuild()

    def _contact_tables(self, materials) -> None:
        self.ptab, wtab = pair_tables(materials)
        wtab = wtab.copy()
        wtab[:, 3] = self.s.wall_friction
        self.wtab = np.ascontiguousarray(wtab)
        # k_t / k_n of the Hertz-Mindlin springs (8 G* over the tangent 2 E*) per material pair and for the walls
        # (0 where frictionless), for the spin limit of the adaptive step (dem._timestep.rotation_limit_ratio)
        self.kt_tab = np.ascontiguousarray(4.0 * self.ptab[..., 1] / self.ptab[..., 0] * (self.ptab[..., 3] > 0))
        self.wall_kt = np.ascontiguousarray(4.0 * wtab[:, 1] / wtab[:, 0] * (wtab[:, 3] > 0))

    def set_materials(self, materials) -> None:
        """Swap the contact constants for those of ``materials`` (the same densities: the masses stay) and reset
        the time step to their Rayleigh-based one (stiffness continuation); positions, velocities, spring
        history and walls are kept."""
        old = self.ptab[..., 0].copy()
        self._contact_tables(materials)
        self.materials = tuple(materials)
        self._unload_affinely(old)
        for a in (self.vel, self.omg, self.wall_vel, self.cell_vel):  # the stage before is static: its motion is
            a[...] = 0.0                                               # noise that the stiffer contacts would keep
        if self.s.time_step is None:
            self.dt = self.s.time_step_factor * critical_time_step(self.rad_dt, materials, self.mat)

    def _unload_affinely(self, old_e: np.ndarray) -> None:
        """Before stiffer contacts take over: stretch the packing, walls and cell affinely about their centre by the
        strain eps that takes out, summed over the touching contacts, the overlap each loses at the same Hertz
        force, delta (1 - (E*_old / E*_new)^(2/3)) (sum over contacts of that / sum of the branch lengths); a
        sudden jump of the forces by E*_new / E*_old would shake the packing. Then rebuilds the lists."""
        act = self.pov > 0
        if not act.any():
            return
        i, j = self.pi[act], self.pj[act]
        ratio = (old_e[self.mat[i], self.mat[j]] / self.ptab[self.mat[i], self.mat[j], 0]) ** (2.0 / 3.0)
        eps = float(np.sum(self.pov[act] * (1.0 - ratio)) / np.sum(self.rad[i] + self.rad[j]))
        if not eps > 0:
            return
        for a in range(3):  # the servo-controlled axes only (fixed walls and fixed periodic lengths stay)
            if (self.cell_mode[a] == 0) if self.periodic[a] else not (self.wall_mode[2 * a] == self.wall_mode[2 * a + 1]
                                                                        == 1):
                continue
            if self.periodic[a]:
                c = self.lo[a] + 0.5 * self.length[a]
                self.length[a] *= 1.0 + eps
                self.lo[a] = c - 0.5 * self.length[a]
            else:
                c = 0.5 * (self.wall_pos[2 * a] + self.wall_pos[2 * a + 1])
                self.wall_pos[2 * a:2 * a + 2] = c + (self.wall_pos[2 * a:2 * a + 2] - c) * (1.0 + eps)
            self.pos[:, a] = c + (self.pos[:, a] - c) * (1.0 + eps)
        self.rebuild()

    def rebuild(self) -> None:
        from .kernels import incidence, transfer_history

        n = self.pos.shape[0]
        for a in range(3):
            if self.periodic[a]:
                self.pos[:, a] = self.lo[a] + np.mod(self.pos[:, a] - self.lo[a], self.length[a])
            else:
                self.lo[a] = self.wall_pos[2 * a]
                self.length[a] = self.wall_pos[2 * a + 1] - self.wall_pos[2 * a]
                if self.length[a] <= 0:
                    raise ValueError("walls crossed: the packing collapsed (time step too large?)")
        if self.cell_mode.any():
            try:
                check_periodic_box(self.length, self.periodic, self.dmax, self.skin)
            except ValueError as e:
                raise ValueError(f"the servo-controlled periodic cell shrank too far: {e}") from None
        self._resort()
        ptr, pj = build_pairs(self.pos, self.rad, self.lo, self.length, self.periodic, self.skin)
        m = pj.shape[0]
        shear = np.zeros((m, 3))
        if self.friction and self.shear.shape[0]:
            transfer_history(self.ptr, self.pj, self.shear, ptr, pj, shear)
        self.ptr, self.pj, self.shear = ptr, pj, shear
        self.pi = np.repeat(np.arange(n, dtype=np.int64), np.diff(ptr))  # (results; the kernel walks the rows)
        self.inc_ptr, self.inc_idx = incidence(n, self.pi, pj)  # both sides: the gather sums in the serial order
        self.pf = np.zeros((m, 3))
        self.pc = np.zeros((m, 3)) if self.friction else np.zeros((1, 3))
        self.pr = np.zeros((m, 3)) if self.rolling else np.zeros((1, 3))
        self.pfn = np.zeros(m)
        self.pov = np.full(m, -1.0)
        # wall candidates, in (particle, wall) order: row wptr[p]:wptr[p+1] are the walls near particle p
        wp, ww = [], []
        for w in range(6):
            if self.wall_mode[w] == 0:
                continue
            a = w // 2
            h = self.pos[:, a] - self.wall_pos[w] if w % 2 == 0 else self.wall_pos[w] - self.pos[:, a]
            idx = np.flatnonzero(h < self.rad + self.skin)
            wp.append(idx)
            ww.append(np.full(idx.shape[0], w, np.int64))
        wp = np.concatenate(wp).astype(np.int64) if wp else np.zeros(0, np.int64)
        ww = np.concatenate(ww).astype(np.int64) if ww else np.zeros(0, np.int64)
        key = wp * 6 + ww
        srt = np.argsort(key, kind="stable")
        wp, ww, key = wp[srt], ww[srt], key[srt]
        wshear = np.zeros((key.shape[0], 3))
        if self.friction and self.wkey.shape[0] and key.shape[0]:
            loc = np.searchsorted(self.wkey, key)  # the old keys are sorted too
            loc = np.minimum(loc, self.wkey.shape[0] - 1)
            hit = self.wkey[loc] == key
            wshear[hit] = self.wshear[loc[hit]]
        self.wp, self.ww, self.wkey, self.wshear = wp, ww, key, wshear
        self.wptr = np.zeros(n + 1, np.int64)
        np.cumsum(np.bincount(wp, minlength=n), out=self.wptr[1:])
        self.wf = np.zeros((key.shape[0], 3))
        self.wfn = np.zeros(key.shape[0])
        self.wov = np.full(key.shape[0], -1.0)
        self.ref_pos = self.pos.copy()
        self.ref_wall = self.wall_pos.copy()
        self.ref_length = self.length.copy()
        self.n_rebuilds += 1

    def _resort(self) -> None:
        """Re-sort the particles by cell if more than ``resort_disorder`` of them are out of order."""
        n = self.pos.shape[0]
        if n < 2 or not math.isfinite(self.resort_disorder):
            return
        key = _cell_keys(self.pos, self.lo, self.dmax + self.skin)
        if np.count_nonzero(key[1:] < key[:-1]) <= self.resort_disorder * n:
            return
        perm = np.argsort(key, kind="stable")
        inv = np.empty(n, np.int64)
        inv[perm] = np.arange(n)
        for name in ("pos", "vel", "omg", "frc", "trq", "rad", "rad_dt", "mat", "mass", "inv_inertia"):
            arr = getattr(self, name)
            arr[...] = arr[perm]
        self.order = self.order[perm]
        # spring history into the new numbering: pair (i, j) -> (inv i, inv j), canonical a < b (the spring
        # seen from the other side is -u); only pairs with a spring are carried
        if self.friction and self.shear.shape[0]:
            keep = np.flatnonzero(np.any(self.shear != 0.0, axis=1))
            qi, qj = inv[self.pi[keep]], inv[self.pj[keep]]
            a, b = np.minimum(qi, qj), np.maximum(qi, qj)
            sh = self.shear[keep] * np.where(qi < qj, 1.0, -1.0)[:, None]
            srt = np.lexsort((b, a))
            self.ptr = np.zeros(n + 1, np.int64)
            np.cumsum(np.bincount(a, minlength=n), out=self.ptr[1:])
            self.pj, self.shear = b[srt], np.ascontiguousarray(sh[srt])
        if self.wkey.shape[0]:
            key_w = inv[self.wkey // 6] * 6 + self.wkey % 6
            srt = np.argsort(key_w, kind="stable")
            self.wkey, self.wshear = key_w[srt], np.ascontiguousarray(self.wshear[srt])
        self.n_resorts += 1

    def run(self, n_steps: int) -> tuple[int, bool]:
        s = self.s
        done, moved = self.advance(n_steps, self.dt, self.pos, self.vel, self.omg, self.frc, self.trq, self.rad,
                                self.mass, self.inv_inertia, self.mat, self.ptab, self.wtab,
                                self.ptr, self.pj, self.shear, self.pf, self.pc, self.pr, self.pfn, self.pov,
                                self.inc_ptr, self.inc_idx, self.wptr, self.ww, self.wshear, self.wf, self.wfn,
                                self.wov, self.wall_pos, self.wall_vel, self.wall_mass, self.wall_mode,
                                self.target, self.wall_force, self.lo, self.length, self.periodic, self.grav,
                                float(s.servo_gain), self.damp, float(s.wall_damping),
                                float(self.vmax), self.ref_pos, self.ref_wall, self.half_skin2,
                                self.cell_mode, self.cell_vel, self.cell_mass, self.cell_stress, float(self.cell_vmax),
                                self.ref_length, float(self.cell_strain_max))
        return int(done), bool(moved)

    def run_steps(self, n_steps: int) -> None:
        """Advance exactly ``n_steps`` steps, rebuilding the neighbour list whenever the kernel asks."""
        done = 0
        while done < n_steps:
            d, moved = self.run(n_steps - done)
            done += d
            if moved:
                self.rebuild()

    def elastic_normal_forces(self) -> tuple[np.ndarray, np.ndarray]:
        """(per pair candidate, per wall candidate) the elastic normal force of the contact law at the last step's
        overlap (N), 0 where not touching: the stored ``pfn``/``wfn`` without their dashpot part (a wall is a sphere
        of infinite radius: R* = r)."""
        law = contact_law(self.s.contact_model)
        f = np.zeros(self.pov.shape[0])
        act = np.flatnonzero(self.pov > 0.0)
        if act.size:
            i, j = self.pi[act], self.pj[act]
            ri, rj = self.rad[i], self.rad[j]
            f[act] = law.normal_force(self.pov[act], ri * rj / (ri + rj), self.ptab[self.mat[i], self.mat[j], 0])
        fw = np.zeros(self.wov.shape[0])
        act = np.flatnonzero(self.wov > 0.0)
        if act.size:
            p = self.wp[act]
            fw[act] = law.normal_force(self.wov[act], self.rad[p], self.wtab[self.mat[p], 0])
        return f, fw

    def wall_stress(self) -> np.ndarray:
        """Per-axis mean stress of the two walls (Pa); NaN on periodic axes."""
        out = np.full(3, np.nan)
        for a in range(3):
            if self.periodic[a]:
                continue
            area = float(np.prod(np.delete(self.length, a)))
            out[a] = 0.5 * (self.wall_force[2 * a] + self.wall_force[2 * a + 1]) / area
        return out

    def state(self) -> dict[str, float]:
        from .kernels import diagnostics

        sf, ke, kec, sc, nc, work = diagnostics(self.frc, self.vel, self.omg, self.mass, self.inv_inertia, self.pf,
                                                self.pfn, self.pov, self.wfn, self.wov, self.ptr, self.pj,
                                                self.wptr)
        n = self.pos.shape[0]
        ufr = (sf / n) / (sc / nc) if nc and sc > 0 else math.inf
        ker = kec / work if work > 0 else math.inf
        err = 0.0
        for w in range(6):
            if self.wall_mode[w] == 1 and self.target[w // 2] > 0:
                a = w // 2
                area = float(np.prod(np.delete(self.length, a)))
                err = max(err, abs(self.wall_force[w] / area - self.target[a]) / self.target[a])
        for a in np.flatnonzero(self.cell_mode == 1):
            err = max(err, abs(self.cell_stress[a] - self.target[a]) / self.target[a])
        return {"unbalanced_force_ratio": ufr, "kinetic_energy": ke, "kinetic_energy_ratio": ker,
                "stress_error": err, "n_contacts": int(nc)}


def _result(eng: _Engine, st, materials, mech, settings, converged, n_steps, timings) -> CompressionResult:
    t0 = time.perf_counter()
    n = eng.pos.shape[0]
    inv = np.empty(n, np.int64)
    inv[eng.order] = np.arange(n)
    pos = eng.pos[inv]
    lo = eng.lo.copy()
    hi = eng.lo + eng.length
    pk = Packing(pos, eng.packing.radii, lo, hi, eng.packing.periodic, eng.packing.material_ids)
    net, fvec, wfvec = _network_from_pairs(n, eng.order, eng.pos, eng.rad, eng.length, eng.periodic, eng.pi, eng.pj,
                                           eng.pfn, eng.pov, eng.pf, eng.wp, eng.ww, eng.wfn, eng.wov, eng.wf,
                                           eng.wall_pos)
    sigma = averages.love_weber_stress(pk, net, forces=fvec, wall_forces=wfvec)
    z, nr = averages.coordination_number(n, net)
    fab = averages.fabric_tensor(net)
    target = np.where(eng.periodic & (eng.cell_mode == 0), np.nan, eng.target)
    control = tuple(("cell" if eng.cell_mode[a] else "fixed cell") if eng.periodic[a] else
                    ("walls" if eng.target[a] > 0 else "fixed walls") for a in range(3))
    timings = dict(timings)
    timings["averages"] = time.perf_counter() - t0
    return CompressionResult(pk, net, sigma, pk.solid_fraction, pk.porosity, z, nr, fab,
                             float(st["unbalanced_force_ratio"]), float(st["kinetic_energy"]),
                             float(st["kinetic_energy_ratio"]), bool(converged), int(n_steps), float(eng.dt),
                             target, eng.wall_stress(), fvec, wfvec, settings.contact_model, mech, timings,
                             control=control)


def compress(packing: Packing, materials, stress, *, effects=frozenset({"friction"}),
             settings: CompressionSettings | None = None,
             progress: Callable[[int, dict], Any] | None = None,
             soft_modulus_factor: float | None = None) -> CompressionResult:
    """Compress ``packing`` with servo walls and/or a servo-controlled periodic cell to ``stress`` until static.

    On a non-periodic axis two servo walls apply the target stress. On a periodic axis the cell length
    L_a is servo-controlled like a wall pair, driven by the Love-Weber stress sigma_aa of the cell (branch
    vectors through the nearest image), and every position follows the affine map
    x_a -> lo_a + (x_a - lo_a) L_a'/L_a; particle velocities are stored relative to that affine flow and
    contacts see the affine part of the relative velocity. A target of 0 keeps the walls of that axis
    fixed, or the periodic length fixed. So ``stress=s`` on a fully periodic packing is a hydrostatic
    periodic cell, ``(0, 0, s)`` with x, y periodic and walls on z is oedometric loading (lateral lengths
    fixed), and a chain with periodic lateral axes under ``(s, 0, 0)`` keeps its lateral period.

    Args:
        packing: initial packing (loose or a lattice); walls start at its box faces on the
            non-periodic axes, periodic axes start at their period.
        materials: tuple of ``Material`` indexed by ``packing.material_ids`` (a single Material is accepted).
        stress: target stress (Pa), compressive positive: a number (isotropic) or (sx, sy, sz).
            0 on an axis keeps its walls fixed (non-periodic) or its length fixed (periodic).
        effects: effect names (``dem.effects``); the mechanics use ``friction``, ``gravity`` and
            ``rolling-resistance``, others are ignored here. Without ``friction`` the contacts are frictionless.
        settings: numerical settings (default ``CompressionSettings()``).
        progress: optional callback ``progress(step, info)`` every ``check_interval`` steps, ``info`` holding
            the convergence measures.
        soft_modulus_factor: stiffness continuation (-), in (0, 1), or None (off, the default): compress and
            settle with every material's Young's modulus times this factor (the Rayleigh-based step grows as its
            inverse square root) until static, then restore the moduli in stages of at most
            ``RESTORE_STAGE_FACTOR`` (10), each re-settled until static from the state of the one before
            (positions and spring history kept, the motion zeroed; before a stage the servo-controlled axes are
            stretched affinely by the mean overlap the stiffer contacts need less). The last stage has the real
            moduli and the static criteria of ``settings``; ``result.phases["stages"]`` has the steps of each.
            The wall speed cap uses the real moduli' Rayleigh speed. With ``minimiser = "none"`` only. An
            experiment of issue 12 round 5, not a setting (so neither the resolved compression settings of a
            sweep store nor a bed's cache key change): at 100 kPa 0.01 halves the steps with the statistics
            within the replicate spread, at 1 MPa it compacts the packing out of it (docs/dem.md).

    Returns:
        CompressionResult (``converged`` False if ``max_steps`` ran out; a warning is logged).

    Raises:
        ValueError: bad stress, materials, effects, settings, a time step above the bound, or a periodic
            cell that shrinks below twice the largest diameter plus skin.
    """
    t_start = time.perf_counter()
    settings = CompressionSettings() if settings is None else settings
    if not isinstance(settings, CompressionSettings):
        raise ValueError("settings must be a dem.CompressionSettings")
    if not isinstance(packing, Packing):
        raise ValueError("packing must be a dem.Packing")
    materials = _check_materials(packing, materials)
    target = _stress_vector(stress)
    mech, *_ = _mechanics_flags(effects)
    if (soft_modulus_factor is None and settings.continuation_stress_ratio is not None and settings.minimiser == "none"
            and not _touching(packing)):
        # (a rung that starts from a static state gets no continuation; a FIRE minimiser ignores it, as it ignores
        # the adaptive step)
        soft_modulus_factor = continuation_factor(materials, target, settings)
    if soft_modulus_factor is not None:
        f = soft_modulus_factor
        if not (isinstance(f, (int, float)) and not isinstance(f, bool) and math.isfinite(f) and 0 < f < 1):
            raise ValueError(f"soft_modulus_factor must be a finite number in (0, 1) (-), or None; got {f!r}")
        if settings.minimiser != "none":
            raise ValueError(f"soft_modulus_factor (stiffness continuation) works with minimiser = 'none' only, got "
                             f"minimiser = {settings.minimiser!r}; drop one of them")
    with _numba_threads(packing.n, settings):
        timings: dict[str, float] = {}
        t0 = time.perf_counter()
        stages = _modulus_stages(materials, soft_modulus_factor)
        eng = _Engine(packing, stages[0], target, mech, settings, speed_materials=materials)
        stepper, on_check = eng, None
        if settings.minimiser == "fire":
            from .fire import FireMinimiser

            stepper = FireMinimiser(eng, settings.fire_dt_max_factor)
        if settings.minimiser == "fire-settle" or settings.settle_local_damping is not None:
            on_check = _settling_phase(eng, stepper, settings)
        adaptive = (max(settings.max_time_step_factor, settings.settle_max_time_step_factor or 1.0,
                        settings.ramp_max_time_step_factor or 1.0) > 1.0
                    and settings.minimiser == "none" and settings.time_step is None)
        timings["setup"] = time.perf_counter() - t0
        log = _PhaseLog(settings)
        steps, stage_rows = 0, []
        for k, mats in enumerate(stages):
            if k:
                eng.set_materials(mats)
                log.new_stage(steps)  # the restore stages are part of the settling
            adapt = _TimeStepControl(eng, settings, log) if adaptive else None
            part: dict = {}
            done, converged, st = _integrate(eng, stepper, settings, settings.max_steps - steps, True,
                                             None if progress is None else
                                             (lambda step, info, o=steps: progress(step + o, info)), part,
                                             on_check, adapt, log)
            steps += done
            for key, v in part.items():
                timings[key] = timings.get(key, 0) + v
            stage_rows.append({"youngs_modulus": [float(m.youngs_modulus) for m in mats], "steps": int(done),
                               "converged": bool(converged), "stalled_at": log.stalled_at})
            if not converged:
                break
        if not converged:
            logger.warning("compress: not static after %d steps (unbalanced force ratio %.3g, kinetic energy ratio "
                           "%.3g, stress error %.3g); raise max_steps", steps, st["unbalanced_force_ratio"],
                           st["kinetic_energy_ratio"], st["stress_error"])
        res = _result(eng, st, materials, mech, settings, converged, steps, timings)
        res.timings["total"] = time.perf_counter() - t_start
        phases = log.to_dict()
        if len(stages) > 1:
            phases["stages"] = stage_rows
            phases["soft_modulus_factor"] = float(soft_modulus_factor)
        return dataclasses.replace(res, n_neighbour_builds=int(eng.n_rebuilds), phases=phases)


def _touching(packing: Packing) -> bool:
    """Whether any two spheres of ``packing`` overlap (periodic images included): a packing that starts from a
    static state (a ladder's rung) rather than a loose one. (``pair_list`` with no skin lists exactly the pairs
    whose centres are closer than r_i + r_j.)"""
    i, _ = pair_list(packing.positions, packing.radii, packing.box_lo, packing.box_hi, packing.periodic)
    return i.size > 0


def continuation_factor(materials, target, settings: CompressionSettings) -> float | None:
    """The modulus factor f of ``settings.continuation_stress_ratio`` for ``target`` (Pa, per axis): max(
    continuation_min_factor, min(1, max(target) / (continuation_stress_ratio min_m E_m))); None where that is 1
    or the setting is off (no continuation)."""
    if settings.continuation_stress_ratio is None:
        return None
    e_min = min(float(m.youngs_modulus) for m in materials)
    f = float(np.max(target)) / (settings.continuation_stress_ratio * e_min)
    f = max(settings.continuation_min_factor, f)
    return None if f >= 1.0 else f


#: largest modulus ratio of one restore stage of ``soft_modulus_factor`` (stiffness continuation) (-)
RESTORE_STAGE_FACTOR = 10.0


def _modulus_stages(materials: tuple[Material, ...], factor: float | None) -> list[tuple[Material, ...]]:
    """The materials of each stage of the stiffness continuation: Young's moduli times ``factor``, then restored
    in stages of at most ``RESTORE_STAGE_FACTOR``; the last stage is ``materials`` itself. ``[materials]``
    without continuation."""
    if factor is None:
        return [materials]
    k = max(1, math.ceil(math.log(1.0 / factor) / math.log(RESTORE_STAGE_FACTOR) - 1e-12))
    scales = [factor ** (1.0 - i / k) for i in range(k)]
    return [tuple(m.replace(youngs_modulus=m.youngs_modulus * f) for m in materials) for f in scales] + [materials]


@contextlib.contextmanager
def _numba_threads(n: int, settings: CompressionSettings):
    """Numba threads for a run of ``n`` spheres (restored afterwards)."""
    import numba

    old = numba.get_num_threads()
    if settings.threads is not None:
        numba.set_num_threads(min(settings.threads, numba.config.NUMBA_NUM_THREADS))
    elif n < settings.parallel_min_particles:
        numba.set_num_threads(1)  # small packings: thread hand-offs in the list builds cost more than they gain
    try:
        yield
    finally:
        numba.set_num_threads(old)


def _is_static(st: dict, settings: CompressionSettings) -> bool:
    """The static criteria: contacts exist and the unbalanced force, kinetic energy and stress errors are small."""
    return bool(st["n_contacts"] > 0 and st["unbalanced_force_ratio"] < settings.unbalanced_force_tol
                and st["kinetic_energy_ratio"] < settings.kinetic_energy_tol
                and st["stress_error"] < settings.stress_tol)


def _settling_phase(eng: "_Engine", stepper, settings: CompressionSettings):
    """The ``on_check`` hook of the settling phase, which starts when the stress error is first below
    ``settle_stress_error`` (the skeleton carries the load): from there ``minimiser="fire-settle"`` runs FIRE
    on the engine and ``settle_local_damping`` (if set) replaces the particles' local damping."""
    def on_check(st: dict):
        if not (st["n_contacts"] > 0 and st["stress_error"] < settings.settle_stress_error):
            return None
        if settings.settle_local_damping is not None:
            eng.damp = float(settings.settle_local_damping)
        if settings.minimiser == "fire-settle":
            from .fire import FireMinimiser

            return FireMinimiser(eng, settings.fire_dt_max_factor)
        return stepper

    return on_check


class _TimeStepControl:
    """The adaptive time step of ``max_time_step_factor`` > 1: called at every check, sets ``eng.dt`` to
    min(cap dt_R, contact_time_step_factor sqrt(min(min_p m_p / sum_c k_c, min_w m_w / K_w))), the cap being
    ``ramp_max_time_step_factor`` in the ramp, ``settle_max_time_step_factor`` in the settling phase (when set) and
    ``max_time_step_factor`` otherwise (without a phase log: ``max_time_step_factor``)
    (the second over the servo walls and cell axes, ``dem._timestep.servo_limit_ratio``) with dt_R the
    engine's Rayleigh-based step and k_c = 1.5 F_n / delta over the touching sphere and wall contacts (F_n the law's
    elastic force at the overlap with ``contact_limit_stiffness = "elastic"``, the stored one with None); without
    any (a loose start, or a check right after a neighbour-list rebuild) the step is kept."""

    def __init__(self, eng: "_Engine", settings: CompressionSettings, log: "_PhaseLog | None" = None) -> None:
        self.eng = eng
        self.dt_rayleigh = float(eng.dt)
        self.dt_max = settings.max_time_step_factor * self.dt_rayleigh
        self.factor = self.base_factor = float(settings.contact_time_step_factor)
        self.log = log  # with settle_max_time_step_factor / settle_contact_time_step_factor: the phase switches them
        self.settle = (settings.settle_max_time_step_factor, settings.settle_contact_time_step_factor)
        self.ramp = settings.ramp_max_time_step_factor  # the ramp's cap (phase 0), None = max_time_step_factor
        self.cap = float(settings.max_time_step_factor)
        self.lowest = math.inf    # the smallest step set (s)
        self.particle_ratio = self.servo_ratio = self.rotation_ratio = math.inf  # the last check's ratios (s^2)
        self.spin = settings.spin_time_step_limit  # None, "always", "settle", "stall" or "stall-peak"
        self.spin_on = self.spin == "always"

    def contact_limit(self) -> float:
        """contact_time_step_factor sqrt(min(min_p m_p / sum_c k_c, min_w m_w / K_w)) (s) over the particles and
        the servo walls and servo cell axes (``dem._timestep.contact_limit_ratio``, ``servo_limit_ratio``: jitted
        passes over the particles and the wall candidates); inf without contacts."""
        from ._timestep import contact_limit_ratio, rotation_limit_ratio, servo_limit_ratio

        e = self.eng
        # the kernels take 1.5 F / delta of the forces given: the elastic ones (round 11), or the stored normal
        # forces, whose dashpot part made an impacting contact look many times stiffer (rounds 1-10)
        pfn, wfn = e.elastic_normal_forces() if e.s.contact_limit_stiffness == "elastic" else (e.pfn, e.wfn)
        r = contact_limit_ratio(e.mass, e.inc_ptr, e.inc_idx, pfn, e.pov, e.wptr, wfn, e.wov)
        if r == math.inf:
            return math.inf
        self.servo_ratio = servo_limit_ratio(e.wall_mode, e.wall_mass, e.ww, wfn, e.wov, e.cell_mode, e.cell_mass,
                                             e.pos, e.length, e.periodic, e.ptr, e.pj, pfn, e.pov,
                                             float(e.s.servo_gain))
        if self.spin_on and e.friction:  # the spheres' spin on their tangential springs (round 9)
            self.rotation_ratio = rotation_limit_ratio(e.inv_inertia, e.rad, e.mat, e.kt_tab, e.wall_kt, e.pi, e.pj,
                                                       e.inc_ptr, e.inc_idx, pfn, e.pov, e.wptr, wfn, e.wov)
        self.particle_ratio = r
        return self.factor * math.sqrt(min(r, self.rotation_ratio, self.servo_ratio))

    def __call__(self) -> None:
        phase = self.log.phase if self.log is not None else 1
        cap, frac = self.settle if phase == len(PHASES) - 1 else (self.ramp if phase == 0 else None, None)
        settling = phase == len(PHASES) - 1
        self.spin_on = self.spin == "always" or (settling and (
            self.spin == "settle" or (self.spin in ("stall", "stall-peak") and self.log is not None
                                      and self.log.stalled_at is not None)))
        self.dt_max = (self.cap if cap is None else cap) * self.dt_rayleigh
        self.factor = self.base_factor if frac is None else float(frac)
        limit = self.contact_limit()
        if limit == math.inf:  # no forces to judge by (no contacts yet, or a check right after a list rebuild,
            return             # which resets the overlaps): keep the step
        self.eng.dt = max(min(self.dt_max, limit), self.dt_rayleigh)  # never below today's step
        self.lowest = min(self.lowest, self.eng.dt)


#: the compression ramp ends at the first check with every servo stress within this relative error of its target
#: (the skeleton carries half the load; ``CompressionResult.phases``)
RAMP_STRESS_ERROR = 0.5
#: the phases of ``CompressionResult.phases``, in order
PHASES = ("ramp", "approach", "settling")


class _PhaseLog:
    """Steps and simulated time per phase of a compression (``CompressionResult.phases``): "ramp" until the first
    check with the stress error below ``RAMP_STRESS_ERROR``, "approach" (the servo approach) until the first check
    below ``settle_stress_error``, "settling" from there to the end; plus, per static criterion, the step of the
    last check at which it failed (the criterion failing last is the one the run waited for)."""

    def __init__(self, settings: CompressionSettings) -> None:
        self.s = settings
        self.phase = 0
        self.offset = 0  # steps of the stages before (stiffness continuation)
        self.rows = {k: {"steps": 0, "time": 0.0} for k in PHASES}
        self.last_failed = {"stress_tol": 0, "unbalanced_force_tol": 0, "kinetic_energy_tol": 0}
        # the settling's progress for spin_time_step_limit = "stall" / "stall-peak": the lowest m = max(ratio /
        # tolerance) of the unbalanced force and the kinetic energy so far ("stall-peak": since the stage's highest
        # m, progress = below (1 - spin_stall_progress) x that lowest), the checks since, the step at which it
        # stalled (the stage's, "stall-peak"; "stall" keeps round 9's one tracker over all stages) and the first
        self.peak = settings.spin_time_step_limit == "stall-peak"
        self.best, self.since_best, self.stalled_at, self.top, self.first_stalled = math.inf, 0, None, -math.inf, None

    def new_stage(self, steps: int) -> None:
        """A restore stage of the stiffness continuation starts after ``steps`` steps: it is a settling phase;
        with "stall-peak" it is judged on its own (the stall tracker restarts)."""
        self.phase, self.offset = len(PHASES) - 1, int(steps)
        if self.peak:
            self.best, self.since_best, self.stalled_at, self.top = math.inf, 0, None, -math.inf

    def add(self, steps: int, dt: float) -> None:
        """``steps`` steps of ``dt`` (s) done in the current phase."""
        row = self.rows[PHASES[self.phase]]
        row["steps"] += int(steps)
        row["time"] += steps * dt

    def check(self, step: int, st: dict) -> None:
        err = st["stress_error"] if st["n_contacts"] > 0 else math.inf
        if self.phase == 0 and err < RAMP_STRESS_ERROR:
            self.phase = 1
        if self.phase == 1 and err < self.s.settle_stress_error:
            self.phase = 2
        if self.phase == 2 and self.stalled_at is None:
            m = max(st["unbalanced_force_ratio"] / self.s.unbalanced_force_tol,
                    st["kinetic_energy_ratio"] / self.s.kinetic_energy_tol)
            if self.peak:  # round 10: the opening transient (m rising from a low first check) is not a stall
                if not math.isfinite(m):  # (no contacts to judge by)
                    pass
                elif m > self.top:
                    self.top, self.best, self.since_best = m, m, 0
                elif m < (1.0 - self.s.spin_stall_progress) * self.best:
                    self.best, self.since_best = m, 0
                else:
                    self.since_best += 1
            elif m < self.best:  # round 9: no new all-time lowest of the settling
                self.best, self.since_best = m, 0
            else:
                self.since_best += 1
            if self.since_best >= self.s.spin_stall_checks:
                self.stalled_at = int(step) + self.offset
                if self.first_stalled is None:
                    self.first_stalled = self.stalled_at
        for name, key in (("stress_tol", "stress_error"), ("unbalanced_force_tol", "unbalanced_force_ratio"),
                          ("kinetic_energy_tol", "kinetic_energy_ratio")):
            if not (st["n_contacts"] > 0 and st[key] < getattr(self.s, name)):
                self.last_failed[name] = int(step) + self.offset

    def to_dict(self) -> dict:
        return {**{k: dict(v) for k, v in self.rows.items()}, "last_failed": dict(self.last_failed),
                "stalled_at": self.first_stalled}


def _integrate(eng: "_Engine", stepper, settings: CompressionSettings, limit: int, stop_when_static: bool,
               progress, timings: dict, on_check=None, adapt=None, phases: _PhaseLog | None = None
               ) -> tuple[int, bool, dict]:
    """Run ``stepper`` (the engine or a minimiser on it) for up to ``limit`` steps, rebuilding the neighbour
    list when the kernel asks, checking the state every ``check_interval`` steps (and stopping there once
    static if ``stop_when_static``). ``on_check(state)``, if given, is called at each check that is not
    static and may return a new stepper for the following steps (it is then not called again); ``adapt()``, if
    given, is called at every check that is not static (it may change ``eng.dt``). Returns
    (steps done, static at the last check, that state); adds ``time_integration`` (s, the checks included),
    ``neighbour_lists`` (s), ``checks`` (s spent in the state and the step control at the checks) and
    ``n_checks`` to ``timings``; ``phases``, if given, logs the steps and simulated time per phase."""
    steps, t_nb, t_ck, n_ck = 0, 0.0, 0.0, 0
    t_run = time.perf_counter()
    st = eng.state()
    static = _is_static(st, settings)
    while steps < limit:
        todo = min(settings.check_interval, limit - steps)
        while todo > 0:
            dt = eng.dt
            done, moved = stepper.run(todo)
            if phases is not None:
                phases.add(done, dt)  # (FIRE changes eng.dt within the run: its time is the one of its first step)
            steps += done
            todo -= done
            if moved:
                t1 = time.perf_counter()
                eng.rebuild()
                t_nb += time.perf_counter() - t1
        t1 = time.perf_counter()
        st = eng.state()
        t_ck += time.perf_counter() - t1
        n_ck += 1
        if phases is not None:
            phases.check(steps, st)
        if progress is not None:
            progress(steps, dict(st, step=steps, wall_stress=eng.wall_stress().tolist(),
                                 cell_stress=np.where(eng.cell_mode == 1, eng.cell_stress, np.nan).tolist()))
        static = _is_static(st, settings)
        if static and stop_when_static:
            break
        if on_check is not None:
            new = on_check(st)
            if new is not None:
                stepper, on_check = new, None
        if adapt is not None:
            t1 = time.perf_counter()
            adapt()
            t_ck += time.perf_counter() - t1
    timings["time_integration"] = time.perf_counter() - t_run - t_nb
    timings["neighbour_lists"] = t_nb
    timings["checks"] = t_ck
    timings["n_checks"] = n_ck
    return steps, static, st


def detect_contacts(packing: Packing, materials, *, contact_model: str = "hertz",
                    tolerance: float = 0.0) -> ContactNetwork:
    """Geometric contacts of a frozen packing, with normal forces from the overlaps via the contact law.

    Sphere pairs and sphere-wall pairs (walls = box faces on non-periodic axes) with overlap
    delta > -tolerance are contacts; their force is the elastic normal force of ``contact_model``
    at max(delta, 0) (no damping: the packing is at rest).

    Args:
        packing: the packing.
        materials: tuple of ``Material`` (or one) indexed by ``packing.material_ids``.
        contact_model: a key of ``dem.contact.CONTACT_MODELS`` (``"hertz"`` or ``"linear"``).
        tolerance: gap (m) >= 0 under which non-overlapping spheres still count as touching (zero force).
    """
    law = contact_law(contact_model)
    if not (math.isfinite(tolerance) and tolerance >= 0):
        raise ValueError(f"tolerance must be a finite number >= 0 m, got {tolerance!r}")
    materials = _check_materials(packing, materials)
    ptab, wtab = pair_tables(materials)
    per = np.asarray(packing.periodic, bool)
    check_periodic_box(packing.lengths, per, 2.0 * float(packing.radii.max()), tolerance)
    pos = packing.positions
    rad = packing.radii
    ptr, nbr = build_pairs(pos, rad, packing.box_lo, packing.lengths, per, float(tolerance))
    i = np.repeat(np.arange(packing.n, dtype=np.int64), np.diff(ptr))
    j = nbr
    length = packing.lengths
    br = pos[j] - pos[i]
    br = np.where(per, br - length * np.floor(br / length + 0.5), br)
    dist = np.linalg.norm(br, axis=1)
    ov = rad[i] + rad[j] - dist
    keep = ov > -tolerance
    i, j, br, ov = i[keep], j[keep], br[keep], ov[keep]
    mi, mj = packing.material_ids[i], packing.material_ids[j]
    re = rad[i] * rad[j] / (rad[i] + rad[j])
    fn = law.normal_force(ov, re, ptab[mi, mj, 0])
    wp, wid, wbr, wov = [], [], [], []
    for a in range(3):
        if per[a]:
            continue
        for side in (0, 1):
            h = pos[:, a] - packing.box_lo[a] if side == 0 else packing.box_hi[a] - pos[:, a]
            o = rad - h
            idx = np.flatnonzero(o > -tolerance)
            b = np.zeros((idx.size, 3))
            b[:, a] = h[idx] * (-1.0 if side == 0 else 1.0)
            wp.append(idx)
            wid.append(np.full(idx.size, 2 * a + side, np.int64))
            wbr.append(b)
            wov.append(o[idx])
    if wp:
        wp, wid, wbr, wov = (np.concatenate(x) for x in (wp, wid, wbr, wov))
    else:
        wp, wid, wbr, wov = np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0)
    wo = np.lexsort((wid, wp))
    wp, wid, wbr, wov = wp[wo], wid[wo], wbr[wo], wov[wo]
    wfn = law.normal_force(wov, rad[wp], wtab[packing.material_ids[wp], 0])
    return ContactNetwork(i, j, br, fn, ov, wp.astype(np.int64), wid, wbr, wfn, wov)

