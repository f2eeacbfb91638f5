"""Every steady linear solver choice (``ThermalSettings.linear_solver``) against exact answers, each other and
a direct solve; the padded walls group; the recorded choice, iterations and PETSc fallback."""
import math
import subprocess
import sys

import numpy as np
import pytest

import dem
from dem.thermal import ThermalSettings, compute_etc
from dem.thermal import solver as solver_mod
from dem.thermal.solver import LINEAR_SOLVERS, HeatNetwork, petsc_or_reason, solve_steady_systems
from dem.thermal.testing import lattice_network, random_network

from thermal_refs import hertz_conductance

HAVE_PETSC = petsc_or_reason()[0] is not None
ITERATIVE = ["cg", pytest.param("amg", marks=pytest.mark.skipif(not HAVE_PETSC, reason="petsc4py not importable"))]
EVERY = ["auto", "direct", *ITERATIVE]


def _chain(n, h, h0=1.0, h1=1.0):
    i = np.arange(n - 1)
    return HeatNetwork(n, i, i + 1, h, np.ones(n, bool), [0, n - 1], [h0, h1])


@pytest.mark.parametrize("method", EVERY)
def test_series_chain_is_exact_for_every_solver(method):
    # series resistances: q = dT / (1/h0 + sum 1/h_e + 1/h1), T drops by q/h_e across every edge
    rng = np.random.default_rng(5)
    n = 400
    h = rng.uniform(0.1, 10.0, n - 1)
    hn = _chain(n, h, 2.0, 0.5)
    t = hn.solve_steady(np.array([1.0, 0.0]), method=method, tol=1e-13)
    q = 1.0 / (1 / 2.0 + 1 / 0.5 + np.sum(1.0 / h))
    expect = 1.0 - q * (1 / 2.0 + np.concatenate([[0.0], np.cumsum(1.0 / h)]))
    assert hn.last_info.requested == method
    assert hn.last_method == ("direct" if method == "auto" else method)  # 400 unknowns: auto factorises
    np.testing.assert_allclose(t, expect, rtol=0, atol=1e-10)
    if method in ("cg", "amg"):
        assert hn.last_iterations > 0


@pytest.mark.parametrize("method", EVERY)
@pytest.mark.parametrize("bc", ["walls", "border"])
def test_simple_cubic_lattice_gives_h_over_d_for_every_solver(zhang, method, bc):
    # 8^3 touching spheres of d = 2 mm, equal forces: k = h / d exactly in every direction (Eq. 51)
    d, f = 2e-3, 2.0
    pk = dem.simple_cubic((8, 8, 8), d / 2)
    net = lattice_network(pk, f)
    st = ThermalSettings(bc=bc, border_thickness=d, directions="xyz", linear_solver=method, cg_tol=1e-12)
    res = compute_etc(pk, net, zhang, st)
    k = hertz_conductance(f, d / 4, zhang) / d
    np.testing.assert_allclose(res.tensor, k * np.eye(3), rtol=1e-9, atol=1e-9 * k)
    if bc == "walls":  # a wrong padding or diagonal would break the series value of the wall layers too
        for a in "xyz":
            assert math.isclose(res.k_e[a], res.tensor["xyz".index(a), "xyz".index(a)], rel_tol=1e-12)


@pytest.mark.parametrize("bc", ["walls", "border", "periodic"])
def test_solver_choices_agree_on_a_random_packing(zhang, bc):
    """cg and amg (cg_tol 1e-10) give the tensor of a direct solve to 1e-8 (of its largest entry), and at the
    default cg_tol to 1e-6 (what the averages need)."""
    pk, net = random_network(1500, seed=7, periodic=bc == "periodic", jitter=0.25, zero_force_fraction=0.05)
    st = ThermalSettings(bc=bc, border_thickness=4e-3, directions="xyz")
    ref = compute_etc(pk, net, zhang, st.replace(linear_solver="direct"))
    assert ref.solver == "steady-direct" and set(ref.iterations.values()) == {0}
    scale = np.abs(ref.tensor).max()
    for method in ("cg", "amg") if HAVE_PETSC else ("cg",):
        loose = compute_etc(pk, net, zhang, st.replace(linear_solver=method))
        np.testing.assert_allclose(loose.tensor, ref.tensor, rtol=0, atol=1e-6 * scale)
        r = compute_etc(pk, net, zhang, st.replace(linear_solver=method, cg_tol=1e-10))
        assert r.solver == f"steady-{method}" and r.linear_solve.method == method and r.linear_solve.note == ""
        assert set(r.iterations) == set("xyz") and all(v > 0 for v in r.iterations.values())
        np.testing.assert_allclose(r.tensor, ref.tensor, rtol=0, atol=1e-8 * scale)
        for a in "xyz":
            assert r.k_e[a] == pytest.approx(ref.k_e[a], rel=1e-8)
        assert r.summary()["iterations"] == dict(r.iterations)
        assert set(r.timings) == {"contacts", "conductances", "assembly", "preconditioner", "solves", "averages",
                                  "total"}


