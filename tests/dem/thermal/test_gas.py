"""Effect gas-conduction: the gas lens against quadrature and Batchelor–O'Brien, vacuum, ZBS, the S-curve."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate
from scipy.spatial import cKDTree

import dem
import dem.io
from dem.thermal import (GAS_SPECIES, GasSettings, RadiationSettings, ThermalSettings, best_fit_gradient,
                         compute_etc, zbs_conductivity)
from dem.thermal.paths import PathContext
from dem.thermal.paths import base as paths_base
from dem.thermal.paths.gas import GasLens, VORONOI_FACTOR, lens_conductance, packing_porosity
from dem.thermal.testing import lattice_network

DATA = Path(__file__).with_name("data") / "compressed_500.npz"
GAS = frozenset({"contact-conduction", "gas-conduction"})


@pytest.fixture(scope="module")
def packed():
    pk, c, mats = dem.io.load_packing(DATA)
    return pk, c, mats[0]


def inner_porosity(pk, thickness, n=400_000, seed=0):
    """Porosity of the border mode's inner box, by Monte Carlo sampling (fixed seed; +-0.001)."""
    lo, hi = pk.box_lo + thickness, pk.box_hi - thickness
    p = np.random.default_rng(seed).uniform(lo, hi, (n, 3))
    d, idx = cKDTree(pk.positions).query(p, k=8)
    return 1.0 - float(np.mean(np.any(d < pk.radii[idx], axis=1)))


def mean_k(res):
    return float(np.mean(list(res.k_e.values())))


# ----------------------------------------------------------------------------------------- two spheres
def lens_quad(r1, r2, d, k1, k2, kf, ell, eps):
    """The same model written out independently and integrated adaptively (scipy.integrate.quad)."""
    rc = VORONOI_FACTOR * 0.5 * (r1 + r2) * (1 - eps) ** (-1 / 3)
    d1 = (r1 ** 2 - r2 ** 2 + d ** 2) / (2 * d)
    d2 = d - d1
    if r1 <= r2:
        r_out = r1 * rc / math.hypot(rc, d1)
        c1, c2 = d1 / rc, math.sqrt(r2 ** 2 - r_out ** 2) / r_out
    else:
        r_out = r2 * rc / math.hypot(rc, d2)
        c2, c1 = d2 / rc, math.sqrt(r1 ** 2 - r_out ** 2) / r_out
    r_in = math.sqrt(max(r1 ** 2 - d1 ** 2, 0)) if d < r1 + r2 else 0.0

    def f(r):
        a1, a2 = math.sqrt(r1 ** 2 - r ** 2), math.sqrt(r2 ** 2 - r ** 2)
        den = max(a1 - r * c1, 0) / k1 + max(a2 - r * c2, 0) / k2 + (max(d - a1 - a2, 0) + ell) / kf
        return 2 * math.pi * r / den

    w = r_out - r_in
    pts = [r_in + w * 10.0 ** -k for k in range(1, 13)][::-1]
    total, edges = 0.0, [r_in] + pts + [r_out]
    for a, b in zip(edges[:-1], edges[1:]):
        total += integrate.quad(f, a, b, epsabs=0, epsrel=1e-10, limit=400)[0]
    return total


CASES = [  # r1, r2, d, k1, k2, ell (k_f = 0.026, eps = 0.4)
    (1e-3, 1e-3, 2e-3, 0.26, 0.26, 2.7e-7),               # touching, k_p = 10
    (1e-3, 1e-3, 2e-3 - 2e-6, 26.0, 26.0, 2.7e-7),        # overlapping, k_p = 1000
    (1e-3, 1e-3, 2e-3 + 1e-5, 2.6, 2.6, 0.0),             # apart, continuum gas
    (1e-3, 2e-3, 3e-3 + 3e-4, 26.0, 2.6, 2.7e-6),         # unequal, apart, rarefied
    (2e-3, 1e-3, 3e-3 - 1e-6, 1e9, 1e9, 2.7e-7),          # unequal, overlapping, isothermal spheres
    (1e-3, 1e-3, 2e-3, 1e9, 1e9, 1e-9),                   # touching, isothermal, nearly continuum (sharp peak)
]


