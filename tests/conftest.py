"""Shared fixtures and helpers for all test packages."""
from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
