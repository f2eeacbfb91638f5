"""The jitted contact limit of the adaptive time step against a NumPy scatter of the same sums."""
import math

import numpy as np
import pytest

from dem._timestep import contact_limit_ratio
from dem.kernels import incidence


def _numpy_ratio(n, mass, pi, pj, pfn, pov, wp, wfn, wov):
    a = pov > 0.0
    kc = 1.5 * pfn[a] / pov[a]
    k = np.bincount(pi[a], kc, n) + np.bincount(pj[a], kc, n)
    w = wov > 0.0
    k += np.bincount(wp[w], 1.5 * wfn[w] / wov[w], n)
    q = k > 0.0
    return float(np.min(mass[q] / k[q])) if q.any() else math.inf


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_contact_limit_ratio_is_the_min_of_mass_over_the_summed_contact_stiffness(seed):
    rng = np.random.default_rng(seed)
    n, m, nw = 200, 700, 60
    pi = rng.integers(0, n - 1, m)
    pj = pi + 1 + rng.integers(0, n - 1 - pi)           # i < j, as in the half list
    srt = np.lexsort((pj, pi))
    pi, pj = pi[srt], pj[srt]
    pov = rng.uniform(-1e-6, 1e-6, m)                     # about half touching
    pfn = np.where(pov > 0, rng.uniform(0.0, 5.0, m), 0.0)
    wp = np.sort(rng.integers(0, n, nw))
    wov = rng.uniform(-1e-6, 1e-6, nw)
    wfn = np.where(wov > 0, rng.uniform(0.0, 5.0, nw), 0.0)
    wptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(wp, minlength=n), out=wptr[1:])
    mass = rng.uniform(1e-6, 1e-5, n)
    inc_ptr, inc_idx = incidence(n, pi, pj)
    got = contact_limit_ratio(mass, inc_ptr, inc_idx, pfn, pov, wptr, wfn, wov)
    want = _numpy_ratio(n, mass, pi, pj, pfn, pov, wp, wfn, wov)
    assert got == pytest.approx(want, rel=1e-12)
    # no touching contact: inf (the step control then keeps the step)
    assert contact_limit_ratio(mass, inc_ptr, inc_idx, pfn, -np.abs(pov), wptr, wfn, -np.abs(wov)) == math.inf


# --- the servo walls' and the servo cell's own stability limit (issue 12 round 6) ----------------------------------

def _engine_after_one_step(packing, stress, settings):
    """An engine (dem.compress's) on ``packing`` after one step from rest: its pair and wall forces, overlaps and
    the servo state are those of the initial positions."""
    from dem import get_material
    from dem.compress import _Engine, _TimeStepControl

    mat = get_material("zhang2011")
    eng = _Engine(packing, (mat,), np.full(3, stress), frozenset(), settings)
    eng.run(1)
    return eng, _TimeStepControl(eng, settings), mat