def test_default_tolerance_keeps_the_etc_of_a_compressed_packing_to_1e_6(zhang):
    """The default cg_tol against a direct solve on a real (compressed) packing: the averages need 1e-6."""
    pk, net, mats = dem.io.load_packing("tests/dem/thermal/data/compressed_500.npz")
    st = ThermalSettings(directions="xyz")
    ref = compute_etc(pk, net, mats, st.replace(linear_solver="direct"))
    cg = compute_etc(pk, net, mats, st.replace(linear_solver="cg"))
    assert cg.solver == "steady-cg"
    np.testing.assert_allclose(cg.eigenvalues, ref.eigenvalues, rtol=1e-6)
    np.testing.assert_allclose(cg.tensor, ref.tensor, rtol=0, atol=1e-6 * np.abs(ref.tensor).max())


@pytest.mark.parametrize("method", ITERATIVE)
def test_walls_group_with_a_cluster_anchored_on_one_axis_only(method):
    """Two systems over the same edges with different couplings, one with a cluster it leaves floating that
    the other anchors: the padded group (one preconditioner / one kernel pass) solves each exactly."""
    rng = np.random.default_rng(11)
    n = 300
    # a chain 0..249 and a separate triangle 250..252 (253.. isolated): x couples the chain ends,
    # y couples the chain and the triangle
    i = np.concatenate([np.arange(249), [250, 251, 250]])
    j = np.concatenate([np.arange(1, 250), [251, 252, 252]])
    h = rng.uniform(0.5, 2.0, i.size)
    free = np.ones(n, bool)
    sx = HeatNetwork(n, i, j, h, free, [0, 249], [1.0, 1.0])
    sy = HeatNetwork(n, i, j, h, free, [10, 200, 251], [2.0, 0.5, 1.5])
    assert sx.floating[250] and not sy.floating[250] and sy.floating[260]
    bx = sx.rhs(np.array([1.0, -1.0]))
    by = sy.rhs(np.array([0.5, -0.5, 2.0]))
    xs, info = solve_steady_systems([sx, sy], [bx, by], [None, None], method=method, tol=1e-12)
    assert info.method == method and len(info.iterations) == 2
    for hn, b, x in zip((sx, sy), (bx, by), xs):
        ref = np.linalg.solve(hn.matrix.toarray(), b)
        np.testing.assert_allclose(x, ref, rtol=0, atol=1e-10 * np.abs(ref).max())
    # a warm start changes nothing but the iterations
    ws, _ = solve_steady_systems([sx, sy], [bx, by], [x + 0.1 for x in xs], method=method, tol=1e-12)
    for x, w in zip(xs, ws):
        np.testing.assert_allclose(w, x, rtol=0, atol=1e-9)


def test_amg_without_petsc_falls_back_to_cg_and_says_so(zhang, monkeypatch):
    monkeypatch.setattr(solver_mod, "_PETSC", (None, "petsc4py is not importable (test)"))
    pk, net = random_network(800, seed=2)
    r = compute_etc(pk, net, zhang, ThermalSettings(directions="xyz", linear_solver="amg"))
    assert r.solver == "steady-cg" and r.linear_solve.requested == "amg" and r.linear_solve.method == "cg"
    assert "petsc4py is not importable" in r.linear_solve.note
    assert r.summary()["linear_solve"]["note"] == r.linear_solve.note


def test_dem_imports_and_solves_without_petsc4py():
    code = ("import sys; sys.modules['petsc4py'] = None\n"  # any import of petsc4py now raises ImportError
            "import dem\n"
            "from dem.thermal import ThermalSettings, compute_etc\n"
            "from dem.thermal.testing import random_network\n"
            "pk, net = random_network(300, seed=1)\n"
            "r = compute_etc(pk, net, dem.get_material('zhang2011'), ThermalSettings(linear_solver='amg'))\n"
            "print(r.solver, '|', r.linear_solve.note)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.startswith("steady-cg |") and "petsc4py is not importable" in out


def test_linear_solver_setting_is_validated():
    assert ThermalSettings.from_mapping({"linear_solver": "amg"}).linear_solver == "amg"
    assert set(LINEAR_SOLVERS) == {"auto", "direct", "cg", "amg"}
    with pytest.raises(ValueError, match="linear_solver must be one of 'auto', 'direct', 'cg', 'amg'"):
        ThermalSettings(linear_solver="lu")
    with pytest.raises(ValueError, match="linear solver must be one of"):
        solve_steady_systems([_chain(3, np.ones(2))], [np.ones(3)], method="petsc")


def test_border_and_periodic_share_one_system_walls_do_not(zhang):
    """The one-preconditioner-per-matrix rule rests on this: border and periodic return one HeatNetwork for
    every direction (one LU / kernel pass / hierarchy), walls one per direction (padded for the kernel)."""
    from dem.thermal.assembly import assemble_network
    from dem.thermal.boundary import BOUNDARY_MODES
    from dem.thermal.conductance import as_materials
    from dem.thermal.paths import PathContext

    for bc, periodic in (("border", False), ("periodic", True), ("walls", False)):
        pk, net = random_network(600, seed=4, periodic=periodic)
        st = ThermalSettings(bc=bc, directions="xyz")
        eff = frozenset({"contact-conduction"} | BOUNDARY_MODES[bc].implied_effects)
        mode = BOUNDARY_MODES[bc](pk, assemble_network(PathContext(pk, net, as_materials(zhang), eff, st)), st)
        same = mode.system(0) is mode.system(1) is mode.system(2)
        assert same == (bc != "walls")
