"""Contact laws against analytic answers: Hertz force, restitution, Coulomb limit (issue 2 acceptance)."""
import math

import numpy as np
import pytest

from dem import Material, get_material, detect_contacts, Packing
from dem.contact import damping_ratio, effective_moduli, hertz, linear

from dem_test_helpers import engine, unsort

MAT = get_material("zhang2011")


def test_effective_moduli_formula():
    a = Material(youngs_modulus=7e10, poisson_ratio=0.3)
    b = Material(youngs_modulus=2e11, poisson_ratio=0.25)
    e, g = effective_moduli(a, b)
    assert e == pytest.approx(1 / ((1 - 0.09) / 7e10 + (1 - 0.0625) / 2e11), rel=1e-14)
    assert g == pytest.approx(1 / (2 * 1.7 * 1.3 / 7e10 + 2 * 1.75 * 1.25 / 2e11), rel=1e-14)


@pytest.mark.parametrize("overlap", [1e-7, 3e-6, 2e-5])
def test_two_sphere_hertz_force_matches_analytic(overlap):
    r1, r2 = 1e-3, 2.5e-3
    eng = engine([[0, 0, 0], [r1 + r2 - overlap, 0, 0]], [r1, r2], (MAT,), effects=("friction",))
    eng.run(1)
    f = unsort(eng, eng.frc)
    re = r1 * r2 / (r1 + r2)
    e_star = MAT.youngs_modulus / (2 * (1 - MAT.poisson_ratio ** 2))
    expected = 4.0 / 3.0 * e_star * math.sqrt(re) * overlap ** 1.5
    assert f[1, 0] == pytest.approx(expected, rel=1e-12)
    assert f[0, 0] == pytest.approx(-expected, rel=1e-12)
    assert np.abs(f[:, 1:]).max() < 1e-12 * expected
    assert hertz.normal_force(overlap, re, e_star) == pytest.approx(expected, rel=1e-14)
    assert hertz.overlap_for_force(expected, re, e_star) == pytest.approx(overlap, rel=1e-12)
    # detect_contacts uses the same law for frozen packings
    pk = Packing([[0, 0, 0], [r1 + r2 - overlap, 0, 0]], [r1, r2], [-0.1] * 3, [0.1] * 3)
    net = detect_contacts(pk, (MAT,))
    assert net.n_contacts == 1 and net.normal_force[0] == pytest.approx(expected, rel=1e-9)


def test_hertz_mindlin_stiffness_and_damping_coefficients():
    e_star, g_star = effective_moduli(MAT, MAT)
    d, re, me, z = 2e-6, 7e-4, 3e-5, damping_ratio(0.5)
    kn, kt, cn, ct = hertz.coefficients(d, re, me, e_star, g_star, z)
    sq = math.sqrt(re * d)
    assert kn * d == pytest.approx(4 / 3 * e_star * math.sqrt(re) * d ** 1.5, rel=1e-14)
    assert kt == pytest.approx(8 * g_star * sq, rel=1e-14)
    assert cn == pytest.approx(2 * math.sqrt(5 / 6) * z * math.sqrt(2 * e_star * sq * me), rel=1e-14)
    assert ct == pytest.approx(2 * math.sqrt(5 / 6) * z * math.sqrt(8 * g_star * sq * me), rel=1e-14)
    # Mindlin ratio for one material: k_t / (dF_n/d delta) = 2 (1 - nu) / (2 - nu)
    nu = MAT.poisson_ratio
    assert kt / (1.5 * kn) == pytest.approx(2 * (1 - nu) / (2 - nu), rel=1e-12)


def _restitution_reference(zeta):
    """Independent closed form: the damped oscillator x = e^{-z t} sin(w t)/w (omega_0 = 1), the contact ends
    at the first t > 0 where the force x + 2 z x' is zero, e = -x'(t_end)."""
    w = math.sqrt(1 - zeta ** 2)
    # x + 2 z x' = e^{-zt} [ sin(wt)/w (1 - 2 z^2) + 2 z cos(wt) ] = 0  ->  tan(wt) = -2 z w / (1 - 2 z^2)
    t = (math.pi - math.atan(2 * zeta * w / (1 - 2 * zeta ** 2))) / w
    return -math.exp(-zeta * t) * (math.cos(w * t) - zeta / w * math.sin(w * t))


