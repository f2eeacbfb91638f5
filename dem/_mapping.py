"""Checking TOML/JSON tables against the dataclass they build (shared by every ``from_mapping`` in dem)."""
from __future__ import annotations

import dataclasses
import difflib
from typing import Any, Mapping


def reject_unknown_keys(d: Mapping[str, Any], cls: type, what: str) -> None:
    """Raise ValueError naming every key of ``d`` that is not a field of ``cls``, with a "did you mean" hint."""
    valid = sorted(f.name for f in dataclasses.fields(cls))
    unknown = sorted(set(d) - set(valid))
    if unknown:
        hints = []
        for k in unknown:
            close = difflib.get_close_matches(k, valid, n=1)
            hints.append(f"{k!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
        raise ValueError(f"unknown {what} key(s): {', '.join(hints)}; valid keys: {', '.join(valid)}")
