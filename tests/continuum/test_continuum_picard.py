"""Laws of temperature make the bed problem nonlinear: the Picard iteration against exact answers.

The exact check: a 1-D slab with k(T) = k0 (1 + beta (T - T0)) between Dirichlet ends. The
Kirchhoff transform u(T) = int_T0^T k(s)/k0 ds = (T - T0) + beta/2 (T - T0)^2 satisfies u'' = 0,
so u is linear in x and T(x) = T0 + (sqrt(1 + 2 beta u(x)) - 1)/beta, with the heat flux
-k T' = -k0 u' uniform.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from _continuum_helpers import NO_OUTPUT, dirichlet, l2_error, rate, slab  # noqa: E402

from continuum import (BedConfig, Geometry, Material, SolverSettings, StressField,  # noqa: E402
                       TimeSettings, solve_steady, solve_transient)
from continuum.config import GasField, PorosityField  # noqa: E402
from continuum.solver import PicardError  # noqa: E402

pytestmark = pytest.mark.dolfinx

TA, TB, T0 = 300.0, 700.0, 300.0


class LinearTLaw:
    """k(T) = k0 (1 + beta (T - T0)) I (W/(m K)), a law of temperature."""

    variables = ("stress", "porosity", "temperature")

    def __init__(self, k0=2.0, beta=2e-3):
        self.k0, self.beta = k0, beta

    def K(self, stress, porosity, temperature):
        k = self.k0 * (1.0 + self.beta * (np.asarray(temperature, float) - T0))
        return k[..., None, None] * np.eye(3)

    @property
    def validity(self):
        return {"stress": (0.0, np.inf), "porosity": (0.0, 1.0), "temperature": (1.0, 1e4)}


def _u(T, beta):
    return (T - T0) + 0.5 * beta * (T - T0) ** 2


def exact_T(x, beta):
    """The Kirchhoff solution on [0, 1] with T(0) = TA, T(1) = TB (numpy or UFL x)."""
    ua, ub = _u(TA, beta), _u(TB, beta)
    u = ua + (ub - ua) * x
    if isinstance(u, np.ndarray):
        return T0 + (np.sqrt(1.0 + 2.0 * beta * u) - 1.0) / beta
    import ufl

    return T0 + (ufl.sqrt(1.0 + 2.0 * beta * u) - 1.0) / beta


def _slab(n, law, **solver):
    cfg = slab(n, bcs=[dirichlet("xmin", TA), dirichlet("xmax", TB)])
    return cfg.replace(material=Material(law=law, density=1.0, heat_capacity=1.0),
                       solver=SolverSettings(picard_tol=solver.pop("picard_tol", 1e-11), **solver))


def test_picard_matches_kirchhoff_profile_with_second_order_convergence():
    law = LinearTLaw()
    errs, hs = [], []
    for n in (8, 16, 32):
        res = solve_steady(_slab(n, law), write=False)
        pc = res.summary["picard"]
        assert pc["nonlinear"] and pc["converged"] and pc["final_change"] < 1e-11
        # a contraction: every change smaller than the one before, and few iterations
        assert all(b < a for a, b in zip(pc["changes"], pc["changes"][1:])) and pc["iterations"] <= 20
        errs.append(l2_error(res.temperature, lambda x: exact_T(x[0], law.beta)))
        q_exact = law.k0 * (_u(TB, law.beta) - _u(TA, law.beta))  # leaves through x = 0 (W per m^2)
        # P1 with DG0 K(T at the midpoint): for a k linear in T the cell flux k(T_mid) (T_i+1 - T_i)/h
        # is exactly k0 (u(T_i+1) - u(T_i))/h, so the discrete u is linear: the nodal values and the
        # flux are the exact ones (to the Picard/solver tolerance); the L2 error is P1 interpolation's
        assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(q_exact, rel=1e-9)
        x = res.temperature.function_space.tabulate_dof_coordinates()[:, 0]
        assert np.max(np.abs(res.temperature.x.array - exact_T(x, law.beta))) < 1e-8
        hs.append(1.0 / n)
        assert res.summary["temperature_range"][0] >= TA - 1e-9 and res.summary["temperature_range"][1] <= TB + 1e-9
    r = rate(errs, hs)
    assert np.all((r > 1.8) & (r < 2.2)), (errs, r)
    assert errs[-1] < 0.05  # K, on a 400 K span
    # the linear answer (k at T0 everywhere) is far off: the check sees the nonlinearity
    lin = solve_steady(_slab(32, {"form": "constant", "k": law.k0}), write=False)
    x = lin.temperature.function_space.tabulate_dof_coordinates()[:, 0]
    assert np.max(np.abs(lin.temperature.x.array - exact_T(x, law.beta))) > 20.0


class ExpTLaw:
    """k(T) = k0 exp(gamma (T - T0)) I: Kirchhoff u = (exp(gamma (T - T0)) - 1)/gamma, T = T0 + ln(1 + gamma u)/gamma."""

    variables = ("stress", "porosity", "temperature")

    def __init__(self, k0=1.0, gamma=2e-3):
        self.k0, self.gamma = k0, gamma

    def K(self, stress, porosity, temperature):
        return (self.k0 * np.exp(self.gamma * (np.asarray(temperature, float) - T0)))[..., None, None] * np.eye(3)

    def exact(self, x):
        g = self.gamma
        ua, ub = np.expm1(g * (TA - T0)) / g, np.expm1(g * (TB - T0)) / g
        return T0 + np.log1p(g * (ua + (ub - ua) * x)) / g


@pytest.mark.parametrize("space", ["DG0", "DG1"])
def test_picard_nodal_error_converges_at_second_order_for_a_nonlinear_k(space):
    # k not linear in T: K at the midpoints (DG0) or nodes (DG1) no longer integrates k exactly,
    # the nodal values carry a discretisation error, and it falls as h^2
    law = ExpTLaw()
    errs, hs = [], []
    for n in (8, 16, 32):
        cfg = _slab(n, law)
        cfg = cfg.replace(material=Material(law=law, density=1.0, heat_capacity=1.0, conductivity_space=space))
        res = solve_steady(cfg, write=False)
        assert res.summary["picard"]["converged"]
        x = res.temperature.function_space.tabulate_dof_coordinates()[:, 0]
        errs.append(np.max(np.abs(res.temperature.x.array - law.exact(x))))
        hs.append(1.0 / n)
    r = rate(errs, hs)
    assert errs[0] > 1e-3 and errs[-1] < 0.1 and np.all((r > 1.8) & (r < 2.2)), (errs, r)


def test_constant_law_is_one_linear_solve_and_temperature_independent_law_identical():
    ref = solve_steady(_slab(16, {"form": "constant", "k": 2.0}), write=False)
    pc = ref.summary["picard"]
    assert pc == {**pc, "nonlinear": False, "iterations": 1, "converged": True, "linear_solves": 1}
    # a law of temperature that does not change with T: one step to the answer, a second to see it
    res = solve_steady(_slab(16, LinearTLaw(beta=0.0)), write=False)
    pc = res.summary["picard"]
    assert pc["nonlinear"] and pc["iterations"] == 2 and pc["final_change"] == 0.0
    assert np.allclose(res.temperature.x.array, ref.temperature.x.array, rtol=1e-13, atol=0.0)


def test_picard_not_converging_is_an_error_naming_the_settings():
    with pytest.raises(PicardError, match=r"did not converge.*after 2 iterations.*picard_max_iter"):
        solve_steady(_slab(8, LinearTLaw(), picard_max_iter=2), write=False)
    with pytest.raises(ValueError, match="picard_max_iter must be an integer >= 1"):
        SolverSettings(picard_max_iter=0)


def test_transient_picard_reaches_the_steady_kirchhoff_solution():
    law = LinearTLaw()
    cfg = _slab(16, law).replace(time=TimeSettings(dt=1e3, t_end=1e4, initial_temperature=TA))
    res = solve_transient(cfg, write=False)
    steady = solve_steady(_slab(16, law), write=False)
    # rho c = 1, L = 1, k ~ 2: t = 1e4 s is thousands of diffusion times: steady state to solver precision
    assert np.allclose(res.temperature.x.array, steady.temperature.x.array, rtol=1e-9, atol=0.0)
    pc = res.summary["picard"]
    assert pc["nonlinear"] and pc["converged"] and pc["iterations_per_step_max"] >= 3


def _synthetic_law(tmp_path, **axes):
    """An interp law fitted to a synthetic sweep (exact, noise-free; see upscale.synthetic)."""
    from upscale.laws import fit_law
    from upscale.spec import SweepSpec
    from upscale.sweep import run_sweep
    from upscale.table import load_table

    spec = SweepSpec.from_mapping({"name": "t", "point": "synthetic", "stress": [1e3, 1e4, 1e5], "replicates": 1,
                                   "synthetic": {"temperature_exponent": 1.0, "C": 0.2}, **axes})
    run_sweep(spec, tmp_path / "sw", executor="serial", progress=False)
    return fit_law(load_table(tmp_path / "sw"), "interp"), spec


def test_interp_law_of_temperature_from_a_sweep_gives_the_kirchhoff_profile(tmp_path):
    # synthetic k = C sigma^(1/3) T/300: linear in T, so linear interpolation across T nodes is exact,
    # and k(T) = k0 (1 + (T - 300)/300) with k0 = C sigma^(1/3)
    law, _ = _synthetic_law(tmp_path, temperature=[300.0, 500.0, 700.0])
    assert law.variables == ("stress", "porosity", "temperature")
    k0 = 0.2 * 1e4 ** (1.0 / 3.0)
    phi = float(law.validity["porosity"][0])
    cfg = _slab(32, law).replace(stress=StressField(kind="uniform", value=1e4),
                                 porosity=PorosityField(kind="uniform", value=phi))
    res = solve_steady(cfg, write=False)
    ref = solve_steady(_slab(32, LinearTLaw(k0=k0, beta=1.0 / 300.0)), write=False)
    assert res.summary["picard"]["converged"]
    assert np.allclose(res.temperature.x.array, ref.temperature.x.array, rtol=1e-10, atol=0.0)
    assert l2_error(res.temperature, lambda x: exact_T(x[0], 1.0 / 300.0)) < 0.05


def test_gas_pressure_field_feeds_the_law(tmp_path):
    from upscale.synthetic import synthetic_k

    law, spec = _synthetic_law(tmp_path, gas_pressure=[1e2, 1e3, 1e4, 1e5])
    assert law.variables == ("stress", "porosity", "gas_pressure")
    phi = float(law.validity["porosity"][0])
    base = _slab(8, law).replace(stress=StressField(kind="uniform", value=1e4),
                                 porosity=PorosityField(kind="uniform", value=phi))
    res = solve_steady(base.replace(gas=GasField(pressure=1e4)), write=False)
    k = synthetic_k(dict(spec.synthetic), 1e4, gas_pressure=1e4)
    assert res.summary["picard"]["nonlinear"] is False
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(k * (TB - TA), rel=1e-10)
    assert res.summary["gas_pressure_range"] == [1e4, 1e4]
    with pytest.raises(ValueError, match=r"depends on the gas pressure.*\[gas\]"):
        solve_steady(base, write=False)
    const = _slab(8, {"form": "constant", "k": 1.0}).replace(gas=GasField(pressure=1e5))
    with pytest.raises(ValueError, match="no gas-pressure axis"):
        solve_steady(const, write=False)
    with pytest.raises(ValueError, match="gas.pressure is required"):
        BedConfig.from_mapping({"gas": {}})
    # a pressure outside the law's nodes is refused like a stress would be
    with pytest.raises(ValueError, match=r"gas_pressure 2e\+06 Pa is outside the validity range"):
        solve_steady(base.replace(gas=GasField(pressure="2e6 + 0*x")), write=False)


def test_geometry_of_slab_helper_is_unit_interval():
    # the exact profiles above assume [0, 1]
    g = slab(4).geometry
    assert isinstance(g, Geometry) and g.lower[0] == 0.0 and g.upper[0] == 1.0 and math.isclose(TB - TA, 400.0)
