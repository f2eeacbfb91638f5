"""Every kernel against a short NumPy reference on small inputs."""
import math

import numpy as np
import pytest

from dem import get_material
from dem.contact import damping_ratio, effective_moduli
from dem.kernels import incidence, transfer_history

from dem_test_helpers import engine, unsort

MAT = get_material("zhang2011")


def _reference_forces(pos, vel, omg, rad, mass, mat, dt, g):
    """One step of Eq. (2)-(3), Hertz-Mindlin, zero initial tangential springs, frictionless walls far away."""
    e, gs = effective_moduli(mat, mat)
    z = damping_ratio(mat.restitution)
    n = len(rad)
    F = mass[:, None] * g[None, :]
    T = np.zeros((n, 3))
    for i in range(n):
        for j in range(i + 1, n):
            l = pos[j] - pos[i]
            d = np.linalg.norm(l)
            delta = rad[i] + rad[j] - d
            if delta <= 0:
                continue
            nn = l / d
            re = rad[i] * rad[j] / (rad[i] + rad[j])
            me = mass[i] * mass[j] / (mass[i] + mass[j])
            sq = math.sqrt(re * delta)
            kn, kt = 4 / 3 * e * sq, 8 * gs * sq
            cn = 2 * math.sqrt(5 / 6) * z * math.sqrt(2 * e * sq * me)
            ct = 2 * math.sqrt(5 / 6) * z * math.sqrt(kt * me)
            vr = vel[i] - vel[j] + np.cross(rad[i] * omg[i] + rad[j] * omg[j], nn)
            vn = vr @ nn
            fn = max(kn * delta + cn * vn, 0.0)
            vt = vr - vn * nn
            ft = -kt * (vt * dt) - ct * vt
            if np.linalg.norm(ft) > mat.friction * fn:
                ft *= mat.friction * fn / np.linalg.norm(ft)
            fi = -fn * nn + ft
            F[i] += fi
            F[j] -= fi
            c = np.cross(nn, ft)
            T[i] += rad[i] * c
            T[j] += rad[j] * c
    return F, T


