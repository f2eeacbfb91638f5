"""A suddenly heated wall (the hard case of a transient bed): the exact erfc solution of a semi-infinite solid,
and no dip below the initial temperature with the lumped heat-capacity matrix."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from _continuum_helpers import NO_OUTPUT, dirichlet, slab  # noqa: E402

from continuum import BedConfig, Geometry, Material, SolverSettings, TimeSettings, solve_transient  # noqa: E402

pytestmark = pytest.mark.dolfinx
T_END = 0.01  # penetration depth 4 sqrt(alpha t) = 0.4 of the 1 m slab: the far end stays at the initial 0 K


def _erfc_error(res) -> float:
    """max |T - erfc(x / (2 sqrt(alpha t)))| at the dofs (alpha = k / (rho c) = 1 m^2/s)."""
    V = res.temperature.function_space
    x = V.tabulate_dof_coordinates()[:, 0]
    exact = np.array([math.erfc(xi / (2.0 * math.sqrt(T_END))) for xi in x])
    return float(np.max(np.abs(res.temperature.x.array - exact)))


def _slab_run(mass: str, n: int = 50, steps: int = 400):
    cfg = slab(n, bcs=[dirichlet("xmin", 1.0)],
               time=TimeSettings(dt=T_END / steps, t_end=T_END, initial_temperature=0.0, mass=mass))
    return solve_transient(cfg, write=False)


def test_lumped_mass_never_dips_below_the_initial_temperature_and_matches_erfc():
    lumped, consistent = _slab_run("lumped"), _slab_run("consistent")
    assert lumped.summary["mass"] == "lumped" and consistent.summary["mass"] == "consistent"
    # the consistent matrix undershoots at a step when dt < h^2 rho c / (6 k) (1-D: 6.7e-5 s here, dt = 2.5e-5 s)
    assert min(consistent.history["min_T"]) < -1e-3
    assert min(lumped.history["min_T"]) >= -1e-12
    assert max(lumped.history["max_T"]) <= 1.0 + 1e-12
    # both near erfc (backward Euler: first order in dt; h = 0.02 m against a 0.2 m diffusion length)
    for res in (lumped, consistent):
        assert _erfc_error(res) < 0.02, _erfc_error(res)
        assert res.summary["energy_balance_error"] < 1e-8


def test_erfc_error_falls_with_the_time_step():
    errs = [_erfc_error(_slab_run("lumped", n=400, steps=s)) for s in (25, 50, 100)]
    assert errs[0] > errs[1] > errs[2], errs
    order = math.log(errs[0] / errs[2]) / math.log(4.0)
    assert 0.7 < order < 1.3, (errs, order)  # backward Euler: first order in dt


def test_a_box_bed_heated_at_one_face_stays_within_its_bounds():
    """The same step on a 3-D tetrahedral box (auto = lumped for P1): no new extremum anywhere."""
    cfg = BedConfig(geometry=Geometry(kind="box", lower=(0, 0, 0), upper=(1, 0.1, 0.1), cells=(60, 3, 3)),
                    material=Material(law={"form": "constant", "k": 1.0}, density=1.0, heat_capacity=1.0),
                    bcs=(dirichlet("xmin", 1.0),), solver=SolverSettings(degree=1), output=NO_OUTPUT,
                    time=TimeSettings(dt=T_END / 50, t_end=T_END, initial_temperature=0.0))
    res = solve_transient(cfg, write=False)
    assert res.summary["mass"] == "lumped"
    assert min(res.history["min_T"]) >= -1e-12
    assert max(res.history["max_T"]) <= 1.0 + 1e-12
    assert _erfc_error(res) < 0.05
    assert res.summary["energy_balance_error"] < 1e-8


def test_lumped_mass_needs_degree_one():
    with pytest.raises(ValueError, match="needs solver.degree = 1"):
        slab(10, degree=2, bcs=[dirichlet("xmin", 1.0)], time=TimeSettings(mass="lumped"))
    with pytest.raises(ValueError, match="time.mass"):
        TimeSettings(mass="diagonal")
