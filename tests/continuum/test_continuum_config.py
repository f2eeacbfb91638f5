"""Config dataclasses, fields and law resolution: pure numpy, no dolfinx needed."""
from __future__ import annotations

import math
import os
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from continuum import (BedConfig, BoundaryCondition, Geometry, PorosityField, StressField, janssen_stress,
                       mueller1992_porosity, resolve_law, stress_measure)
from continuum.fields import GeometryInfo, evaluate_expression, exponential_porosity, porosity, stress_pair

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLE = os.path.join(ROOT, "examples", "bed_reactor.toml")


def test_import_does_not_pull_dolfinx():
    code = "import sys, continuum, continuum.config, continuum.fields; print(any(m in sys.modules for m in ('dolfinx','gmsh','petsc4py','mpi4py')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         env=dict(os.environ, PYTHONPATH=ROOT), check=True)
    assert out.stdout.strip() == "False"


def test_example_scene_parses_and_resolves_paths():
    with open(EXAMPLE, "rb") as f:
        data = tomllib.load(f)
    cfg = BedConfig.from_mapping(data, base_dir="/somewhere")
    assert cfg.geometry.kind == "cylinder" and cfg.stress.kind == "janssen"
    assert [bc.tag for bc in cfg.bcs] == ["wall", "top", "bottom"]
    cfg2 = BedConfig.from_mapping(dict(data, material=dict(data["material"], law="law.json")), base_dir="/somewhere")
    assert cfg2.material.law == "/somewhere/law.json"


@pytest.mark.parametrize("table,bad,hint", [("geometry", "radus", "radius"), ("stress", "wall_fricton", "wall_friction"),
                                            ("solver", "rtl", "rtol"), ("porosity", "particle_diam", "particle_diameter")])
def test_unknown_keys_rejected_with_hint(table, bad, hint):
    with pytest.raises(ValueError, match=f"did you mean '{hint}'"):
        BedConfig.from_mapping({table: {bad: 1.0}})


def test_unknown_table_and_kind():
    with pytest.raises(ValueError, match="did you mean 'geometry'"):
        BedConfig.from_mapping({"geometri": {}})
    with pytest.raises(ValueError, match="kind must be 'bed'"):
        BedConfig.from_mapping({"kind": "rve"})


@pytest.mark.parametrize("make,msg", [
    (lambda: Geometry(kind="cilinder"), "did you mean 'cylinder'"),
    (lambda: Geometry(radius=-1.0), "radius must be > 0 m"),
    (lambda: Geometry(kind="box", lower=(0, 0, 0), upper=(1, 0, 1)), "upper must exceed"),
    (lambda: StressField(measure="avg"), "stress.measure must be one of"),
    (lambda: PorosityField(kind="uniform", value=1.2), r"porosity.value must be in \[0, 1\)"),
    (lambda: PorosityField(kind="mueller1992"), "particle_diameter is required"),
    (lambda: BoundaryCondition(tag="top", kind="robin", h=5.0), "robin needs ambient"),
    (lambda: BoundaryCondition(tag="top", kind="dirichlet"), "dirichlet needs temperature"),
    (lambda: BedConfig(bcs=(BoundaryCondition(tag="a", temperature=1.0), BoundaryCondition(tag="a", temperature=2.0))),
     "more than one boundary condition"),
])
def test_validation_messages(make, msg):
    with pytest.raises(ValueError, match=msg):
        make()


def test_janssen_limits_and_formula():
    d = np.array([0.0, 0.1, 1.0, 100.0])
    rho, g, mu, K, rh, q = 1600.0, 9.81, 0.3, 0.4, 0.025, 500.0
    sv, sh = janssen_stress(d, bulk_density=rho, gravity=g, wall_friction=mu, lateral_ratio=K, hydraulic_radius=rh,
                            surcharge=q)
    lam = mu * K / rh
    assert sv[0] == pytest.approx(q)
    assert sv[1] == pytest.approx(rho * g / lam * (1 - math.exp(-lam * 0.1)) + q * math.exp(-lam * 0.1), rel=1e-12)
    assert sv[-1] == pytest.approx(rho * g * rh / (mu * K), rel=1e-12)  # saturation (Janssen's asymptote)
    assert np.allclose(sh, K * sv)
    # dsigma_v/dd = rho g - lam sigma_v (the Janssen ODE), by central differences
    h = 1e-6
    f = lambda x: janssen_stress(np.array([x]), bulk_density=rho, gravity=g, wall_friction=mu, lateral_ratio=K,  # noqa
                                 hydraulic_radius=rh, surcharge=q)[0][0]
    assert (f(0.3 + h) - f(0.3 - h)) / (2 * h) == pytest.approx(rho * g - lam * f(0.3), rel=1e-6)
    sv0, _ = janssen_stress(d, bulk_density=rho, gravity=g, wall_friction=0.0, lateral_ratio=K, hydraulic_radius=rh)
    assert np.allclose(sv0, rho * g * d)  # frictionless: hydrostatic


