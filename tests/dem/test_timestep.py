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


# --- round 11: the elastic stiffness in the contact limit, the density scaling of the small spheres ---------------

def _two_spheres_in_contact(settings, approach_speed):
    """Two equal spheres overlapping by delta in a wide fixed box, approaching each other at ``approach_speed``
    (m/s) each, after one step: the engine and its step control."""
    from dem import Packing, get_material
    from dem.compress import _Engine, _TimeStepControl

    r, delta = 1e-3, 4e-6
    mat = get_material("zhang2011")
    x = r - 0.5 * delta
    p = Packing(np.array([[-x, 0.0, 0.0], [x, 0.0, 0.0]]), np.full(2, r), np.full(3, -10 * r), np.full(3, 10 * r))
    eng = _Engine(p, (mat,), np.zeros(3), frozenset(), settings)  # zero targets: the walls stay, far away
    eng.vel[0, 0], eng.vel[1, 0] = approach_speed, -approach_speed
    eng.run(1)
    return eng, _TimeStepControl(eng, settings), mat, r


@pytest.mark.parametrize("speed", [0.0, 0.5, 2.0])
def test_contact_limit_takes_the_elastic_stiffness_whatever_the_impact_speed(speed):
    """The stability of a contact is set by its spring, k = dF_el/d delta = 2 E* sqrt(R* delta) for Hertz, not by
    its dashpot force: an impact at 2 m/s stores F_n = k_n delta + c_n v_n several times the elastic force, and
    rounds 1-10 took 1.5 F_n / delta of that as the stiffness (the 18k assembly's step fell to dt_R at every
    impact). The limit now is sqrt(m / k) at every speed; with contact_limit_stiffness = None the stored force's."""
    from dem import CompressionSettings
    from dem.contact import pair_tables

    s = CompressionSettings(max_time_step_factor=1000.0, contact_time_step_factor=1.0)
    eng, ctl, mat, r = _two_spheres_in_contact(s, speed)
    delta = eng.pov[eng.pov > 0][0]
    k = 2.0 * pair_tables((mat,))[0][0, 0, 0] * math.sqrt(0.5 * r * delta)
    m = 4 / 3 * math.pi * r ** 3 * mat.density
    assert ctl.contact_limit() == pytest.approx(math.sqrt(m / k), rel=1e-9)
    eng_old, ctl_old, _, _ = _two_spheres_in_contact(s.replace(contact_limit_stiffness=None), speed)
    f_n = eng_old.pfn[eng_old.pov > 0][0]  # the stored normal force, the dashpot's part included
    assert ctl_old.contact_limit() == pytest.approx(math.sqrt(m / (1.5 * f_n / delta)), rel=1e-9)
    f_el = k * delta / 1.5
    if speed == 0.0:
        assert f_n == pytest.approx(f_el, rel=1e-6)  # at rest the stored force is the elastic one
    else:
        assert f_n > (1.1 if speed < 1.0 else 1.5) * f_el  # an impact: rounds 1-10 took the dashpot for a spring


def test_mass_scaling_gives_the_small_spheres_the_rayleigh_time_of_the_reference_radius():
    """mass_scaling_radius_factor = 1: a sphere below the mean radius r_s gets the mass m (r_s / r)^2, so the
    engine's Rayleigh-based step is b r_s / lambda_R instead of b r_min / lambda_R; the bigger spheres keep their
    masses, the walls' masses come from the real densities, and under gravity nothing is scaled."""
    from dem import CompressionSettings, Packing, get_material
    from dem.compress import _Engine, critical_time_step, rayleigh_wave_speed

    mat = get_material("zhang2011")
    rad = np.array([0.5e-3, 1.0e-3, 1.5e-3, 1.0e-3])
    pos = np.array([[0.0, 0.0, 0.0], [4e-3, 0.0, 0.0], [0.0, 4e-3, 0.0], [4e-3, 4e-3, 0.0]])
    p = Packing(pos, rad, np.full(3, -3e-3), np.array([7e-3, 7e-3, 3e-3]))
    plain = _Engine(p, (mat,), np.full(3, 1e5), frozenset(), CompressionSettings(mass_scaling_radius_factor=None))
    s = CompressionSettings(mass_scaling_radius_factor=1.0)
    eng = _Engine(p, (mat,), np.full(3, 1e5), frozenset(), s)
    o = eng.order
    r_s = float(rad.mean())  # 1 mm
    want = 4 / 3 * math.pi * rad[o] ** 3 * mat.density * np.maximum(1.0, (r_s / rad[o]) ** 2)
    np.testing.assert_allclose(eng.mass, want, rtol=1e-12)
    np.testing.assert_allclose(eng.inv_inertia, 1.0 / (0.4 * want * rad[o] ** 2), rtol=1e-12)
    assert eng.dt == pytest.approx(0.7 * r_s / rayleigh_wave_speed(mat), rel=1e-12)
    assert plain.dt == pytest.approx(0.7 * critical_time_step(rad, (mat,)), rel=1e-12)
    assert eng.dt == pytest.approx(2.0 * plain.dt, rel=1e-12)
    np.testing.assert_array_equal(eng.wall_mass, plain.wall_mass)
    grav = _Engine(p, (mat,), np.full(3, 1e5), frozenset({"gravity"}), s)
    np.testing.assert_array_equal(grav.mass, plain.mass)
    assert grav.dt == plain.dt
    with pytest.raises(ValueError, match="mass_scaling_radius_factor"):
        CompressionSettings(mass_scaling_radius_factor=0.0)
    with pytest.raises(ValueError, match="contact_limit_stiffness"):
        CompressionSettings(contact_limit_stiffness="total")