@pytest.mark.parametrize("case", CASES)
def test_lens_matches_adaptive_quadrature(case):
    r1, r2, d, k1, k2, ell = case
    got = float(lens_conductance(r1, r2, d, k1, k2, 0.026, ell, 0.4)[0])
    ref = lens_quad(r1, r2, d, k1, k2, 0.026, ell, 0.4)
    assert got > 0 and math.isclose(got, ref, rel_tol=1e-6), (got, ref)


def test_lens_batchelor_obrien_asymptote():
    """Isothermal spheres (k_s/k_f -> inf), continuum gas, gap h -> 0: H = 2 pi k_f R* ln(1/h) + O(1) with
    1/R* = 1/R_1 + 1/R_2 (Batchelor & O'Brien 1977, Proc. R. Soc. A 355, 313: H = pi k_f a ln(a/h) for equal
    spheres of radius a): the slope dH/d ln(1/h) of the model must be that, to 1e-3."""
    kf = 0.026
    for r1, r2 in ((1e-3, 1e-3), (1e-3, 3e-3)):
        rs = 1 / (1 / r1 + 1 / r2)
        h = np.array([1e-5, 1e-6, 1e-7]) * r1
        H = lens_conductance(r1, r2, r1 + r2 + h, 1e15, 1e15, kf, 0.0, 0.4)
        slope = np.diff(H) / np.diff(np.log(1 / h)) / (2 * np.pi * kf * rs)
        assert np.allclose(slope, 1.0, rtol=1e-3), slope


def test_lens_limits():
    base = dict(r1=1e-3, r2=1e-3, d=2.001e-3, k1=2.6, k2=2.6, k_f=0.026, porosity=0.4)
    h = lambda **kw: float(lens_conductance(**{**base, "jump_length": 2.7e-7, **kw})[0])  # noqa: E731
    assert h(jump_length=math.inf) == 0.0  # vacuum
    assert h(jump_length=1e-3) < h(jump_length=1e-5) < h(jump_length=0.0)  # rarefaction lowers H
    assert h(k1=26.0, k2=26.0) > h()  # a better solid conducts more
    assert h(r2=1e-3, d=2.01e-3) < h()  # farther apart: less
    # symmetric in the two spheres
    assert math.isclose(float(lens_conductance(1e-3, 2e-3, 3.1e-3, 1.0, 5.0, 0.03, 1e-6, 0.4)[0]),
                        float(lens_conductance(2e-3, 1e-3, 3.1e-3, 5.0, 1.0, 0.03, 1e-6, 0.4)[0]), rel_tol=1e-12)


def test_two_sphere_edges_and_wall_mirror():
    """A chain of two spheres between walls: one lens edge with h = H(R, R, d), and sphere-wall couplings
    2 H(R, R, 2h) with the jump doubled (mirror image), for the gaps within the cutoff only."""
    r = 1e-3
    pk = dem.chain(2, r)
    pk = dem.Packing(pk.positions, pk.radii, pk.box_lo - np.array([2e-4, 0, 0]), pk.box_hi, pk.periodic)
    net = lattice_network(pk, 1.0)
    mat = dem.get_material("zhang2011")
    gs = GasSettings(pressure=1e4, cutoff=0.3)
    ctx = PathContext(pk, net, (mat,), GAS, ThermalSettings(), path_settings={"gas-conduction": gs})
    e = GasLens().edges(ctx)
    eps = packing_porosity(pk)
    assert e.i.tolist() == [0] and e.j.tolist() == [1]
    assert math.isclose(e.h[0], lens_conductance(r, r, 2 * r, 100.0, 100.0, gs.k_f, gs.jump_length, eps)[0],
                        rel_tol=1e-12)
    hx = pk.positions[:, 0] - pk.box_lo[0]
    for p, w, hw in zip(e.wall_particle, e.wall_id, e.wall_h):
        dist = {0: hx[p], 1: pk.box_hi[0] - pk.positions[p, 0]}.get(int(w))
        if dist is None:  # lateral walls touch the spheres too (dem.chain's box)
            continue
        ref = 2 * lens_conductance(r, r, 2 * dist, 100.0, 100.0, gs.k_f, 2 * gs.jump_length, eps)[0]
        assert math.isclose(hw, ref, rel_tol=1e-12)
    assert {(int(p), int(w)) for p, w in zip(e.wall_particle, e.wall_id)} >= {(0, 0), (1, 1)}


