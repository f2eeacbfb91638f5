"""Analytic and manufactured solutions for the bed solver (exactness, convergence, energy balance)."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from _continuum_helpers import NO_OUTPUT, dirichlet, l2_error, rate, slab  # noqa: E402

from continuum import (BedConfig, BoundaryCondition, Geometry, Material, PorosityField, SolverSettings,  # noqa: E402
                       Source, StressField, TimeSettings, solve_steady, solve_transient)

pytestmark = pytest.mark.dolfinx
EPS = math.sqrt(np.finfo(float).eps)


class PowerLaw:
    """Analytic test law: K = k0 (s/s0)^n ((1 - phi)/(1 - phi0)) diag(1, 1, anis) (W/(m K))."""

    def __init__(self, k0=0.5, s0=1e3, n=0.3, phi0=0.4, anis=2.0, phi_max=0.9):
        self.k0, self.s0, self.n, self.phi0, self.anis, self.phi_max = k0, s0, n, phi0, anis, phi_max

    def k_scalar(self, s, phi):
        s, phi = np.asarray(s, float), np.asarray(phi, float)
        return self.k0 * (np.maximum(s, 1.0) / self.s0) ** self.n * (1 - phi) / (1 - self.phi0)

    def K(self, s, phi):
        return self.k_scalar(s, phi)[..., None, None] * np.diag([1.0, 1.0, self.anis])

    def k(self, s, phi):
        return np.trace(self.K(s, phi), axis1=-2, axis2=-1) / 3

    @property
    def validity(self):
        return {"stress": (0.0, 1e6), "porosity": (0.2, self.phi_max)}

    def to_dict(self):
        return {"form": "test_power", "k0": self.k0}


def test_slab_linear_exact_and_flows():
    k = 2.0
    res = solve_steady(slab(5, k=k, bcs=[dirichlet("xmin", 300.0), dirichlet("xmax", 400.0)]), write=False)
    T = res.temperature
    x = T.function_space.tabulate_dof_coordinates()[:, 0]
    assert np.max(np.abs(T.x.array - (300.0 + 100.0 * x))) < EPS * 400
    flows = res.summary["heat_flow_W"]
    # q = -k dT/dx = -200 W/m^2: leaves through x = 0 (+200 W per m^2 of slab), enters at x = 1
    assert flows["xmin"] == pytest.approx(200.0, rel=1e-9)
    assert flows["xmax"] == pytest.approx(-200.0, rel=1e-9)
    assert res.summary["energy_balance_error"] < 1e-9


def test_slab_source_p2_exact_p1_rate():
    k, Q = 1.5, 1.0e3
    exact = lambda x: Q * x[0] * (1 - x[0]) / (2 * k)  # noqa: E731
    bcs = [dirichlet("xmin", 0.0), dirichlet("xmax", 0.0)]
    res2 = solve_steady(slab(4, k=k, degree=2, bcs=bcs, source=Q), write=False)
    assert l2_error(res2.temperature, exact) < EPS * Q / (8 * k)
    assert res2.summary["max_T"] == pytest.approx(Q / (8 * k), rel=1e-10)
    errs, hs = [], []
    for n in (4, 8, 16, 32):
        errs.append(l2_error(solve_steady(slab(n, k=k, bcs=bcs, source=Q), write=False).temperature, exact))
        hs.append(1.0 / n)
    r = rate(errs, hs)
    assert np.all(np.abs(r - 2.0) < 0.1), r
    # each wall takes half the generated heat Q L
    res = solve_steady(slab(16, k=k, bcs=bcs, source=Q), write=False)
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(Q / 2, rel=1e-9)
    assert res.summary["source_W"] == pytest.approx(Q, rel=1e-12)


def test_slab_source_expression_rate():
    # -T'' = pi^2 sin(pi x) -> T = sin(pi x): a non-polynomial MMS, P1 converges at order 2 in L2
    exact = lambda x: __import__("ufl").sin(math.pi * x[0])  # noqa: E731
    errs, hs = [], []
    for n in (8, 16, 32):
        cfg = slab(n, bcs=[dirichlet("xmin", 0.0), dirichlet("xmax", 0.0)], source="pi**2*sin(pi*x)")
        errs.append(l2_error(solve_steady(cfg, write=False).temperature, exact))
        hs.append(1.0 / n)
    assert np.all(np.abs(rate(errs, hs) - 2.0) < 0.15)


def test_robin_slab_closed_form():
    k, h, T0, Ta, L = 3.0, 25.0, 400.0, 300.0, 0.2
    s = -h * (T0 - Ta) / (k + h * L)  # K/m
    cfg = slab(3, k=k, length=L, bcs=[dirichlet("xmin", T0),
                                      BoundaryCondition(tag="xmax", kind="robin", h=h, ambient=Ta)])
    res = solve_steady(cfg, write=False)
    x = res.temperature.function_space.tabulate_dof_coordinates()[:, 0]
    assert np.max(np.abs(res.temperature.x.array - (T0 + s * x))) < EPS * T0
    q = -k * s
    assert res.summary["heat_flow_W"]["xmax"] == pytest.approx(q, rel=1e-9)
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(-q, rel=1e-9)


def test_neumann_slab():
    # heat enters at x = 1 (outward flux -q0), leaves at the cold wall: T = Tw + q0 x / k
    k, q0, Tw = 0.8, 40.0, 290.0
    cfg = slab(4, k=k, bcs=[dirichlet("xmin", Tw), BoundaryCondition(tag="xmax", kind="neumann", flux=-q0)])
    res = solve_steady(cfg, write=False)
    assert res.summary["max_T"] == pytest.approx(Tw + q0 / k, rel=1e-12)
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(q0, rel=1e-9)


def test_anisotropic_box_rotated_linear_exact():
    a, b = 0.6, -0.4
    Rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    Rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
    R = Rz @ Rx
    K = R @ np.diag([1.0, 5.0, 0.2]) @ R.T
    expr = "1 + x - 2*y + 0.5*z"
    cfg = BedConfig(geometry=Geometry(kind="box", lower=(0, 0, 0), upper=(1, 0.5, 0.8), cells=(3, 3, 3)),
                    material=Material(law={"form": "constant", "tensor": K.tolist()}),
                    bcs=tuple(dirichlet(t, expr) for t in ("xmin", "xmax", "ymin", "ymax", "bottom", "top")),
                    output=NO_OUTPUT)
    res = solve_steady(cfg, write=False)
    xyz = res.temperature.function_space.tabulate_dof_coordinates()
    assert np.max(np.abs(res.temperature.x.array - (1 + xyz[:, 0] - 2 * xyz[:, 1] + 0.5 * xyz[:, 2]))) < 1e-9
    Kf = res.conductivity.x.array.reshape(-1, 3, 3)
    assert np.allclose(Kf, K, rtol=0, atol=1e-14)
    assert res.summary["energy_balance_error"] < 1e-8
    assert abs(sum(res.summary["heat_flow_W"].values())) < 1e-8


def test_cylinder_wall_temperature_uniform_source():
    R, H, k, Q, Tw = 0.05, 0.04, 0.4, 2.0e4, 350.0
    cfg = BedConfig(geometry=Geometry(kind="cylinder", radius=R, height=H, mesh_size=R / 4),
                    material=Material(law={"form": "constant", "k": k}),
                    bcs=(dirichlet("wall", Tw),), source=Source(value=Q),
                    solver=SolverSettings(degree=2), output=NO_OUTPUT)
    res = solve_steady(cfg, write=False)
    rise = Q * R**2 / (4 * k)
    xyz = res.temperature.function_space.tabulate_dof_coordinates()
    r2 = xyz[:, 0] ** 2 + xyz[:, 1] ** 2
    exact = Tw + Q * (R**2 - r2) / (4 * k)
    # the inscribed polygonal wall shrinks the tube by O(h^2): a few per cent of the rise
    assert np.max(np.abs(res.temperature.x.array - exact)) < 0.04 * rise
    assert res.summary["max_T"] == pytest.approx(Tw + rise, rel=0.04 * rise / (Tw + rise))
    flows = res.summary["heat_flow_W"]
    assert set(flows) == {"bottom", "top", "wall"}
    assert flows["top"] == 0.0 and flows["bottom"] == 0.0
    assert flows["wall"] == pytest.approx(Q * math.pi * R**2 * H, rel=0.03)  # mesh volume < tube volume
    assert flows["wall"] == pytest.approx(res.summary["source_W"], rel=1e-9)
    assert res.summary["energy_balance_error"] < 1e-6
    assert res.summary["solver"]["relative_residual"] < 1e-10


def test_energy_balance_field_law_robin_source():
    law = PowerLaw(phi_max=0.405)
    cfg = BedConfig(
        geometry=Geometry(kind="box", lower=(0, 0, 0), upper=(0.1, 0.1, 0.2), cells=(4, 4, 6)),
        material=Material(law=law),
        stress=StressField(kind="janssen", bulk_density=1500, wall_friction=0.35, lateral_ratio=0.45, surcharge=500),
        porosity=PorosityField(kind="exponential", bulk=0.4, particle_diameter=0.01),
        bcs=(dirichlet("bottom", 300.0), BoundaryCondition(tag="top", kind="robin", h=20.0, ambient=280.0),
             BoundaryCondition(tag="xmin", kind="neumann", flux=-300.0)),
        source=Source(expression="1e4*exp(-z/0.1)"), output=NO_OUTPUT)
    res = solve_steady(cfg, write=False)
    s = res.summary
    assert s["energy_balance_error"] < 1e-6
    assert s["heat_flow_W"]["xmin"] == pytest.approx(-300.0 * 0.1 * 0.2, rel=1e-12)
    assert s["heat_flow_W"]["ymax"] == 0.0
    total = sum(s["heat_flow_W"].values())
    assert total == pytest.approx(s["source_W"], rel=1e-6)
    # porosity near the side walls lies above the law's validity (0.2, 0.405): reported, not hidden
    assert s["porosity_range"][0] == pytest.approx(0.4, abs=1e-3) and s["porosity_range"][1] > 0.405
    assert 0.0 < s["outside_validity_fraction"] < 1.0


def test_conductivity_field_matches_law_at_midpoints():
    """K in DG0 equals law.K(mean Janssen stress, porosity) at the cell midpoints."""
    from dolfinx import mesh as dmesh

    from continuum.fields import GeometryInfo, janssen_stress, mueller1992_porosity
    from continuum.geometry import build_mesh
    from continuum.solver import conductivity_field

    law = PowerLaw()
    R, H = 0.05, 0.1
    for measure in ("mean", "vertical"):
        cfg = BedConfig(geometry=Geometry(kind="cylinder", radius=R, height=H, mesh_size=0.02),
                        material=Material(law=law),
                        stress=StressField(kind="janssen", bulk_density=1600, wall_friction=0.3, lateral_ratio=0.4,
                                           surcharge=2000.0, measure=measure),
                        porosity=PorosityField(kind="mueller1992", particle_diameter=0.008), output=NO_OUTPUT)
        md = build_mesh(cfg.geometry)
        Kf, info = conductivity_field(md, cfg, law)
        tdim = md.mesh.topology.dim
        nloc = md.mesh.topology.index_map(tdim).size_local
        mid = dmesh.compute_midpoints(md.mesh, tdim, np.arange(nloc, dtype=np.int32))
        sv, sh = janssen_stress(H - mid[:, 2], bulk_density=1600, gravity=9.81, wall_friction=0.3,
                                lateral_ratio=0.4, hydraulic_radius=R / 2, surcharge=2000.0)
        s = (sv + 2 * sh) / 3 if measure == "mean" else sv
        phi = mueller1992_porosity(R - np.hypot(mid[:, 0], mid[:, 1]), 2 * R, 0.008)
        from continuum._compat import dofmap_cells

        dofs = dofmap_cells(Kf.function_space)[:nloc, 0]
        got = Kf.x.array.reshape(-1, 3, 3)[dofs]
        assert np.allclose(got, law.K(s, phi), rtol=1e-12, atol=0)
        assert info["stress_range"][0] >= 2000.0 * 0.4 - 1e-9
        assert isinstance(md.info, GeometryInfo)


def _decay(scheme: str, n_steps: int) -> tuple[float, float]:
    t_end = 0.1
    cfg = slab(48, degree=2, bcs=[dirichlet("xmin", 0.0), dirichlet("xmax", 0.0)],
               time=TimeSettings(dt=t_end / n_steps, t_end=t_end, scheme=scheme, initial_temperature="sin(pi*x)"))
    res = solve_transient(cfg, write=False)
    exact = math.exp(-math.pi**2 * t_end)  # first Fourier mode, k = rho c = 1, L = 1
    return abs(res.history["max_T"][-1] - exact), res.summary["energy_balance_error"]


@pytest.mark.parametrize("scheme,order", [("backward_euler", 1.0), ("crank_nicolson", 2.0)])
def test_transient_first_fourier_mode_order(scheme, order):
    errs, bal = [], []
    for n in (5, 10, 20):
        e, b = _decay(scheme, n)
        errs.append(e)
        bal.append(b)
    r = rate(errs, [1 / 5, 1 / 10, 1 / 20])
    assert np.all(np.abs(r - order) < 0.15), r
    assert max(bal) < 1e-6


def test_law_file_from_upscale(tmp_path):
    """A law file saved by upscale (``law.save``) feeds the solver through ``upscale.laws.load_law``."""
    import upscale.laws as laws

    path = tmp_path / "law.json"
    laws.ConstantLaw(np.diag([2.0, 2.0, 2.0])).save(path)
    cfg = slab(3, bcs=[dirichlet("xmin", 300.0), dirichlet("xmax", 310.0)])
    cfg = cfg.replace(material=Material(law=str(path)))
    res = solve_steady(cfg, write=False)
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(2.0 * 10.0, rel=1e-9)
    assert res.summary["law"]["form"] == "constant"


@pytest.mark.parametrize("pc,max_it,fallback", [("gamg", 2000, False), ("jacobi", 1, True), ("lu", 1, False)])
def test_preconditioners_and_direct_fallback(pc, max_it, fallback):
    k, Q = 1.0, 100.0
    cfg = slab(16, k=k, bcs=[dirichlet("xmin", 0.0), dirichlet("xmax", 0.0)], source=Q)
    cfg = cfg.replace(solver=SolverSettings(pc=pc, max_iterations=max_it))
    s = solve_steady(cfg, write=False).summary
    assert s["solver"]["fallback_used"] is fallback
    assert s["max_T"] == pytest.approx(Q / (8 * k), rel=1e-9)  # P1 is nodally exact in 1-D
    assert s["solver"]["relative_residual"] < 1e-10


def test_clamp_to_validity_clips_before_the_law():
    """Porosity above the law's range is clipped to its upper bound when asked (k then uses 0.405)."""
    law = PowerLaw(phi_max=0.405)

    class Strict(PowerLaw):
        def K(self, s, phi):
            if np.any(np.asarray(phi) > self.phi_max):
                raise ValueError("porosity outside the law's range")
            return super().K(s, phi)

    base = BedConfig(geometry=Geometry(kind="interval", lower=(0.0,), upper=(1.0,), cells=(4,)),
                     stress=StressField(kind="uniform", value=1e3), porosity=PorosityField(kind="uniform", value=0.5),
                     bcs=(dirichlet("xmin", 300.0), dirichlet("xmax", 301.0)), output=NO_OUTPUT)
    strict = Strict(phi_max=0.405)
    with pytest.raises(ValueError, match="outside the law's range"):
        solve_steady(base.replace(material=Material(law=strict)), write=False)
    res = solve_steady(base.replace(material=Material(law=strict, clamp_to_validity=True)), write=False)
    k_clipped = float(law.k_scalar(1e3, 0.405))
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(k_clipped * 1.0, rel=1e-9)
    assert res.summary["outside_validity_fraction"] == 1.0 and res.summary["clamped_to_validity"]