@pytest.mark.parametrize("parallel", [False, True])
def test_force_kernel_matches_numpy_reference(parallel):
    rng = np.random.default_rng(3)
    n = 40
    rad = rng.uniform(0.8e-3, 1.6e-3, n)
    pos = rng.random((n, 3)) * 6e-3
    vel = rng.normal(0, 0.05, (n, 3))
    omg = rng.normal(0, 30.0, (n, 3))
    g = np.array([0.0, 0.0, -9.81])
    eng = engine(pos, rad, (MAT,), effects=("friction", "gravity"), gravity=tuple(g),
                 parallel_min_particles=1 if parallel else 10**9)
    eng.vel[:] = vel[eng.order]
    eng.omg[:] = omg[eng.order]
    eng.run(1)
    mass = MAT.density * 4 / 3 * np.pi * rad ** 3
    F, T = _reference_forces(pos, vel, omg, rad, mass, MAT, eng.dt, g)
    assert (eng.pfn > 0).sum() > 20
    scale = np.abs(F).max()
    np.testing.assert_allclose(unsort(eng, eng.frc), F, rtol=0, atol=1e-11 * scale)
    np.testing.assert_allclose(unsort(eng, eng.trq), T, rtol=0, atol=1e-11 * np.abs(T).max())
    # semi-implicit Euler: v1 = v0 + F/m dt, x1 = x0 + v1 dt
    v1 = vel + F / mass[:, None] * eng.dt
    np.testing.assert_allclose(unsort(eng, eng.vel), v1, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(unsort(eng, eng.pos), pos + v1 * eng.dt, rtol=1e-13, atol=1e-16)


def test_incidence_lists_every_pair_on_both_sides():
    pi = np.array([0, 0, 1, 3], np.int64)
    pj = np.array([1, 2, 3, 4], np.int64)
    ptr, idx = incidence(5, pi, pj)
    rows = [sorted(idx[ptr[p]:ptr[p + 1]].tolist()) for p in range(5)]
    assert rows == [[0, 1], [-1, 2], [-2], [-3, 3], [-4]]


def test_transfer_history_keeps_springs_of_surviving_pairs():
    old_ptr = np.array([0, 2, 3, 3], np.int64)
    old_j = np.array([1, 2, 2], np.int64)
    old_s = np.arange(9, dtype=float).reshape(3, 3)
    new_ptr = np.array([0, 1, 3, 3], np.int64)
    new_j = np.array([2, 0 + 2, 2], np.int64)[[0, 1, 2]]
    new_j = np.array([2, 2, 2], np.int64)  # rows: 0 -> {2}; 1 -> {2, 2 (dummy dup)}
    new_j = np.array([2, 2], np.int64)
    new_ptr = np.array([0, 1, 2, 2], np.int64)
    new_s = np.full((2, 3), -1.0)
    transfer_history(old_ptr, old_j, old_s, new_ptr, new_j, new_s)
    np.testing.assert_array_equal(new_s, [old_s[1], old_s[2]])
    new_j = np.array([0 + 3 - 3 + 1, 2], np.int64)  # 0 -> {1}: old (0,1); 1 -> {2}
    new_s = np.full((2, 3), -1.0)
    transfer_history(old_ptr, old_j, old_s, new_ptr, new_j, new_s)
    np.testing.assert_array_equal(new_s, [old_s[0], old_s[2]])
    new_s = np.full((1, 3), -1.0)
    transfer_history(old_ptr, old_j, old_s, np.array([0, 0, 1, 1], np.int64), np.array([3], np.int64), new_s)
    np.testing.assert_array_equal(new_s, [[0.0, 0.0, 0.0]])  # a new pair starts unstretched


def test_tangential_history_survives_a_list_rebuild():
    r = 1e-3
    eng = engine([[0, 0, 0], [2 * r - 1e-6, 0, 0]], [r, r], (MAT,), effects=("friction",))
    v = np.zeros((2, 3))
    v[1, 1] = 1e-2
    eng.vel[:] = v[eng.order]
    eng.run(3)
    before = eng.shear[eng.pfn > 0].copy()
    assert np.abs(before).max() > 0
    eng.rebuild()
    eng.pfn[:] = np.nan
    assert np.array_equal(eng.shear, before)


@pytest.mark.parametrize("rebuild_first", [False, True])
def test_separating_pair_loses_force_and_shear_history(rebuild_first):
    # the non-touching branch writes only what is non-zero: a pair that separates right after a rebuild
    # (history carried over, pov reset) must still lose its spring, and its force entries must be zero
    r = 1e-3
    eng = engine([[0, 0, 0], [2 * r - 1e-6, 0, 0]], [r, r], (MAT,), effects=("friction",))
    v = np.zeros((2, 3))
    v[1, 1] = 1e-2
    eng.vel[:] = v[eng.order]
    eng.run(3)
    assert np.abs(eng.shear).max() > 0 and eng.pfn.max() > 0
    if rebuild_first:
        eng.rebuild()
    eng.pos[:, 0] = np.array([0.0, 2 * r + 1e-5])[eng.order]  # engine order; a gap of 10 um
    eng.vel[:] = 0.0
    eng.run(1)
    assert not eng.shear.any() and not eng.pf.any() and not eng.pc.any() and not eng.pfn.any()
    if rebuild_first:  # a candidate apart since the build keeps the build's marker (no gap computed)
        assert np.all(eng.pov < 0.0)
    else:  # a pair that separated in this step records its gap
        np.testing.assert_allclose(eng.pov, -1e-5, rtol=1e-6)


# the rolling and frictionless variants each compile two more kernels (~1.5 min on 2 cores): slow
@pytest.mark.parametrize("effects", [("friction", "gravity"),
                                     pytest.param(("friction", "rolling-resistance"), marks=pytest.mark.slow),
                                     pytest.param((), marks=pytest.mark.slow)])
def test_serial_scatter_and_parallel_gather_give_identical_trajectories(effects):
    """The serial kernel adds each contact into both particles in the pair loop, the parallel one gathers per
    particle: both sum a particle's contacts in ascending pair order, so positions, velocities, springs and the
    per-pair forces (the serial kernel stores them in a call's last step only) agree bit for bit (damping, walls
    and list rebuilds included)."""
    rng = np.random.default_rng(5)
    n = 60
    rad = rng.uniform(0.8e-3, 1.2e-3, n)
    pos = rng.random((n, 3)) * 5e-3 - 2.5e-3
    out = []
    for parallel in (False, True):
        # (the real masses: with round 11's density scaling the rolling variant's gas has no contact left at step 300)
        eng = engine(pos, rad, (MAT,), effects=effects, box=3.2e-3, local_damping=0.3, wall_friction=0.3,
                     parallel_min_particles=1 if parallel else 10**9, mass_scaling_radius_factor=None)
        eng.vel[:] = rng.normal(0, 0.05, (n, 3)) if not out else out[0]["v0"]
        v0 = eng.vel.copy()
        eng.run_steps(300)
        assert eng.advance.targetoptions.get("parallel", False) == parallel
        out.append({"v0": v0, "pos": eng.pos.copy(), "vel": eng.vel.copy(), "omg": eng.omg.copy(),
                    "shear": eng.shear.copy(), "pfn": eng.pfn.copy(), "pf": eng.pf.copy(), "pc": eng.pc.copy(),
                    "builds": eng.n_rebuilds})
    a, b = out
    assert (a["pfn"] > 0).sum() > 30
    for k in ("pos", "vel", "omg", "shear", "pfn", "pf", "pc"):
        assert np.array_equal(a[k], b[k]), k
    assert a["builds"] == b["builds"]


def test_resorting_at_rebuilds_keeps_the_trajectory_in_the_callers_order():
    """Re-sorting by cell at list rebuilds (every per-particle array, the springs and ``order`` permuted) gives
    the packing of a run without re-sorting, to round-off (a particle's contacts are summed in another order),
    and every result goes back to the caller's numbering: positions, contacts and their forces, springs."""
    from dem.compress import _network_from_pairs
    from dem.simulate import _capture

    rng = np.random.default_rng(11)  # a dense gas: 125 spheres from a jittered lattice, 4 m/s, many list builds
    g = np.stack(np.meshgrid(*[np.arange(5)] * 3, indexing="ij"), -1).reshape(-1, 3)
    pos = (g - 2.0) * 2.2e-3 + rng.uniform(-1e-4, 1e-4, (g.shape[0], 3))
    rad = rng.uniform(1.0e-3, 1.1e-3, g.shape[0])
    vel = rng.normal(0.0, 4.0, (g.shape[0], 3))
    out = []
    for disorder in (math.inf, 0.0, None):  # 0: at every rebuild; None: the engine's default (1 %)
        eng = engine(pos, rad, (MAT,), effects=("friction", "gravity"), box=5.6e-3, wall_friction=0.3,
                     local_damping=0.05, skin_factor=0.05)
        if disorder is not None:
            eng.resort_disorder = disorder
        eng.vel[:] = vel[eng.order]
        eng.run_steps(2000)
        net, fvec, wfvec = _network_from_pairs(eng.pos.shape[0], eng.order, eng.pos, eng.rad, eng.length,
                                               eng.periodic, eng.pi, eng.pj, eng.pfn, eng.pov, eng.pf, eng.wp,
                                               eng.ww, eng.wfn, eng.wov, eng.wf, eng.wall_pos)
        st = _capture(eng, eng.packing, 0.0, 0)
        out.append(dict(eng=eng, pos=unsort(eng, eng.pos), vel=unsort(eng, eng.vel), net=net, fvec=fvec,
                        wfvec=wfvec, st=st))
    a = out[0]
    assert a["eng"].n_resorts == 0
    assert out[1]["eng"].n_resorts >= 2 and out[2]["eng"].n_resorts >= 1
    for b in out[1:]:
        assert not np.array_equal(a["eng"].order, b["eng"].order)
        assert a["eng"].n_rebuilds == b["eng"].n_rebuilds >= 20
        assert a["net"].n_contacts >= 5 and a["net"].n_wall_contacts >= 2
        np.testing.assert_allclose(b["pos"], a["pos"], rtol=0, atol=1e-9 * rad.mean())
        np.testing.assert_allclose(b["vel"], a["vel"], rtol=0, atol=1e-8 * np.abs(a["vel"]).max())
        for k in ("i", "j", "wall_particle", "wall_id"):
            assert np.array_equal(getattr(a["net"], k), getattr(b["net"], k)), k
        np.testing.assert_allclose(b["fvec"], a["fvec"], rtol=0, atol=1e-8 * np.abs(a["fvec"]).max())
        np.testing.assert_allclose(b["wfvec"], a["wfvec"], rtol=0, atol=1e-8 * np.abs(a["wfvec"]).max())
        sa, sb = (np.lexsort((x["st"].shear_pairs[:, 1], x["st"].shear_pairs[:, 0])) for x in (a, b))
        assert np.array_equal(a["st"].shear_pairs[sa], b["st"].shear_pairs[sb])
        assert a["st"].shear.shape[0] >= 5
        np.testing.assert_allclose(b["st"].shear[sb], a["st"].shear[sa], rtol=0,
                                   atol=1e-8 * np.abs(a["st"].shear).max())
        np.testing.assert_allclose(b["st"].velocities, a["vel"], rtol=0, atol=1e-8 * np.abs(a["vel"]).max())