def test_sc_lattice_gas_adds_exactly_h_over_d():
    """Border mode on a simple cubic lattice: k_e = G/d exactly for a bond conductance G (docs/thermal.md),
    so the gas lens (cutoff below the face diagonal) adds exactly H(R, R, d)/d."""
    r = 2e-3
    pk = dem.simple_cubic((7, 7, 7), r)
    net = lattice_network(pk, 1.0)
    mat = dem.get_material("zhang2011")
    st = ThermalSettings(bc="border", directions="xyz", border_thickness=2 * r)
    gs = GasSettings(cutoff=0.3)
    k0 = compute_etc(pk, net, mat, st)
    k1 = compute_etc(pk, net, mat, st, effects=GAS, path_settings={"gas-conduction": gs})
    H = lens_conductance(r, r, 2 * r, 100.0, 100.0, gs.k_f, gs.jump_length, packing_porosity(pk))[0]
    assert np.allclose(np.diag(k1.tensor) - np.diag(k0.tensor), H / (2 * r), rtol=1e-9)


# ----------------------------------------------------------------------------------------- vacuum
@pytest.mark.parametrize("bc", ["walls", "border"])
def test_vacuum_gives_todays_answers_exactly(packed, bc, monkeypatch):
    pk, c, mat = packed
    st = ThermalSettings(bc=bc, directions="xyz")
    ref = compute_etc(pk, c, mat, st)
    calls = []
    real = paths_base.near_pairs
    monkeypatch.setattr("dem.thermal.paths.gas.near_pairs", lambda *a: calls.append(1) or real(*a))
    vac = compute_etc(pk, c, mat, st, effects=GAS, path_settings={"gas-conduction": GasSettings(pressure=0.0)})
    assert calls == []  # vacuum: no pair search
    assert np.array_equal(vac.tensor, ref.tensor) and np.array_equal(vac.fabric, ref.fabric)
    near = compute_etc(pk, c, mat, st, effects=GAS, path_settings={"gas-conduction": GasSettings(pressure=1e-5)})
    assert calls == [1]
    # p -> 0: the heat flux tends to today's; the rattlers (floating in vacuum) now hang on tiny gas edges and
    # enter the best-fit gradient, so k_e is compared over today's particles
    assert near.n_floating < ref.n_floating
    for a, r0 in ref.directions.items():
        r1 = near.directions[a]
        ok = ~r0.floating
        if bc == "border":
            ok &= np.all((pk.positions >= pk.box_lo + ref.border_thickness)
                         & (pk.positions <= pk.box_hi - ref.border_thickness), axis=1)
        g = best_fit_gradient(pk.positions[ok], r1.temperatures[ok])
        ax = "xyz".index(a)
        assert 0 < abs(r1.flux_contact[ax] / r0.flux_contact[ax] - 1) < 1e-6
        assert abs((-r1.flux_contact[ax] / g[ax]) / r0.k_e - 1) < 1e-6


def test_effect_off_costs_nothing(packed, monkeypatch):
    def boom(*a, **k):
        raise AssertionError("pair search with the gas and radiation effects off")

    monkeypatch.setattr("dem.thermal.paths.gas.near_pairs", boom)
    monkeypatch.setattr("dem.thermal.paths.radiation.near_pairs", boom)
    pk, c, mat = packed
    compute_etc(pk, c, mat, ThermalSettings(bc="border"))


# ----------------------------------------------------------------------------------------- correlation
def test_zbs_limits():
    """k_s = k_f is a homogeneous medium for any porosity; a rarefied gas and point contacts lower k."""
    for psi in (0.3, 0.4, 0.5):
        assert math.isclose(zbs_conductivity(0.026, 0.026, psi, 4e-3), 0.026, rel_tol=1e-12)
    k = [zbs_conductivity(26.0, 0.026, 0.4, 4e-3, jump_length=l) for l in (0.0, 1e-6, 1e-4, 1e-2)]
    assert all(a > b for a, b in zip(k, k[1:]))
    assert zbs_conductivity(26.0, 0.026, 0.4, 4e-3, flattening=0.0077) > zbs_conductivity(26.0, 0.026, 0.4, 4e-3)


