"""Fixtures for the upscale tests: small synthetic sweeps (no DEM) with known laws."""
from __future__ import annotations

import pytest

from upscale.spec import SweepSpec


def _synthetic_spec(**overrides) -> SweepSpec:
    """4 stresses x 2 packing branches x 3 replicates of the synthetic power law (noise 2 %)."""
    d = {"name": "synth", "point": "synthetic", "stress": {"min": 1e4, "max": 1e7, "num": 4}, "replicates": 3,
         "packing": [{"kind": "random", "friction": 0.0}, {"kind": "random", "friction": 0.5}],
         "synthetic": {"noise": 0.02}}
    d.update(overrides)
    return SweepSpec.from_mapping(d)


@pytest.fixture
def synthetic_spec():
    """Factory: ``synthetic_spec(**overrides) -> SweepSpec``."""
    return _synthetic_spec


@pytest.fixture
def make_table(tmp_path):
    """Factory: run a synthetic sweep serially into tmp_path and return its loaded table."""
    from upscale.sweep import run_sweep
    from upscale.table import load_table

    counter = iter(range(1000))

    def _make(**overrides):
        out = tmp_path / f"sweep{next(counter)}"
        run_sweep(_synthetic_spec(**overrides), out, executor="serial", progress=False)
        return load_table(out / "table.h5")
    return _make
