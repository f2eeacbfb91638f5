"""Common behaviour of the laws fitted to ETC tables."""
from __future__ import annotations

import os
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..store import atomic_write_json
from ._branches import BranchSet
from ._state import STATE_AXES, STATE_UNITS

__all__ = ["TabulatedLaw", "LAW_FILE_FORMAT"]

LAW_FILE_FORMAT = "granetc-law"


def check_state(form: str, axes: tuple[str, ...], **given: Any) -> dict[str, Any]:
    """The state arguments a law with state ``axes`` takes: each given one must be an axis, each axis given.

    Returns the given arrays of the law's axes; raises ValueError naming what is wrong.
    """
    for name in STATE_AXES:
        v = given.get(name)
        if v is not None and name not in axes:
            have = ", ".join(("stress", "porosity") + tuple(axes))
            raise ValueError(f"this {form} law has no {name} axis (its arguments: {have}); call it without "
                             f"{name}, or fit a law to a sweep with a {name} axis")
        if v is None and name in axes:
            raise ValueError(f"this {form} law depends on {name} ({STATE_UNITS[name]}); pass {name}=...")
    return {name: given[name] for name in axes}


class TabulatedLaw:
    """Base of the table-fitted laws: ``K``, ``k``, ``validity``, ``quality``, ``save``.

    Subclasses implement ``_values(stress, porosity, clamp, **kw) -> (..., 3, 3)``,
    ``validity``, ``to_dict`` and ``from_dict``.

    Attributes:
        clamp: default for queries outside the validity range: False raises
            ValueError, True clamps to the range with a ``LawRangeWarning``.
        quality: fit quality (R^2, residuals, ...) by branch; see each law.
        source: where the law came from (sweep, fingerprint, selection, stress variable).
    """

    form = "?"
    #: the porosity branches of the interp and series laws (None for the power law)
    branches: BranchSet | None = None
    #: whether ``clamp="porosity"`` (clip the porosity, extrapolate the stress) is defined for this form
    extrapolates_stress: bool = False

    def __init__(self, *, clamp: bool = False, source: dict[str, Any] | None = None,
                 quality: dict[str, Any] | None = None) -> None:
        self.clamp = bool(clamp)
        self.source = dict(source or {})
        self.quality = dict(quality or {})

    def _values(self, stress: np.ndarray, porosity: np.ndarray, clamp: bool, **kw: Any) -> np.ndarray:
        raise NotImplementedError

    #: state axes (temperature, gas_pressure) the law depends on; () for (sigma, phi) laws
    state_axes: tuple[str, ...] = ()

    @property
    def variables(self) -> tuple[str, ...]:
        """The law's arguments: ("stress", "porosity") plus its state axes ("temperature", "gas_pressure")."""
        return ("stress", "porosity") + tuple(self.state_axes)

    def K(self, stress: ArrayLike, porosity: ArrayLike, *, temperature: ArrayLike | None = None,
          gas_pressure: ArrayLike | None = None, clamp: bool | str | None = None, **kw: Any) -> np.ndarray:
        """ETC tensor (..., 3, 3) in W/(m K) at broadcastable ``stress`` (Pa), ``porosity`` (-) and,
        for a law with those axes (:attr:`variables`), ``temperature`` (K) and ``gas_pressure`` (Pa).

        ``clamp``: None = the law's default, True = clip into :attr:`validity` with a warning, False = raise,
        ``"porosity"`` = clip the porosity and extrapolate in stress with a warning (forms whose stress
        dependence is a formula, :attr:`extrapolates_stress`: the power law's sigma^m).

        Raises:
            ValueError: a query outside :attr:`validity` (unless ``clamp``); a temperature or gas
                pressure given to a law without that axis, or missing for a law with it; ``clamp="porosity"``
                for a form that cannot extrapolate in stress.
        """
        state = check_state(self.form, self.state_axes, temperature=temperature, gas_pressure=gas_pressure)
        if clamp == "porosity":
            if not self.extrapolates_stress:
                raise ValueError(f"the {self.form} law cannot extrapolate in stress (clamp='porosity'); only the "
                                 "power law can: use clamp=True to clip the stress too")
        elif clamp is not None:
            clamp = bool(clamp)
        return self._values(np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float),
                            self.clamp if clamp is None else clamp, **state, **kw)

    def k(self, stress: ArrayLike, porosity: ArrayLike, *, clamp: bool | str | None = None,
          **kw: Any) -> np.ndarray:
        """Isotropic part trace(K)/3 (...) in W/(m K); same arguments as :meth:`K`."""
        return np.trace(self.K(stress, porosity, clamp=clamp, **kw), axis1=-2, axis2=-1) / 3.0

    def clip(self, stress: ArrayLike, porosity: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(stress, porosity) moved into the validity region, silently.

        Use this (not ``validity["porosity"]``) to clamp by hand: for the interp and series
        laws the accepted porosity band depends on the stress.
        """
        if self.branches is not None:
            return self.branches.clip(stress, porosity)
        v = self.validity
        s, p = np.broadcast_arrays(np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float))
        return np.clip(s, *v["stress"]), np.clip(p, *v["porosity"])

    @property
    def validity(self) -> dict[str, tuple[float, float]]:
        """{"stress": (min, max) Pa, "porosity": (min, max) over all stresses, ...}."""
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        raise NotImplementedError

    def _base_dict(self) -> dict[str, Any]:
        return {"format": LAW_FILE_FORMAT, "format_version": 1, "form": self.form, "clamp": self.clamp,
                "source": self.source, "quality": self.quality,
                "validity": {k: list(v) for k, v in self.validity.items()},
                "units": {"stress": "Pa", "porosity": "1", "K": "W/(m K)",
                          **{a: STATE_UNITS[a] for a in self.state_axes}}}

    def fit_report(self) -> dict[str, Any]:
        """Form, validity, fit quality and source as plain data (JSON-ready)."""
        return {"form": self.form, "validity": {k: list(v) for k, v in self.validity.items()},
                "quality": self.quality, "source": self.source}

    def save(self, path: str | os.PathLike) -> None:
        """Write the law as JSON (atomically); read it back with ``upscale.laws.load_law``."""
        atomic_write_json(path, self.to_dict(), nan_as_null=True, sort_keys=False)

    def describe(self) -> str:
        """A few lines: form, validity, fit quality."""
        v = self.validity
        lines = [f"{self.form} law: stress {v['stress'][0]:g} .. {v['stress'][1]:g} Pa, "
                 f"porosity {v['porosity'][0]:.4g} .. {v['porosity'][1]:.4g}"]
        for k, rng in v.items():
            if k not in ("stress", "porosity"):
                lines.append(f"  {k}: {rng[0]:g} .. {rng[1]:g}" + (f" {STATE_UNITS[k]}" if k in STATE_UNITS else ""))
        lines.append(f"  arguments: {', '.join(self.variables)}")
        st = self.source.get("state") if isinstance(self.source, dict) else None
        if st:
            lines.append("  made at " + ", ".join(f"{k} = {v:g} {STATE_UNITS.get(k, '')}".rstrip()
                                                  for k, v in st.items()) + " (not arguments of the law)")
        return "\n".join(lines)

    def __repr__(self) -> str:
        v = self.validity
        return f"<{type(self).__name__} stress {v['stress']} Pa, porosity {v['porosity']}>"
