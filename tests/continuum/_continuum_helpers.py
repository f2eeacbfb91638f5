"""Helpers for the continuum tests: small configs and the L2 error."""
from __future__ import annotations

import math

import numpy as np
from continuum import BedConfig, BoundaryCondition, Geometry, Material, Output, SolverSettings, Source

NO_OUTPUT = Output(xdmf=False, plots=False, summary=False)


def slab(n: int, *, k: float = 1.0, degree: int = 1, bcs=(), source: float | str = 0.0, length: float = 1.0,
         **kw) -> BedConfig:
    """1-D slab [0, length] (m) with n cells, constant k (W/(m K))."""
    src = Source(value=source) if not isinstance(source, str) else Source(expression=source)
    return BedConfig(geometry=Geometry(kind="interval", lower=(0.0,), upper=(length,), cells=(n,)),
                     material=Material(law={"form": "constant", "k": k}, density=1.0, heat_capacity=1.0),
                     bcs=tuple(bcs), source=src, solver=SolverSettings(degree=degree), output=NO_OUTPUT, **kw)


def l2_error(T, exact) -> float:
    """sqrt(int (T - exact)^2 dx); ``exact(x)`` builds a UFL expression of SpatialCoordinate x."""
    import ufl
    from dolfinx import fem
    from mpi4py import MPI

    msh = T.function_space.mesh
    x = ufl.SpatialCoordinate(msh)
    e = fem.form((T - exact(x)) ** 2 * ufl.dx(metadata={"quadrature_degree": 8}))
    return math.sqrt(msh.comm.allreduce(fem.assemble_scalar(e), op=MPI.SUM))


def rate(errors: list[float], hs: list[float]) -> np.ndarray:
    """Observed convergence orders between consecutive refinements."""
    e, h = np.asarray(errors), np.asarray(hs)
    return np.log(e[1:] / e[:-1]) / np.log(h[1:] / h[:-1])


def dirichlet(tag: str, T) -> BoundaryCondition:
    return BoundaryCondition(tag=tag, kind="dirichlet", temperature=T)
