"""Common behaviour of the laws fitted to ETC tables."""
from __future__ import annotations

import os
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..store import atomic_write_json
from ._branches import BranchSet

__all__ = ["TabulatedLaw", "LAW_FILE_FORMAT"]

LAW_FILE_FORMAT = "granetc-law"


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

    def __init__(self, *, clamp: bool = False, source: dict[str, Any] | None = None,
                 quality: dict[str, Any] | None = None) -> None:
        self.clamp = bool(clamp)
        self.source = dict(source or {})
        self.quality = dict(quality or {})

    def _values(self, stress: np.ndarray, porosity: np.ndarray, clamp: bool, **kw: Any) -> np.ndarray:
        raise NotImplementedError

    def K(self, stress: ArrayLike, porosity: ArrayLike, *, clamp: bool | None = None, **kw: Any) -> np.ndarray:
        """ETC tensor (..., 3, 3) in W/(m K) at broadcastable ``stress`` (Pa) and ``porosity`` (-).

        Raises:
            ValueError: a query outside :attr:`validity` (unless ``clamp``).
        """
        return self._values(np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float),
                            self.clamp if clamp is None else bool(clamp), **kw)

    def k(self, stress: ArrayLike, porosity: ArrayLike, *, clamp: bool | None = None, **kw: Any) -> np.ndarray:
        """Isotropic part trace(K)/3 (...) in W/(m K)."""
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
                "units": {"stress": "Pa", "porosity": "1", "K": "W/(m K)"}}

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
                lines.append(f"  {k}: {rng[0]:g} .. {rng[1]:g}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        v = self.validity
        return f"<{type(self).__name__} stress {v['stress']} Pa, porosity {v['porosity']}>"