@pytest.mark.parametrize("kp", [10, 100, 1000])
def test_random_packing_within_25_percent_of_zbs(packed, kp):
    """compressed_500 (1e5 Pa, border mode, three directions) in air at 1 bar and 300 K, k_s = kp k_f: the
    mean k_e (gas lens + Hertzian contacts) within 25 % of Zehner–Bauer–Schlünder (VDI Heat Atlas D6.3) for
    spheres (C_f = 1.25, flattening phi = 0.0077) at the inner box's porosity with the same Smoluchowski l."""
    pk, c, mat = packed
    gs = GasSettings()
    m = dataclasses.replace(mat, conductivity=kp * gs.k_f)
    st = ThermalSettings(bc="border", directions="xyz")
    k = mean_k(compute_etc(pk, c, m, st, effects=GAS, path_settings={"gas-conduction": gs}))
    psi = inner_porosity(pk, 4 * pk.radii.mean())
    z = zbs_conductivity(m.conductivity, gs.k_f, psi, 2 * pk.radii.mean(), jump_length=gs.jump_length,
                         flattening=0.0077)
    assert 0.75 < k / z < 1.25, (k, z, k / z)


def test_pressure_s_curve(packed):
    """1 Pa ... 1 bar: k_e rises monotonically from the vacuum (contacts only) value to a plateau, and the
    half-rise pressure is within a factor 3 of the ZBS one (same l(p))."""
    pk, c, mat = packed
    m = dataclasses.replace(mat, conductivity=1000 * GasSettings().k_f)
    st = ThermalSettings(bc="border", directions="xyz")
    p = 10.0 ** np.arange(0.0, 5.01, 0.5)
    k_vac = mean_k(compute_etc(pk, c, m, st))
    k = np.array([mean_k(compute_etc(pk, c, m, st, effects=GAS,
                                     path_settings={"gas-conduction": GasSettings(pressure=float(x))})) for x in p])
    assert np.all(np.diff(k) > 0)
    rise = (k - k_vac) / (k[-1] - k_vac)
    assert rise[0] < 0.02 and rise[-3] > 0.9  # 1 Pa: nearly vacuum; 10 kPa: on the plateau
    psi = inner_porosity(pk, 4 * pk.radii.mean())
    z = np.array([zbs_conductivity(m.conductivity, GasSettings().k_f, psi, 2 * pk.radii.mean(),
                                   jump_length=GasSettings(pressure=float(x)).jump_length) for x in p])

    def half(x, y):
        return 10 ** np.interp(0.5, y, np.log10(x))

    p_dem, p_zbs = half(p, rise), half(p, (z - z.min()) / (z[-1] - z.min()))
    assert 1 / 3 < p_dem / p_zbs < 3, (p_dem, p_zbs)
    # the modified mean free path at the half-rise pressure is a small fraction of the diameter
    ell = GasSettings(pressure=p_dem).jump_length
    assert 1e-3 < ell / (2 * pk.radii.mean()) < 0.1


# ----------------------------------------------------------------------------------------- gas data
def test_jump_length_against_kinetic_theory():
    """VDI's l (from k_f, c_p, M) equals 2 M_s lambda with M_s = (2 - a)/a 2 gamma/(gamma + 1)/Pr, lambda from
    kinetic theory (molecular diameter) and the tabulated Prandtl number of air at 300 K (0.707, Incropera
    Table A.4), to 3 %; l scales as T^(n + 1/2)/p."""
    g = GasSettings(species="air", pressure=1e5, temperature=300.0)
    a, gam = g.alpha, GAS_SPECIES["air"].gamma
    m_s = (2 - a) / a * 2 * gam / (gam + 1) / 0.707
    assert math.isclose(g.jump_length, 2 * m_s * g.mean_free_path, rel_tol=0.03)
    assert math.isclose(g.replace(pressure=1e3).jump_length, 100 * g.jump_length, rel_tol=1e-12)
    n = GAS_SPECIES["air"].n
    assert math.isclose(g.replace(temperature=600.0).jump_length / g.jump_length, 2 ** (n + 0.5), rel_tol=1e-12)
    assert GasSettings(pressure=0.0).jump_length == math.inf
    assert GasSettings(species=None, conductivity=0.03).jump_length == 0.0


