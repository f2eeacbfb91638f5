"""Writing results: the app layer's one JSON plainifier and its atomic writers (over ``dem.io.atomic_write``)."""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from dem.io import atomic_write

__all__ = ["plain", "write_json", "write_text", "atomic_write", "save_figure", "check_writable"]


def plain(x: Any) -> Any:
    """JSON-able copy of ``x``: numpy scalars/arrays, dataclasses, sets, paths; non-finite floats -> None."""
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer, int)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, (frozenset, set)):
        return sorted(plain(v) for v in x)
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return plain(dataclasses.asdict(x))
    if isinstance(x, Path):
        return str(x)
    return x


def write_text(path: Path, text: str) -> Path:
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def write_json(path: Path, data: Any) -> Path:
    """``data`` (plainified) as indented JSON with sorted keys, written atomically."""
    return write_text(path, json.dumps(plain(data), indent=2, sort_keys=True) + "\n")


def save_figure(fig, path: Path, dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically (PNG from the suffix) and close it."""
    import matplotlib.pyplot as plt

    try:
        return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".")))
    finally:
        plt.close(fig)


def check_writable(path: Path | str, directory: bool = False) -> None:
    """Refuse, before anything runs, an output that cannot be written: the nearest existing directory of
    the output must be a writable directory. Creates nothing."""
    import os

    p = Path(path).absolute()
    d = p if directory else p.parent
    while not d.exists():
        d = d.parent
    try:
        if not d.is_dir():
            raise NotADirectoryError(20, "not a directory")
        if not os.access(d, os.W_OK | os.X_OK):
            raise PermissionError(13, "permission denied")
    except OSError as exc:
        raise ValueError(f"cannot write {'into ' if directory else ''}{str(p)!r}: {exc.strerror or exc}; "
                         "choose another output location") from None