def test_stress_pair_janssen_uses_geometry_top_and_hydraulic_radius():
    info = GeometryInfo("cylinder", (-0.05, -0.05, 0.0), (0.05, 0.05, 0.2), 0.05, (0.0, 0.0))
    x = np.array([[0.0, 0.01], [0.0, 0.0], [0.2, 0.1]])
    sv, sh = stress_pair(StressField(kind="janssen", surcharge=100.0), x, info)
    ref, _ = janssen_stress(np.array([0.0, 0.1]), bulk_density=1600.0, gravity=9.81, wall_friction=0.3,
                            lateral_ratio=0.4, hydraulic_radius=0.025, surcharge=100.0)
    assert np.allclose(sv, ref) and np.allclose(sh, 0.4 * ref)


def test_stress_measures():
    sv, sh = np.array([3.0, 1.0]), np.array([1.5, 2.0])
    assert np.allclose(stress_measure(sv, sh, "mean"), [2.0, 5.0 / 3.0])
    assert np.allclose(stress_measure(sv, sh, "max"), [3.0, 2.0])
    assert np.allclose(stress_measure(sv, sh, "horizontal"), sh)


def test_mueller1992_values():
    D, d = 0.05, 0.005  # D/d = 10
    phi = mueller1992_porosity(np.array([0.0, 1.0]), D, d)
    assert phi[0] == pytest.approx(1.0)  # J0(0) = 1: the wall is void
    a, b, pb = 8.243 - 12.98 / (10 - 3.156), 0.304 - 0.724 / 10, 0.365 + 0.22 / 10
    from scipy.special import j0

    assert phi[1] == pytest.approx(pb + (1 - pb) * j0(a * 200.0) * math.exp(-b * 200.0), abs=1e-15)
    assert phi[1] == pytest.approx(pb, abs=1e-12)  # deep in the bed: the bulk value
    # first minimum about half a particle diameter from the wall (the known ~0.5 d layering)
    s = np.linspace(0, 2, 2001)
    prof = mueller1992_porosity(s * d, D, d)
    assert 0.2 < s[np.argmin(prof)] < 0.6 and prof.min() < pb
    with pytest.raises(ValueError, match="D/d >= 2.61"):
        mueller1992_porosity(np.zeros(1), 0.01, 0.005)


def test_exponential_and_field_dispatch():
    info = GeometryInfo("box", (0.0, 0.0, 0.0), (1.0, 2.0, 1.0), 0.5, (0.5, 1.0))
    x = np.array([[0.0, 0.5, 0.9], [1.0, 1.0, 1.0], [0.0, 0.0, 0.0]])
    assert np.allclose(info.wall_distance(x), [0.0, 0.5, 0.1])
    phi = porosity(PorosityField(kind="exponential", bulk=0.4, particle_diameter=0.1), x, info)
    assert np.allclose(phi, exponential_porosity(np.array([0.0, 0.5, 0.1]), 0.1, 0.4))
    assert phi[0] == pytest.approx(1.0)
    assert np.allclose(porosity(PorosityField(kind="expression", expression="0.3 + 0.1*x"), x, info), 0.3 + 0.1 * x[0])


def test_expression_sandbox():
    x = np.array([[1.0], [2.0], [3.0]])
    assert evaluate_expression("x + 2*y + z**2 + r", x)[0] == pytest.approx(1 + 4 + 9 + math.sqrt(5))
    with pytest.raises(ValueError, match="not an allowed function"):
        evaluate_expression("__import__('os').getcwd()", x)
    with pytest.raises(ValueError, match="unknown name"):
        evaluate_expression("os + 1", x)


def test_resolve_law_forms(tmp_path):
    from upscale.laws import ConstantLaw

    assert np.allclose(resolve_law({"form": "constant", "k": 1.2}).K(0.0, 0.4), 1.2 * np.eye(3))
    t = np.diag([1.0, 2.0, 3.0])
    assert np.allclose(resolve_law({"form": "constant", "tensor": t.tolist()}).K([1.0, 2.0], 0.4)[1], t)
    assert np.allclose(resolve_law(t.tolist()).K(0.0, 0.0), t)
    law = ConstantLaw(2.0)
    assert resolve_law(law) is law
    with pytest.raises(ValueError, match="exactly one of k"):
        resolve_law({"form": "constant"})
    with pytest.raises(ValueError, match="does not exist"):
        resolve_law(str(tmp_path / "missing.json"))
    with pytest.raises(ValueError, match=r"unknown constant law key\(s\): 'kk' \(did you mean 'k'\?\)"):
        resolve_law({"kk": 1.0})
    # every other form goes to upscale.laws.law_from_dict, a law file to upscale.laws.load_law
    with pytest.raises(ValueError, match="unknown law form 'spline'"):
        resolve_law({"form": "spline"})
    ConstantLaw(np.diag([1.0, 2.0, 3.0])).save(tmp_path / "law.json")
    assert np.allclose(resolve_law(str(tmp_path / "law.json")).K(1e5, 0.4), np.diag([1.0, 2.0, 3.0]))