@pytest.mark.parametrize("e_material", [0.9, 0.5])
def test_restitution_of_damped_linear_contact(e_material):
    mat = MAT.replace(restitution=e_material)
    zeta = damping_ratio(e_material)
    assert math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)) == pytest.approx(e_material, rel=1e-12)
    e_closed = linear.restitution_no_tension(zeta)
    assert e_closed == pytest.approx(_restitution_reference(zeta), rel=1e-12)
    r = 1e-3
    v0 = 0.5
    eng = engine([[0, 0, 0], [2 * r, 0, 0]], [r, r], (mat,), contact_model="linear", time_step_factor=0.02)
    vel = np.zeros((2, 3))
    vel[0, 0], vel[1, 0] = v0, -v0
    eng.vel[:] = vel[eng.order]
    for _ in range(20000):
        eng.run(10)
        if eng.pfn.size and eng.pfn[0] == 0.0 and unsort(eng, eng.vel)[0, 0] < 0:
            break
    v = unsort(eng, eng.vel)
    e_sim = (v[1, 0] - v[0, 0]) / (2 * v0)
    # the explicit integrator resolves the contact with ~ 500 steps: error O(dt)
    assert e_sim == pytest.approx(e_closed, rel=3e-3)
    assert abs(e_sim - e_material) > 0.5 * abs(e_closed - e_material)  # the no-tension effect is resolved


def test_sliding_sphere_reaches_coulomb_limit_then_rolls_at_five_sevenths():
    """A sphere sliding on a frictional wall under gravity: |F_t| = mu F_n while it slides, and it ends
    rolling at v = 5/7 v0 (solid sphere, Coulomb friction)."""
    mu, g, r, v0 = 0.4, 9.81, 2e-3, 0.05
    mat = MAT.replace(restitution=0.3)
    m = MAT.density * 4 / 3 * math.pi * r ** 3
    e_wall = MAT.youngs_modulus / (2 * (1 - MAT.poisson_ratio ** 2))
    d0 = hertz.overlap_for_force(m * g, r, e_wall)
    box = 0.1
    eng = engine([[0, 0, -box + r - d0]], [r], (mat,), effects=("friction", "gravity"), box=box,
                 wall_friction=mu, gravity=(0.0, 0.0, -g), time_step_factor=0.5)
    eng.vel[0, 0] = v0
    eng.run(50)
    w = np.flatnonzero(eng.wfn > 0)
    assert w.size == 1
    ft = math.hypot(eng.wf[w[0], 0], eng.wf[w[0], 1])
    assert ft == pytest.approx(mu * eng.wfn[w[0]], rel=1e-9)
    assert eng.wf[w[0], 0] < 0  # opposes sliding
    t_slide = 2 * v0 / (7 * mu * g)
    n_steps = int(1.5 * t_slide / eng.dt)
    while n_steps > 0:
        done, moved = eng.run(min(n_steps, 20000))
        n_steps -= done
        if moved:
            eng.rebuild()
    assert eng.vel[0, 0] == pytest.approx(5 / 7 * v0, rel=2e-3)
    assert eng.omg[0, 1] * r == pytest.approx(eng.vel[0, 0], rel=2e-3)


def test_rolling_resistance_decelerates_a_rolling_sphere_at_five_sevenths_mu_r_g():
    """Pure rolling on a wall with a rolling-resistance torque mu_r r F_n: a = -(5/7) mu_r g."""
    mu_r, g, r, v0 = 0.02, 9.81, 2e-3, 0.05
    mat = MAT.replace(restitution=0.3, rolling_friction=mu_r)
    m = MAT.density * 4 / 3 * math.pi * r ** 3
    e_wall = MAT.youngs_modulus / (2 * (1 - MAT.poisson_ratio ** 2))
    d0 = hertz.overlap_for_force(m * g, r, e_wall)
    box = 0.1
    eng = engine([[0, 0, -box + r - d0]], [r], (mat,), effects=("friction", "gravity", "rolling-resistance"),
                 box=box, wall_friction=0.5, gravity=(0.0, 0.0, -g))
    eng.vel[0, 0] = v0
    eng.omg[0, 1] = v0 / r  # rolling in +x: omega along +y
    t = 0.1 * v0 / (5 / 7 * mu_r * g)
    n_steps = int(t / eng.dt)
    while n_steps > 0:
        done, moved = eng.run(min(n_steps, 20000))
        n_steps -= done
        if moved:
            eng.rebuild()
    t = int(t / eng.dt) * eng.dt
    assert eng.vel[0, 0] == pytest.approx(v0 - 5 / 7 * mu_r * g * t, rel=2e-3)


