"""Small helpers of upscale: the unknown-key check of every ``from_mapping``, the JSON plainifier and canonical JSON."""
from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import math
from typing import Any, Iterable, Mapping

__all__ = ["check_keys", "dataclass_keys", "plain", "canonical_json", "stable_hash"]


def check_keys(what: str, d: Mapping[str, Any], valid: Iterable[str]) -> None:
    """Raise ValueError naming unknown keys of ``d`` with a "did you mean" hint."""
    if not isinstance(d, Mapping):
        raise ValueError(f"{what} must be a table (mapping), got {type(d).__name__}")
    valid = sorted(valid)
    unknown = sorted(set(d) - set(valid))
    if unknown:
        hints = []
        for k in unknown:
            close = difflib.get_close_matches(str(k), valid, n=1)
            hints.append(f"{k!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
        raise ValueError(f"unknown {what} key(s): {', '.join(hints)}; valid keys: {', '.join(valid)}")


def dataclass_keys(cls: type) -> list[str]:
    return [f.name for f in dataclasses.fields(cls)]


def plain(x: Any, *, nan_as_null: bool = False) -> Any:
    """Plain JSON data from dataclasses, mappings, sequences, sets and numpy values (the one
    plainifier of upscale). ``nan_as_null``: NaN and inf become None (JSON null), for files
    that must be strict JSON."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {f.name: plain(getattr(x, f.name), nan_as_null=nan_as_null) for f in dataclasses.fields(x)}
    if isinstance(x, Mapping):
        return {str(k): plain(v, nan_as_null=nan_as_null) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v, nan_as_null=nan_as_null) for v in x]
    if isinstance(x, (frozenset, set)):
        return sorted(plain(v, nan_as_null=nan_as_null) for v in x)
    if hasattr(x, "tolist"):  # numpy arrays and scalars
        return plain(x.tolist(), nan_as_null=nan_as_null)
    if nan_as_null and isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def canonical_json(x: Any) -> str:
    """Deterministic JSON text of plain data / dataclasses (sorted keys, repr floats)."""
    return json.dumps(plain(x), sort_keys=True, separators=(",", ":"), allow_nan=True)


def stable_hash(x: Any, n: int = 16) -> str:
    """First ``n`` hex digits of the SHA-256 of :func:`canonical_json` (stable across runs and machines)."""
    return hashlib.sha256(canonical_json(x).encode()).hexdigest()[:n]
