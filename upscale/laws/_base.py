"""The interface every conductivity law satisfies; continuum sees only this."""
from __future__ import annotations

from typing import Any, Mapping, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .._mapping import check_keys
from ..store import atomic_write_json
from ._tabulated import check_state

__all__ = ["ConductivityLaw", "ConstantLaw"]


@runtime_checkable
class ConductivityLaw(Protocol):
    """Effective conductivity as a function of a scalar stress and the porosity.

    ``K(stress, porosity)`` takes broadcastable arrays, stress in Pa (compressive
    positive) and porosity (-), and returns a ``(..., 3, 3)`` tensor in W/(m K).
    ``k`` is the isotropic part, trace(K)/3, shape ``(...)``.
    ``validity`` maps "stress" (Pa) and "porosity" (-) to (min, max). A law of the gas state
    also takes ``temperature=`` (K) and/or ``gas_pressure=`` (Pa) keywords, lists them in its
    ``variables`` (default ``("stress", "porosity")``) and their ranges in ``validity``.
    """

    def K(self, stress: ArrayLike, porosity: ArrayLike) -> np.ndarray: ...

    def k(self, stress: ArrayLike, porosity: ArrayLike) -> np.ndarray: ...

    @property
    def validity(self) -> dict[str, tuple[float, float]]: ...

    def to_dict(self) -> dict[str, Any]: ...


class ConstantLaw:
    """A constant tensor K (W/(m K)), valid for every stress and porosity.

    The stand-in for tests and for beds whose conductivity is known.
    """

    form = "constant"

    def __init__(self, tensor: ArrayLike) -> None:
        t = np.asarray(tensor, dtype=np.float64)
        if t.ndim == 0:
            t = float(t) * np.eye(3)
        if t.shape != (3, 3) or not np.all(np.isfinite(t)):
            raise ValueError(f"constant law needs a scalar or a finite 3x3 tensor (W/(m K)), got shape {t.shape}")
        if not np.allclose(t, t.T, rtol=1e-12, atol=0.0):
            raise ValueError("constant law tensor must be symmetric")
        if np.any(np.linalg.eigvalsh(t) <= 0):
            raise ValueError("constant law tensor must be positive definite")
        self.tensor = t

    #: arguments of K; a constant law takes no temperature or gas pressure (it would ignore them)
    variables = ("stress", "porosity")

    def K(self, stress: ArrayLike, porosity: ArrayLike, *, temperature: ArrayLike | None = None,
          gas_pressure: ArrayLike | None = None) -> np.ndarray:
        check_state(self.form, (), temperature=temperature, gas_pressure=gas_pressure)
        shape = np.broadcast(np.asarray(stress, dtype=float), np.asarray(porosity, dtype=float)).shape
        return np.broadcast_to(self.tensor, shape + (3, 3)).copy()

    def k(self, stress: ArrayLike, porosity: ArrayLike, **kw: Any) -> np.ndarray:
        return np.trace(self.K(stress, porosity, **kw), axis1=-2, axis2=-1) / 3.0

    @property
    def validity(self) -> dict[str, tuple[float, float]]:
        return {"stress": (0.0, float("inf")), "porosity": (0.0, 1.0)}

    def to_dict(self) -> dict[str, Any]:
        return {"form": self.form, "tensor": self.tensor.tolist()}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ConstantLaw":
        """From ``{"form": "constant", "tensor": [[...]]}`` (``to_dict``) or ``{"k": scalar}`` (W/(m K))."""
        check_keys("constant law", d, ("form", "k", "tensor"))
        if ("k" in d) == ("tensor" in d):
            raise ValueError("constant law needs exactly one of k (scalar) or tensor (3x3), in W/(m K)")
        return cls(d["k"] if "k" in d else d["tensor"])

    def save(self, path: str) -> None:
        """Write as JSON (atomically); read back with ``upscale.laws.load_law``."""
        atomic_write_json(path, self.to_dict(), nan_as_null=True, sort_keys=False)
