"""granetc.continuum: bed-scale heat conduction with dolfinx and an upscaled law K(stress, porosity).

dolfinx, gmsh, petsc4py and mpi4py are imported lazily, inside the functions that need them,
so ``import continuum`` works without FEniCSx. Entry points: ``BedConfig.from_mapping``,
``solve_steady``, ``solve_transient`` and the ``granetc bed`` command.
"""
from .config import (STRESS_MEASURES, BedConfig, BoundaryCondition, Geometry, KMultiplier, Material, Output,
                     PorosityField, SolverSettings, Source, StressField, TimeSettings)
from .fields import janssen_stress, mueller1992_porosity, exponential_porosity, resolve_law, stress_measure
from .solver import SteadyResult, TransientResult, solve_steady, solve_transient

__all__ = [
    "BedConfig", "BoundaryCondition", "Geometry", "KMultiplier", "Material", "Output", "PorosityField",
    "SolverSettings",
    "Source", "StressField", "TimeSettings", "STRESS_MEASURES", "janssen_stress", "mueller1992_porosity",
    "exponential_porosity", "resolve_law", "stress_measure", "SteadyResult", "TransientResult",
    "solve_steady", "solve_transient", "load_config",
]


def load_config(path: str) -> BedConfig:
    """Read a bed scene TOML file (relative paths resolved against its folder)."""
    import os
    import tomllib

    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: invalid TOML: {exc}") from exc
    return BedConfig.from_mapping(data, base_dir=os.path.dirname(os.path.abspath(path)))
