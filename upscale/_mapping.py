"""Small helpers shared by the parameter dataclasses: strict ``from_mapping`` and JSON canonicalisation."""
from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
from typing import Any, Iterable, Mapping

__all__ = ["check_keys", "canonical_json", "stable_hash"]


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


def _plain(x: Any) -> Any:
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {f.name: _plain(getattr(x, f.name)) for f in dataclasses.fields(x)}
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (frozenset, set)):
        return sorted(_plain(v) for v in x)
    if hasattr(x, "tolist"):
        return x.tolist()
    return x


def canonical_json(x: Any) -> str:
    """Deterministic JSON text of plain data / dataclasses (sorted keys, repr floats)."""
    return json.dumps(_plain(x), sort_keys=True, separators=(",", ":"), allow_nan=True)


def stable_hash(x: Any, n: int = 16) -> str:
    """First ``n`` hex digits of the SHA-256 of :func:`canonical_json` (stable across runs and machines)."""
    return hashlib.sha256(canonical_json(x).encode()).hexdigest()[:n]