def test_servo_wall_limit_is_sqrt_of_wall_mass_over_gain_times_hertz_stiffness():
    """One sphere squeezed by delta between two servo walls (z), the x/y walls off it and fixed (zero target): the
    z walls' term C sqrt(m_w / (g k)) with k = 2 E*_wall sqrt(R delta) (Hertz tangent stiffness) binds and the
    step is that; the particle term (m_p / 2k) is the one of before."""
    from dem import CompressionSettings, Packing, get_material
    from dem.contact import pair_tables

    r, delta = 1e-3, 2e-6
    from dem.compress import _Engine, _TimeStepControl

    mat = get_material("zhang2011")
    p = Packing(np.zeros((1, 3)), np.array([r]), np.full(3, -2 * r), np.array([2 * r, 2 * r, r]))
    s = CompressionSettings(servo_gain=4.0, max_time_step_factor=1000.0, contact_time_step_factor=0.5)
    eng = _Engine(p, (mat,), np.array([0.0, 0.0, 1e5]), frozenset(), s)  # x, y walls fixed (zero target)
    assert list(eng.wall_mode) == [2, 2, 2, 2, 1, 1]
    eng.wall_pos[4:] = (-(r - delta), r - delta)  # the z walls squeeze the sphere by delta each
    eng.rebuild()
    eng.run(1)
    ctl = _TimeStepControl(eng, s)
    k = 2.0 * pair_tables((mat,))[1][0, 0] * math.sqrt(r * delta)
    m_p = 4 / 3 * math.pi * r ** 3 * mat.density
    # the wall mass dem.compress gives: wall_mass_factor x one layer (density x max(phi, 0.3) x area x d_mean)
    m_w = s.wall_mass_factor * mat.density * 0.3 * (4 * r) ** 2 * 2 * r  # phi = 0.13 -> 0.3
    assert eng.wall_mass[4] == pytest.approx(m_w, rel=1e-12)
    assert m_w / (4.0 * k) < m_p / (2 * k)  # the wall binds
    ctl()
    assert ctl.particle_ratio == pytest.approx(m_p / (2 * k), rel=1e-9)
    assert ctl.servo_ratio == pytest.approx(m_w / (4.0 * k), rel=1e-9)
    assert eng.dt == pytest.approx(0.5 * math.sqrt(m_w / (4.0 * k)), rel=1e-9)


def test_servo_cell_limit_of_a_cubic_lattice_is_the_affine_stiffness_of_its_axis():
    """A periodic simple cubic lattice of 3^3 spheres (spacing a = d - delta) in a servo cell: stretching axis x
    by dL opens each of the 27 x-contacts by a dL / L (L = 3a), so K_x = g 27 k (a/L)^2 = 3 g k, k = 2 E*
    sqrt(R* delta), R* = R/2; the y and z contacts (n_x = 0) do not count. With a large gain the cell binds:
    the step is C sqrt(m_c / (3 g k)); the particles' term is m_p / (6 k)."""
    from dem import CompressionSettings, simple_cubic
    from dem.contact import pair_tables

    r, delta = 1e-3, 2e-7  # light enough contacts that the limits lie above dt_R (the step's floor)
    a = 2 * r - delta
    p = simple_cubic((3, 3, 3), r, periodic=(True, True, True))
    p = type(p)(p.positions * (a / (2 * r)), p.radii, p.box_lo * (a / (2 * r)), p.box_hi * (a / (2 * r)), p.periodic)
    assert p.lengths == pytest.approx(np.full(3, 3 * a))
    s = CompressionSettings(servo_gain=10.0, max_time_step_factor=1000.0, contact_time_step_factor=0.4)
    eng, ctl, mat = _engine_after_one_step(p, 1e5, s)
    k = 2.0 * pair_tables((mat,))[0][0, 0, 0] * math.sqrt(0.5 * r * delta)
    m_p = 4 / 3 * math.pi * r ** 3 * mat.density
    phi = 27 * m_p / mat.density / (3 * a) ** 3
    m_c = s.wall_mass_factor * mat.density * phi * (3 * a) ** 2 * 2 * r
    assert eng.cell_mass[0] == pytest.approx(m_c, rel=1e-12)
    ctl()
    assert ctl.particle_ratio == pytest.approx(m_p / (6 * k), rel=1e-9)
    assert ctl.servo_ratio == pytest.approx(m_c / (10.0 * 3 * k), rel=1e-9)
    assert eng.dt == pytest.approx(0.4 * math.sqrt(m_c / (30.0 * k)), rel=1e-9)
    # one axis servo-controlled only, and a gain of 1: the particles bind again
    s1 = CompressionSettings(max_time_step_factor=1000.0, contact_time_step_factor=0.4)
    eng, ctl, _ = _engine_after_one_step(p, 1e5, s1)
    assert ctl.servo_ratio == math.inf  # not judged before the first check
    ctl()
    assert ctl.servo_ratio == pytest.approx(m_c / (3 * k), rel=1e-9)
    assert eng.dt == pytest.approx(0.4 * math.sqrt(m_p / (6 * k)), rel=1e-9)