def test_upscale_power_law_inline_table():
    """The real upscale PowerLaw, given inline as its to_dict() table, k = C sigma^m A."""
    import upscale.laws as laws

    C, m, sigma = 0.02, 0.3, 5e4
    table = {"form": "power", "params": [{"label": "b0", "porosity": 0.4, "porosity_range": [0.35, 0.45], "C": C,
                                          "m": m, "A": [1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
                                          "stress_range": [1e3, 1e6]}]}
    law = laws.law_from_dict(table)
    k = float(law.k(sigma, 0.4))
    cfg = slab(4, bcs=[dirichlet("xmin", 300.0), dirichlet("xmax", 310.0)])
    cfg = cfg.replace(material=Material(law=table), stress=StressField(kind="uniform", value=sigma))
    res = solve_steady(cfg, write=False)
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(10.0 * k, rel=1e-9)
    assert k == pytest.approx(C * sigma**m, rel=1e-12)  # A = identity: k = C sigma^m


def test_energy_balance_in_equilibrium_uses_natural_scale():
    """No source and equal wall temperatures: every flow is ~0 and the error stays small (not 1)."""
    s = solve_steady(slab(6, bcs=[dirichlet("xmin", 350.0), dirichlet("xmax", 350.0)]), write=False).summary
    assert s["max_T"] == pytest.approx(350.0, rel=1e-12)
    assert s["energy_balance_error"] < 1e-6
    assert abs(s["energy_imbalance_W"]) < 1e-8


def test_cylinder_p1_convergence_rate():
    """Tube with wall temperature and uniform source: P1 L2 error vs T_w + Q(R^2 - r^2)/(4k) at rate ~2."""
    R, H, k, Q, Tw = 0.05, 0.02, 0.4, 2.0e4, 350.0
    errs, hs = [], []
    for h in (R / 4, R / 8, R / 16):
        cfg = BedConfig(geometry=Geometry(kind="cylinder", radius=R, height=H, mesh_size=h),
                        material=Material(law={"form": "constant", "k": k}), bcs=(dirichlet("wall", Tw),),
                        source=Source(value=Q), output=NO_OUTPUT)
        res = solve_steady(cfg, write=False)
        errs.append(l2_error(res.temperature, lambda x: Tw + Q * (R**2 - x[0] ** 2 - x[1] ** 2) / (4 * k)))
        hs.append(h)
        assert res.summary["energy_balance_error"] < 1e-6
    r = rate(errs, hs)
    print("cylinder P1 L2 rates", r)
    assert abs(r[-1] - 2.0) < 0.3 and r[-1] > r[0] - 0.1, r  # unstructured meshes: asymptotic rate at the end


def test_clamp_uses_the_laws_own_clip():
    """A law with clip() (stress-dependent validity band) is clipped by itself, not by validity boxes."""
    calls = []

    class Banded(PowerLaw):
        def clip(self, s, phi):
            calls.append(True)
            return np.asarray(s), np.minimum(np.asarray(phi), 0.3)

    law = PowerLaw(phi_max=0.3)
    cfg = BedConfig(geometry=Geometry(kind="interval", lower=(0.0,), upper=(1.0,), cells=(4,)),
                    stress=StressField(kind="uniform", value=1e3), porosity=PorosityField(kind="uniform", value=0.5),
                    bcs=(dirichlet("xmin", 300.0), dirichlet("xmax", 301.0)), output=NO_OUTPUT,
                    material=Material(law=Banded(phi_max=0.9), clamp_to_validity=True))
    res = solve_steady(cfg, write=False)
    assert calls
    assert res.summary["heat_flow_W"]["xmin"] == pytest.approx(float(law.k_scalar(1e3, 0.3)), rel=1e-9)


def test_clamp_porosity_only_extrapolates_in_stress():
    """clamp_to_validity = "porosity": the porosity is clipped, the stress passes through (the law extrapolates
    sigma^n below its range); True clips both; a wrong value is a one-line error."""
    class Ranged(PowerLaw):
        @property
        def validity(self):
            return {"stress": (1e3, 1e6), "porosity": (0.2, self.phi_max)}

    law = Ranged(phi_max=0.405)
    base = BedConfig(geometry=Geometry(kind="interval", lower=(0.0,), upper=(1.0,), cells=(4,)),
                     stress=StressField(kind="uniform", value=100.0), porosity=PorosityField(kind="uniform", value=0.5),
                     bcs=(dirichlet("xmin", 300.0), dirichlet("xmax", 301.0)), output=NO_OUTPUT)
    both = solve_steady(base.replace(material=Material(law=law, clamp_to_validity=True)), write=False).summary
    phi = solve_steady(base.replace(material=Material(law=law, clamp_to_validity="porosity")), write=False).summary
    assert both["heat_flow_W"]["xmin"] == pytest.approx(float(law.k_scalar(1e3, 0.405)), rel=1e-9)
    assert phi["heat_flow_W"]["xmin"] == pytest.approx(float(law.k_scalar(100.0, 0.405)), rel=1e-9)
    assert phi["heat_flow_W"]["xmin"] == pytest.approx(both["heat_flow_W"]["xmin"] * 0.1 ** 0.3, rel=1e-9)
    with pytest.raises(ValueError, match="clamp_to_validity must be"):
        Material(law=law, clamp_to_validity="stress")
