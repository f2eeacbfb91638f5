"""Version gates and capability markers shared by the tests (FESTIM-style ``test/markers.py``)."""
from __future__ import annotations

import shutil

import pytest


def _dolfinx_version() -> tuple[int, int]:
    try:
        import dolfinx
    except ImportError:
        return (0, 0)
    major, minor = dolfinx.__version__.split(".")[:2]
    return int(major), int(minor)


DOLFINX_VERSION = _dolfinx_version()

requires_dolfinx_05 = pytest.mark.skipif(DOLFINX_VERSION < (0, 5), reason="needs dolfinx >= 0.5")
requires_dolfinx_09 = pytest.mark.skipif(DOLFINX_VERSION < (0, 9), reason="needs dolfinx >= 0.9")
only_dolfinx_05 = pytest.mark.skipif(DOLFINX_VERSION[:2] != (0, 5), reason="dolfinx 0.5-only API")
requires_mpirun = pytest.mark.skipif(shutil.which("mpirun") is None, reason="needs mpirun on PATH")