def test_registry_entries_drive_settings_and_frozen_forces(monkeypatch):
    from dem import CompressionSettings
    from dem.contact import CONTACT_MODELS, ContactLaw, contact_law

    assert set(CONTACT_MODELS) == {"hertz", "linear"}
    e_star, g_star = effective_moduli(MAT, MAT)
    for name, law in CONTACT_MODELS.items():
        assert isinstance(law, ContactLaw) and law.name == name and law.description
        assert contact_law(name) is law
        kn, kt, cn, ct = law.coefficients(3e-6, 7e-4, 3e-5, e_star, g_star, 0.2)
        assert law.normal_force(3e-6, 7e-4, e_star) == pytest.approx(kn * 3e-6, rel=1e-12)
        np.testing.assert_array_equal(law.normal_force(np.array([-1e-6, 0.0]), 7e-4, e_star), [0.0, 0.0])
    with pytest.raises(ValueError, match="valid: hertz, linear"):
        contact_law("spring")
    # validation follows the registry keys, not a list of its own
    monkeypatch.setitem(CONTACT_MODELS, "stiff", ContactLaw("stiff", linear.coefficients, linear.normal_force, "test"))
    assert CompressionSettings(contact_model="stiff").contact_model == "stiff"
    with pytest.raises(ValueError, match="valid: hertz, linear, stiff"):
        CompressionSettings(contact_model="soft")


@pytest.mark.parametrize("model", ["hertz", "linear"])
def test_wall_contact_equals_sphere_contact_with_same_effective_radius_and_mass(model):
    """A wall is a sphere of infinite radius and mass: a sphere (r, m) on a wall and two spheres of radius 2 r
    and mass 2 m (r_eff = r, m_eff = m) at the same overlap and relative motion get the same contact force and
    torque from the same routine (normal spring-dashpot, tangential spring with Coulomb cap, rolling)."""
    r, delta, box = 1e-3, 2e-6, 0.1
    mat = MAT.replace(rolling_friction=0.05)
    big = mat.replace(density=mat.density / 4)  # (2r)^3 rho / 4 = 2 r^3 rho: m_eff = m
    v = np.array([0.02, -0.01, -0.05])  # of the sphere relative to the wall (the wall is still)
    w = np.array([30.0, -20.0, 10.0])  # spin of the wall sphere
    eff = ("friction", "rolling-resistance")
    kw = dict(contact_model=model, wall_friction=mat.friction, local_damping=0.0)
    wall = engine([[0.0, 0.0, -box + r - delta]], [r], (mat,), effects=eff, box=box, **kw)
    dt = 0.5 * wall.dt
    wall = engine([[0.0, 0.0, -box + r - delta]], [r], (mat,), effects=eff, box=box, time_step=dt, **kw)
    wall.vel[0] = v
    wall.omg[0] = w
    # i above j, n = (x_j - x_i)/d = -z as for the bottom wall; v_i - v_j = v, 2r (w_i + w_j) = r w, w_i - w_j = w
    pair = engine([[0.0, 0.0, 2 * r - 0.5 * delta], [0.0, 0.0, -2 * r + 0.5 * delta]], [2 * r, 2 * r], (big,),
                  effects=eff, box=box, time_step=dt, **kw)
    vel = np.array([0.5 * v, -0.5 * v])
    omg = np.array([0.75 * w, -0.25 * w])
    pair.vel[:] = vel[pair.order]
    pair.omg[:] = omg[pair.order]
    wall.run(1)
    pair.run(1)
    e = np.flatnonzero(wall.wfn > 0)
    k = np.flatnonzero(pair.pfn > 0)
    assert e.size == 1 and k.size == 1
    e, k = e[0], k[0]
    i = pair.pi[k]
    sign = 1.0 if pair.order[i] == 0 else -1.0  # pf is the force on pair.pi[k]
    assert pair.pov[k] == pytest.approx(delta, rel=1e-9) and wall.wov[e] == pytest.approx(delta, rel=1e-9)
    # the overlaps agree to rounding of the positions; compare at the law's scaling with the overlap
    scale = (pair.pov[k] / wall.wov[e]) ** (1.5 if model == "hertz" else 1.0)
    assert pair.pfn[k] == pytest.approx(wall.wfn[e] * scale, rel=1e-9)
    f_wall = wall.wf[e]
    f_pair = sign * pair.pf[k]
    assert abs(f_wall[0]) > 1e-3 * wall.wfn[e]  # friction is loaded
    np.testing.assert_allclose(f_pair, f_wall, rtol=1e-9, atol=1e-12 * wall.wfn[e])
    # torque on the sphere: wall r c + m_r; pair sphere i would get r_i c + m_r with r_i = 2 r
    t_wall = wall.trq[0]
    t_pair = r * pair.pc[k] + sign * pair.pr[k]
    np.testing.assert_allclose(t_pair, t_wall, rtol=1e-9, atol=1e-12 * np.abs(t_wall).max())
