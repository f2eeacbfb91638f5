"""Constitutive laws K(sigma, phi[, T, p_gas]) built from ETC tables.

Forms (the registry :data:`LAW_FORMS`):

- ``constant``: a fixed tensor (:class:`ConstantLaw`);
- ``interp``: PCHIP in log sigma, linear in porosity, exact at the grid (:class:`InterpLaw`); from a
  table with gas-pressure/temperature axes also PCHIP in log p and linear in T;
- ``power``: k = C sigma^m per porosity branch (:class:`PowerLaw`);
- ``series``: the paper's Eq. (55), 1/k = G0 + n G1, n = d_ref/d (:class:`SeriesLaw`);
- ``blend``: two laws blended in log sigma, one below a stress band, the other above (:class:`BlendLaw`;
  made from two laws, not fitted).

Every law has ``K(stress, porosity) -> (..., 3, 3)`` (W/(m K), vectorised),
``k`` (isotropic part), ``validity``, ``variables`` (its arguments), ``to_dict``;
a law of the gas state also takes ``temperature=`` (K) / ``gas_pressure=`` (Pa), and every
law refuses those it does not have (ValueError). ``constant``, ``power`` and ``series`` are
laws of (sigma, phi) only; table-fitted laws also
``quality``, ``save(path)`` and ``fit(table, select, ...)``. ``load_law(path)``
reads any of them back. Importing this package imports neither dem nor dolfinx.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Mapping

from ._base import ConductivityLaw, ConstantLaw
from ._branches import LawRangeWarning
from .blend import BlendLaw
from .interp import InterpLaw
from .power import PowerLaw
from .series import SeriesLaw

__all__ = ["ConductivityLaw", "ConstantLaw", "BlendLaw", "InterpLaw", "PowerLaw", "SeriesLaw", "LawRangeWarning",
           "LAW_FORMS", "FIT_FORMS", "load_law", "law_from_dict", "fit_law", "law_variables"]

#: form name -> law class (each has from_dict)
LAW_FORMS: dict[str, type] = {"constant": ConstantLaw, "interp": InterpLaw, "power": PowerLaw, "series": SeriesLaw,
                               "blend": BlendLaw}
#: forms that can be fitted to a table
FIT_FORMS: dict[str, type] = {"interp": InterpLaw, "power": PowerLaw, "series": SeriesLaw}


def law_variables(law: Any) -> tuple[str, ...]:
    """The arguments of ``law.K``: its ``variables``, or ("stress", "porosity") for a user object without it."""
    v = getattr(law, "variables", None)
    return ("stress", "porosity") if v is None else tuple(v)


#: entries of a law's dict that hold its coefficients (fit statistics may be NaN/null: they are not read)
_COEFFICIENT_KEYS = ("k", "tensor", "params", "data", "branches", "G0", "G1", "stress_lo", "stress_hi")


def _non_finite(x: Any) -> bool:
    if isinstance(x, Mapping):
        return any(_non_finite(v) for v in x.values())
    if isinstance(x, (list, tuple)):
        return any(_non_finite(v) for v in x)
    if x is None:
        return False
    return isinstance(x, float) and not math.isfinite(x)


def law_from_dict(d: Mapping[str, Any]) -> Any:
    """A law from its ``to_dict()`` form; a missing entry or a non-finite coefficient is a ValueError."""
    form = d.get("form")
    if form not in LAW_FORMS:
        raise ValueError(f"unknown law form {form!r}; forms: {', '.join(LAW_FORMS)}")
    bad = [k for k in _COEFFICIENT_KEYS if k in d and _non_finite(d[k])]
    if bad:
        raise ValueError(f"{form} law: {bad[0]!r} holds a NaN or infinite coefficient; refit the law")
    try:
        return LAW_FORMS[form].from_dict(d)
    except KeyError as exc:
        raise ValueError(f"{form} law: the entry {exc.args[0]!r} is missing; is this a file from "
                         "'granetc law fit' (law.save)?") from None
    except (TypeError, IndexError) as exc:
        raise ValueError(f"{form} law: malformed entries ({exc})") from None


def load_law(path: str | os.PathLike) -> Any:
    """Read a law saved with ``law.save(path)`` (JSON)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"law file {str(p)!r} does not exist")
    try:
        d = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"law file {str(p)!r} is not valid JSON: {exc}") from None
    if not isinstance(d, dict) or "form" not in d:
        raise ValueError(f"{str(p)!r} is not a granetc law file (no 'form' key)")
    return law_from_dict(d)


def fit_law(table: Any, form: str, select: Mapping[str, Any] | None = None, **options: Any) -> Any:
    """Fit ``form`` (interp, power, series) to ``table`` (an EtcTable or a path to one)."""
    if form not in FIT_FORMS:
        raise ValueError(f"unknown law form {form!r}; fit forms: {', '.join(FIT_FORMS)}")
    if isinstance(table, (str, os.PathLike)):
        from ..table import load_table

        table = load_table(table)
    return FIT_FORMS[form].fit(table, select, **options)