def test_presets_conductivity():
    """k_f(300 K) and k_f(1000 K) of the presets (Incropera Table A.4; argon VDI D2.2), to 1 %."""
    table = {"air": (0.0263, 0.0667), "nitrogen": (0.0259, 0.0647), "helium": (0.152, 0.354),
             "argon": (0.0177, 0.0427), "hydrogen": (0.183, 0.429)}
    assert set(table) == set(GAS_SPECIES)
    for name, (k300, k1000) in table.items():
        g = GAS_SPECIES[name]
        assert math.isclose(g.conductivity(300.0), k300, rel_tol=1e-3)
        assert math.isclose(g.conductivity(1000.0), k1000, rel_tol=0.01)
    assert GasSettings(conductivity=0.05).k_f == 0.05
    assert GasSettings.from_mapping({"species": "none", "conductivity": 0.1}).species is None


@pytest.mark.parametrize("table, msg", [
    ({"species": "neon"}, "species must be one of"),
    ({"species": "none"}, "species .* or a conductivity"),
    ({"pressure": -1.0}, "pressure must be"),
    ({"temperature": 0.0}, "temperature must be"),
    ({"accommodation": 1.5}, "accommodation must be"),
    ({"cutoff": -0.1}, "cutoff must be"),
    ({"presure": 1e5}, "did you mean 'pressure'"),
])
def test_gas_settings_errors(table, msg):
    with pytest.raises(ValueError, match=msg):
        GasSettings.from_mapping(table)


def test_path_settings_validation(packed):
    pk, c, mat = packed
    st = ThermalSettings(bc="border")
    with pytest.raises(ValueError, match="is off"):
        compute_etc(pk, c, mat, st, path_settings={"gas-conduction": GasSettings()})
    with pytest.raises(ValueError, match="not a heat path with settings"):
        compute_etc(pk, c, mat, st, path_settings={"contact-conduction": GasSettings()})
    with pytest.raises(ValueError, match="must be a GasSettings"):
        compute_etc(pk, c, mat, st, effects=GAS, path_settings={"gas-conduction": RadiationSettings()})
    a = compute_etc(pk, c, mat, st, effects=GAS, path_settings={"gas-conduction": {"pressure": 1e3}})
    b = compute_etc(pk, c, mat, st, effects=GAS, path_settings={"gas-conduction": GasSettings(pressure=1e3)})
    assert np.array_equal(a.tensor, b.tensor)


def test_near_pairs_periodic_minimum_image():
    """The cKDTree search on a periodic box equals brute force over the minimum image."""
    rng = np.random.default_rng(3)
    n, L = 150, 0.04
    X = rng.uniform(0, L, (n, 3))
    r = rng.uniform(1.5e-3, 2.5e-3, n)
    per = np.array([True, True, False])
    pk = dem.Packing(X, r, np.zeros(3), np.full(3, L), per)
    gap = 1e-3
    i, j, br = paths_base.near_pairs(pk, gap)
    got = set(zip(i.tolist(), j.tolist()))
    ref = set()
    for a in range(n):
        for b in range(a + 1, n):
            dv = X[b] - X[a]
            dv = np.where(per, dv - L * np.round(dv / L), dv)
            if np.linalg.norm(dv) - r[a] - r[b] <= gap:
                ref.add((a, b))
                k = np.flatnonzero((i == a) & (j == b))
                if k.size:
                    assert np.allclose(br[k[0]], dv)
    assert got == ref and len(ref) > 50
    with pytest.raises(ValueError, match="periodic box length"):
        paths_base.near_pairs(dem.Packing(X * 0.2, r, np.zeros(3), np.full(3, 0.2 * L), per), gap)
