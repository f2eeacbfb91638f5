"""Numba kernels of the DEM time step, specialised on the contact law and the effect set.

``make_advance(contact_model, friction, gravity, rolling, parallel)`` returns a compiled time-stepping
kernel for one contact law (a key of ``dem.contact.CONTACT_MODELS``) and one effect set. The law's
``coefficients`` kernel is inlined and the flags are closure constants, so a disabled effect is removed at
compile time (no branch in the inner loop).

On-disk cache (issue 12): Numba keys a cached function by its qualified name and source line (index file
name) and, inside the index, by its bytecode and the pickled contents of its closure cells -- not by the
``parallel`` target option. Every variant therefore (i) closes over a ``VARIANT`` string naming the law, a
digest of the law module's source and every flag, parallel included, and (ii) gets its own ``__qualname__``
(``advance_hertz_f1g0r0p1``, one index file per variant). The law's ``coefficients`` dispatcher is handed
to the kernel as a per-variant global, not as a closure cell: a pickled dispatcher carries a random
per-process UUID, which would make the key differ in every process (no cache hit, ever).

One step: (1) pair forces row by row over the half Verlet list (particle i and its j > i; prange over
rows in the parallel variant, which needs no per-pair i index): the serial variant adds each contact into
``frc``/``trq`` of both particles in place, the parallel one stores it in the pair's own slots (the serial one
only in the call's last step, for the results; the normal force magnitudes ``pfn``, which nothing inside a call
reads, in the last step in both variants); a candidate that stays apart writes nothing; (2)-(4) one pass per particle: the gather over the incidence list
(parallel variant; no write races), gravity, the particle's wall contacts (wall candidates in a
per-particle CSR list, so this is parallel too and needs no atomics), semi-implicit Euler integration with
optional Cundall local damping and the Verlet check; the walls' contact forces are then summed over the
candidates in (particle, wall) order. Both variants sum a particle's contacts in ascending pair order,
then gravity, then its walls in wall order -- the order of the kernel before this layout -- so they give
bit-identical trajectories, and the same as before. (5) Servo walls; (6) the
servo-controlled periodic cell (only when some ``cell_mode`` is 1): each servo axis a has a length L_a with
its own velocity, driven like a servo wall by (sigma_aa - sigma_target) V / L_a, where sigma_aa is the
Love-Weber stress of the pair forces of this step, and the positions follow the affine map
x_a -> lo_a + (x_a - lo_a) L_a'/L_a. Particle velocities are relative to that affine flow (the streaming
part edot_a (x_a - lo_a) is not stored), so a contact sees v_i - v_j - edot (x) (x_j - x_i). Steps (1)
and (3) (the wall contacts) share one inlined contact routine, ``_contact``: a wall is a sphere of infinite radius and mass,
so a sphere-wall contact is the sphere-sphere contact with r_eff = r, m_eff = m. The kernel returns early
when some particle or wall moved more than half the skin since the last list build, so the caller can
rebuild it; with a servo cell the list's reference positions are remapped with the particles (the check is
on the non-affine displacement) and the cell strain since the build has its own bound ``cell_strain_max``.
"""
from __future__ import annotations

import hashlib
import inspect
import math
import sys
import types
from functools import lru_cache

import numpy as np
from llvmlite import ir as llvm_ir
from numba import njit, prange
from numba import types as nbt
from numba.extending import intrinsic

from .contact import contact_law

__all__ = ["make_advance", "diagnostics", "transfer_history", "incidence", "fma_is_native"]

#: compile options of the step kernels (issue 12, round 5): ``error_model="numpy"`` drops the zero check and
#: raise that Numba's default "python" model puts on every float division and ``%`` (a division by zero gives
#: inf/nan as in C; the arithmetic is unchanged: bit-identical results). No ``fastmath``: even the subset
#: {"contract", "arcp", "nsz", "afn"} (10 % less CPU time) made the serial and parallel variants differ in the
#: last bits (FMA contraction and reciprocals are chosen per code shape), see docs/dem.md
KERNEL_OPTIONS = dict(error_model="numpy", fastmath=set())


@intrinsic
def _fma(typingctx, a, b, c):
    """a b + c (float64) with one rounding: LLVM's ``llvm.fma`` (one vfmadd on an FMA CPU). Written out where the
    contact arithmetic wants it, so the serial and the parallel kernel round the same way by construction
    (the ``fastmath`` flag "contract" lets LLVM choose per code shape, which broke their bit identity).

    On a target without FMA instructions (an old x86-64, or ``NUMBA_CPU_NAME=generic``) LLVM lowers
    ``llvm.fma`` to a call of libm's correctly rounded ``fma``: the same results, bit for bit, but slower;
    :func:`fma_is_native` tells which one the kernels get."""
    if a != nbt.float64 or b != nbt.float64 or c != nbt.float64:
        return None

    def codegen(context, builder, signature, args):
        f64 = llvm_ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [f64], llvm_ir.FunctionType(f64, [f64, f64, f64]))
        return builder.call(fn, args)
    return nbt.float64(nbt.float64, nbt.float64, nbt.float64), codegen


def _fma_probe(a, b, c):  # pragma: no cover - jitted
    return _fma(a, b, c)


def fma_is_native() -> bool:
    """True when the kernels' fused multiply-adds (:func:`_fma`) compile to FMA instructions on this machine
    and Numba target (``NUMBA_CPU_NAME`` / ``NUMBA_CPU_FEATURES``), False when they become calls of libm's
    ``fma`` (same results, slower step: an old CPU or a portable ``generic`` target). Compiles a one-line
    probe with the kernels' options (not cached, ~0.2 s) and looks for the libm symbol in its assembly."""
    import re

    probe = njit(cache=False, **KERNEL_OPTIONS)(_fma_probe)
    probe(1.0, 2.0, 3.0)
    asm = probe.inspect_asm(probe.signatures[0])
    return re.search(r"\bfma\b", asm) is None


@njit(cache=True, inline="always")
def _sgn(v):  # pragma: no cover - jitted
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


@njit(inline="always")
def _contact(coefficients, friction, rolling, delta, r_eff, m_eff, e_star, g_star, zeta, mu, mu_r,
             nx, ny, nz, dvx, dvy, dvz, wx, wy, wz, ox, oy, oz, ux, uy, uz, dt):  # pragma: no cover - jitted
    """One contact of sphere i with body j (a sphere, or a wall = sphere of infinite radius and mass), Eq. (2)-(3).

    Args: the overlap delta > 0 (m), r_eff, m_eff and the pair constants E*, G*, zeta, mu, mu_r for the
    law's ``coefficients``; the unit normal n from i towards j; dv = v_i - v_j (m/s); w = r_i omega_i +
    r_j omega_j (m/s), so the contact point of i moves at dv + w x n relative to j's; the relative spin
    o = omega_i - omega_j (1/s, rolling only); the tangential spring u (m) of the last step; dt (s).
    ``friction`` and ``rolling`` are compile-time constants of the caller.

    Returns (f_n, f (3), u (3), c (3), m_r (3)): the normal force magnitude (>= 0, no tension), the total
    force on i (-f_n n + f_t), the updated tangential spring (projected onto the tangent plane, stretched
    by v_t dt, capped at Coulomb's mu f_n with the dashpot included), c = n x f_t (the friction torque on
    a sphere of radius r touching at r n is r c) and the rolling-resistance torque on i,
    -mu_r r_eff f_n omega/|omega|.
    """
    kn, kt, cn, ct = coefficients(delta, r_eff, m_eff, e_star, g_star, zeta)
    # fused multiply-adds (_fma) along the chain delta -> F_n -> F_t -> the Coulomb cap (round 8)
    vrx = _fma(wy, nz, _fma(-wz, ny, dvx))
    vry = _fma(wz, nx, _fma(-wx, nz, dvy))
    vrz = _fma(wx, ny, _fma(-wy, nx, dvz))
    vn = _fma(vrz, nz, _fma(vry, ny, vrx * nx))
    fn = _fma(kn, delta, cn * vn)
    if fn < 0.0:
        fn = 0.0
    fx = -fn * nx
    fy = -fn * ny
    fz = -fn * nz
    cx = 0.0
    cy = 0.0
    cz = 0.0
    if friction:
        vtx = _fma(-vn, nx, vrx)
        vty = _fma(-vn, ny, vry)
        vtz = _fma(-vn, nz, vrz)
        un = _fma(uz, nz, _fma(uy, ny, ux * nx))
        ux = _fma(vtx, dt, _fma(-un, nx, ux))
        uy = _fma(vty, dt, _fma(-un, ny, uy))
        uz = _fma(vtz, dt, _fma(-un, nz, uz))
        ftx = _fma(-kt, ux, -ct * vtx)
        fty = _fma(-kt, uy, -ct * vty)
        ftz = _fma(-kt, uz, -ct * vtz)
        ft2 = _fma(ftz, ftz, _fma(fty, fty, ftx * ftx))
        lim = mu * fn
        if ft2 > lim * lim:
            sc = lim / math.sqrt(ft2)
            ftx *= sc
            fty *= sc
            ftz *= sc
            if kt > 0.0:
                ux = -_fma(ct, vtx, ftx) / kt
                uy = -_fma(ct, vty, fty) / kt
                uz = -_fma(ct, vtz, ftz) / kt
            else:
                ux = 0.0
                uy = 0.0
                uz = 0.0
        fx = _fma(-fn, nx, ftx)
        fy = _fma(-fn, ny, fty)
        fz = _fma(-fn, nz, ftz)
        cx = _fma(ny, ftz, -nz * fty)
        cy = _fma(nz, ftx, -nx * ftz)
        cz = _fma(nx, fty, -ny * ftx)
    rx = 0.0
    ry = 0.0
    rz = 0.0
    if rolling:
        on = math.sqrt(ox * ox + oy * oy + oz * oz)
        if on > 0.0:
            mr = mu_r * r_eff * fn / on
            rx = -mr * ox
            ry = -mr * oy
            rz = -mr * oz
    return fn, fx, fy, fz, ux, uy, uz, cx, cy, cz, rx, ry, rz


def make_advance(contact_model: str, friction: bool, gravity: bool, rolling: bool, parallel: bool = True):
    """The time-stepping kernel for one contact law and effect set (compiled on first call, cached on disk).

    Args:
        contact_model: a key of ``dem.contact.CONTACT_MODELS``; anything else is a ValueError listing them.
        friction, gravity, rolling: effects compiled in (tangential spring + Coulomb, body force, rolling
            resistance).
        parallel: threaded variant; ``False`` gives a serial one (no thread launches per step: faster for
            small packings). The two have distinct on-disk cache entries.
    """
    law = contact_law(contact_model)
    return _build_advance(law.name, bool(friction), bool(gravity), bool(rolling), bool(parallel))


def _source_digest(func) -> str:
    """Digest of the source of the module defining the jitted ``func`` (inlined code does not reach Numba's
    own staleness check, which only looks at the file of the cached function)."""
    mod = sys.modules[getattr(func, "py_func", func).__module__]
    return hashlib.sha256(inspect.getsource(mod).encode()).hexdigest()[:16]


@lru_cache(maxsize=None)
def _build_advance(name: str, friction: bool, gravity: bool, rolling: bool, parallel: bool):
    law = contact_law(name)
    FRICTION, GRAVITY, ROLLING = friction, gravity, rolling
    # serial variant: the pair loop adds each contact straight into frc/trq of both particles (no gather pass);
    # every particle's sum runs over its pairs in ascending k, as the gather does, so the two are bit-identical
    SCATTER = not parallel
    flags = f"f{int(friction)}g{int(gravity)}r{int(rolling)}p{int(parallel)}"
    # part of the cache key: law, its source, every flag (parallel included)
    VARIANT = f"{name}:{_source_digest(law.coefficients)}:{flags}:{sorted(KERNEL_OPTIONS['fastmath'])}"

    def advance(n_steps, dt, pos, vel, omg, frc, trq, rad, mass, inv_inertia, mat, ptab, wtab,
                ptr, pj, shear, pf, pc, pr, pfn, pov, inc_ptr, inc_idx,
                wptr, ww, wshear, wf, wfn, wov,
                wall_pos, wall_vel, wall_mass, wall_mode, target, wall_force, lo, length, periodic,
                grav, servo_gain, damp, wall_damp, vmax, ref_pos, ref_wall, half_skin2,
                cell_mode, cell_vel, cell_mass, cell_stress, cell_vmax, ref_length,
                cell_strain_max):  # pragma: no cover
        _variant = VARIANT  # noqa: F841 (a closure cell: keys the on-disk cache entry)
        # _coefficients (the law's kernel) is a global of each variant's own namespace, set below
        n = pos.shape[0]
        nw = ww.shape[0]
        done = 0
        moved = 0
        cell_on = cell_mode[0] == 1 or cell_mode[1] == 1 or cell_mode[2] == 1
        for _step in range(n_steps):
            # the serial variant stores the per-pair forces (pf, pc, pr, pfn) only in the call's last step:
            # nothing inside the call reads them, and a call that returns early is followed by a list rebuild;
            # the parallel variant stores pf, pc, pr every step (the gather reads them) but pfn in the last one only
            # (issue 12 round 10: 8 B of stores fewer per touching pair and step)
            last = _step == n_steps - 1
            for a in range(3):
                if not periodic[a]:
                    lo[a] = wall_pos[2 * a]
                    length[a] = wall_pos[2 * a + 1] - wall_pos[2 * a]
            lx, ly, lz = length[0], length[1], length[2]
            px, py, pz = periodic[0], periodic[1], periodic[2]
            # affine strain rate of a servo-controlled periodic cell (0 elsewhere): velocities are relative
            # to the affine flow, so a contact's relative velocity is v_i - v_j - edot (x) (x_j - x_i)
            ex = cell_vel[0] / lx
            ey = cell_vel[1] / ly
            ez = cell_vel[2] / lz
            sxx = 0.0
            syy = 0.0
            szz = 0.0
            if SCATTER:
                for p in range(n):
                    frc[p, 0] = 0.0
                    frc[p, 1] = 0.0
                    frc[p, 2] = 0.0
                    trq[p, 0] = 0.0
                    trq[p, 1] = 0.0
                    trq[p, 2] = 0.0
            # (1) pair forces, row by row of the half list: the i side is summed in registers, the j side is
            # added into frc/trq straight away (serial) or stored per pair for the gather (parallel)
            for i in prange(n):
                xi = pos[i, 0]
                yi = pos[i, 1]
                zi = pos[i, 2]
                ri = rad[i]
                mi = mass[i]
                ma = mat[i]
                vix = vel[i, 0]
                viy = vel[i, 1]
                viz = vel[i, 2]
                oix = omg[i, 0]
                oiy = omg[i, 1]
                oiz = omg[i, 2]
                for k in range(ptr[i], ptr[i + 1]):
                    j = pj[k]
                    dx = pos[j, 0] - xi
                    dy = pos[j, 1] - yi
                    dz = pos[j, 2] - zi
                    if px:
                        dx -= lx * math.floor(dx / lx + 0.5)
                    if py:
                        dy -= ly * math.floor(dy / ly + 0.5)
                    if pz:
                        dz -= lz * math.floor(dz / lz + 0.5)
                    d2 = _fma(dz, dz, _fma(dy, dy, dx * dx))
                    rj = rad[j]
                    s = ri + rj
                    if d2 >= s * s:
                        # cheap rejection: a candidate that did not touch in the last step (pov <= 0) has zero
                        # force entries already (a rebuild starts them at zero) and keeps its last gap, so
                        # nothing is written; one that just separated gets zero forces and its gap; the shear
                        # history is cleared only where some is left (e.g. carried over by a rebuild)
                        # (serial: forces stored in an earlier call's last step are cleared in this call's)
                        if (not SCATTER and pov[k] > 0.0) or (SCATTER and last and pfn[k] != 0.0):
                            pf[k, 0] = 0.0
                            pf[k, 1] = 0.0
                            pf[k, 2] = 0.0
                            if FRICTION:
                                pc[k, 0] = 0.0
                                pc[k, 1] = 0.0
                                pc[k, 2] = 0.0
                            if ROLLING:
                                pr[k, 0] = 0.0
                                pr[k, 1] = 0.0
                                pr[k, 2] = 0.0
                        if last and pfn[k] != 0.0:  # pfn: stored in a call's last step only (both variants)
                            pfn[k] = 0.0
                        if pov[k] > 0.0:
                            pov[k] = s - math.sqrt(d2)
                        if FRICTION:
                            if shear[k, 0] != 0.0 or shear[k, 1] != 0.0 or shear[k, 2] != 0.0:
                                shear[k, 0] = 0.0
                                shear[k, 1] = 0.0
                                shear[k, 2] = 0.0
                        continue
                    d = math.sqrt(d2)
                    mj = mass[j]
                    mb = mat[j]
                    fn, fx, fy, fz, ux, uy, uz, cx, cy, cz, rx, ry, rz = _contact(
                        _coefficients, FRICTION, ROLLING, s - d, ri * rj / s, mi * mj / (mi + mj),
                        ptab[ma, mb, 0], ptab[ma, mb, 1], ptab[ma, mb, 2], ptab[ma, mb, 3], ptab[ma, mb, 4],
                        dx / d, dy / d, dz / d,
                        vix - vel[j, 0] - ex * dx, viy - vel[j, 1] - ey * dy, viz - vel[j, 2] - ez * dz,
                        ri * oix + rj * omg[j, 0], ri * oiy + rj * omg[j, 1], ri * oiz + rj * omg[j, 2],
                        oix - omg[j, 0], oiy - omg[j, 1], oiz - omg[j, 2],
                        shear[k, 0], shear[k, 1], shear[k, 2], dt)
                    if FRICTION:
                        shear[k, 0] = ux
                        shear[k, 1] = uy
                        shear[k, 2] = uz
                    if SCATTER:
                        frc[i, 0] += fx
                        frc[i, 1] += fy
                        frc[i, 2] += fz
                        if ROLLING:
                            trq[i, 0] += rx
                            trq[i, 1] += ry
                            trq[i, 2] += rz
                        if FRICTION:
                            trq[i, 0] += ri * cx
                            trq[i, 1] += ri * cy
                            trq[i, 2] += ri * cz
                        frc[j, 0] -= fx
                        frc[j, 1] -= fy
                        frc[j, 2] -= fz
                        if ROLLING:
                            trq[j, 0] -= rx
                            trq[j, 1] -= ry
                            trq[j, 2] -= rz
                        if FRICTION:
                            trq[j, 0] += rj * cx
                            trq[j, 1] += rj * cy
                            trq[j, 2] += rj * cz
                    if not SCATTER or last:  # the gather's input (parallel) and the results (both)
                        if FRICTION:
                            pc[k, 0] = cx
                            pc[k, 1] = cy
                            pc[k, 2] = cz
                        if ROLLING:
                            pr[k, 0] = rx
                            pr[k, 1] = ry
                            pr[k, 2] = rz
                        pf[k, 0] = fx
                        pf[k, 1] = fy
                        pf[k, 2] = fz
                    if last:  # both variants: nothing inside the call reads pfn (the gather reads pf, pc, pr)
                        pfn[k] = fn
                    pov[k] = s - d
                    sxx += fx * dx  # Love-Weber diagonal: the force on j (-f) times the branch x_j - x_i
                    syy += fy * dy
                    szz += fz * dz
            vol = lx * ly * lz
            cell_stress[0] = -sxx / vol
            cell_stress[1] = -syy / vol
            cell_stress[2] = -szz / vol
            # (2)-(4) one pass per particle: the j-side gather (parallel variant; j side first, then the i side,
            # the serial variant's order), gravity, its wall contacts (a wall is a sphere of infinite radius and
            # mass: r_eff = r, m_eff = m), integration and the Verlet check
            moved = 0
            for p in prange(n):
                r = rad[p]
                mp = mass[p]
                if SCATTER:
                    fx = frc[p, 0]
                    fy = frc[p, 1]
                    fz = frc[p, 2]
                    tx = trq[p, 0]
                    ty = trq[p, 1]
                    tz = trq[p, 2]
                else:
                    fx = 0.0
                    fy = 0.0
                    fz = 0.0
                    tx = 0.0
                    ty = 0.0
                    tz = 0.0
                    for e in range(inc_ptr[p], inc_ptr[p + 1]):  # every incident pair, ascending k (the serial order)
                        k = inc_idx[e]
                        if k >= 0:
                            fx += pf[k, 0]
                            fy += pf[k, 1]
                            fz += pf[k, 2]
                            if ROLLING:
                                tx += pr[k, 0]
                                ty += pr[k, 1]
                                tz += pr[k, 2]
                        else:
                            k = -k - 1
                            fx -= pf[k, 0]
                            fy -= pf[k, 1]
                            fz -= pf[k, 2]
                            if ROLLING:
                                tx -= pr[k, 0]
                                ty -= pr[k, 1]
                                tz -= pr[k, 2]
                        if FRICTION:
                            tx += r * pc[k, 0]
                            ty += r * pc[k, 1]
                            tz += r * pc[k, 2]
                if GRAVITY:
                    fx += mp * grav[0]
                    fy += mp * grav[1]
                    fz += mp * grav[2]
                for e in range(wptr[p], wptr[p + 1]):
                    w = ww[e]
                    a = w // 2
                    if w % 2 == 0:
                        h = pos[p, a] - wall_pos[w]
                        sg = -1.0
                    else:
                        h = wall_pos[w] - pos[p, a]
                        sg = 1.0
                    delta = r - h
                    wov[e] = delta
                    if delta <= 0.0:
                        wfn[e] = 0.0
                        wf[e, 0] = 0.0
                        wf[e, 1] = 0.0
                        wf[e, 2] = 0.0
                        if FRICTION:
                            wshear[e, 0] = 0.0
                            wshear[e, 1] = 0.0
                            wshear[e, 2] = 0.0
                        continue
                    nx = 0.0
                    ny = 0.0
                    nz = 0.0
                    dvx = vel[p, 0]
                    dvy = vel[p, 1]
                    dvz = vel[p, 2]
                    if a == 0:
                        nx = sg
                        dvx -= wall_vel[w]
                    elif a == 1:
                        ny = sg
                        dvy -= wall_vel[w]
                    else:
                        nz = sg
                        dvz -= wall_vel[w]
                    ma = mat[p]
                    fn, gx, gy, gz, ux, uy, uz, cx, cy, cz, rx, ry, rz = _contact(
                        _coefficients, FRICTION, ROLLING, delta, r, mp,
                        wtab[ma, 0], wtab[ma, 1], wtab[ma, 2], wtab[ma, 3], wtab[ma, 4],
                        nx, ny, nz, dvx, dvy, dvz, r * omg[p, 0], r * omg[p, 1], r * omg[p, 2],
                        omg[p, 0], omg[p, 1], omg[p, 2], wshear[e, 0], wshear[e, 1], wshear[e, 2], dt)
                    if FRICTION:
                        wshear[e, 0] = ux
                        wshear[e, 1] = uy
                        wshear[e, 2] = uz
                        tx += r * cx
                        ty += r * cy
                        tz += r * cz
                    if ROLLING:
                        tx += rx
                        ty += ry
                        tz += rz
                    fx += gx
                    fy += gy
                    fz += gz
                    wf[e, 0] = gx
                    wf[e, 1] = gy
                    wf[e, 2] = gz
                    wfn[e] = fn
                frc[p, 0] = fx
                frc[p, 1] = fy
                frc[p, 2] = fz
                trq[p, 0] = tx
                trq[p, 1] = ty
                trq[p, 2] = tz
                # semi-implicit Euler with optional Cundall local damping
                im = 1.0 / mp
                ii = inv_inertia[p]
                if damp > 0.0:
                    fx -= damp * abs(fx) * _sgn(vel[p, 0])
                    fy -= damp * abs(fy) * _sgn(vel[p, 1])
                    fz -= damp * abs(fz) * _sgn(vel[p, 2])
                    tx -= damp * abs(tx) * _sgn(omg[p, 0])
                    ty -= damp * abs(ty) * _sgn(omg[p, 1])
                    tz -= damp * abs(tz) * _sgn(omg[p, 2])
                v0 = vel[p, 0] + fx * im * dt
                v1 = vel[p, 1] + fy * im * dt
                v2 = vel[p, 2] + fz * im * dt
                vel[p, 0] = v0
                vel[p, 1] = v1
                vel[p, 2] = v2
                omg[p, 0] += tx * ii * dt
                omg[p, 1] += ty * ii * dt
                omg[p, 2] += tz * ii * dt
                q0 = pos[p, 0] + v0 * dt
                q1 = pos[p, 1] + v1 * dt
                q2 = pos[p, 2] + v2 * dt
                pos[p, 0] = q0
                pos[p, 1] = q1
                pos[p, 2] = q2
                d0 = q0 - ref_pos[p, 0]
                d1 = q1 - ref_pos[p, 1]
                dd2 = q2 - ref_pos[p, 2]
                if d0 * d0 + d1 * d1 + dd2 * dd2 > half_skin2:
                    moved += 1
            # the walls' contact forces, summed over the candidates in (particle, wall) order
            for w in range(6):
                wall_force[w] = 0.0
            for e in range(nw):
                wall_force[ww[e]] += wfn[e]
            # (5) servo walls: m_w dv_out/dt = g (F_contact - sigma A), |v| <= vmax
            for w in range(6):
                if wall_mode[w] != 1:
                    continue
                a = w // 2
                area = 1.0
                for b in range(3):
                    if b != a:
                        area *= length[b]
                fnet = servo_gain * (wall_force[w] - target[a] * area)
                og = -1.0 if w % 2 == 0 else 1.0
                vout = wall_vel[w] * og
                if wall_damp > 0.0:
                    fnet -= wall_damp * abs(fnet) * _sgn(vout)
                vout += fnet / wall_mass[w] * dt
                if vout > vmax:
                    vout = vmax
                elif vout < -vmax:
                    vout = -vmax
                wall_vel[w] = vout * og
                wall_pos[w] += wall_vel[w] * dt
                dw = wall_pos[w] - ref_wall[w]
                if dw * dw > half_skin2:
                    moved += 1
            # (6) servo-controlled periodic cell: m_c dL/dt' = g (sigma_aa - sigma) V / L_a, |dL/dt| <= cell_vmax;
            # positions (and the list's reference positions) follow the affine map x -> lo + (x - lo) L'/L
            if cell_on:
                s0 = 1.0
                s1 = 1.0
                s2 = 1.0
                for a in range(3):
                    if cell_mode[a] != 1:
                        continue
                    la = length[a]
                    fnet = servo_gain * (cell_stress[a] - target[a]) * (vol / la)
                    u = cell_vel[a]
                    if wall_damp > 0.0:
                        fnet -= wall_damp * abs(fnet) * _sgn(u)
                    u += fnet / cell_mass[a] * dt
                    if u > cell_vmax:
                        u = cell_vmax
                    elif u < -cell_vmax:
                        u = -cell_vmax
                    cell_vel[a] = u
                    sc = 1.0 + u * dt / la
                    length[a] = la * sc
                    if a == 0:
                        s0 = sc
                    elif a == 1:
                        s1 = sc
                    else:
                        s2 = sc
                    if abs(length[a] / ref_length[a] - 1.0) > cell_strain_max:
                        moved += 1
                l0 = lo[0]
                l1 = lo[1]
                l2 = lo[2]
                for p in prange(n):
                    pos[p, 0] = l0 + (pos[p, 0] - l0) * s0
                    pos[p, 1] = l1 + (pos[p, 1] - l1) * s1
                    pos[p, 2] = l2 + (pos[p, 2] - l2) * s2
                    ref_pos[p, 0] = l0 + (ref_pos[p, 0] - l0) * s0
                    ref_pos[p, 1] = l1 + (ref_pos[p, 1] - l1) * s1
                    ref_pos[p, 2] = l2 + (ref_pos[p, 2] - l2) * s2
            done += 1
            if moved > 0:
                break
        return done, moved

    # the same code with the law's coefficients as a global of its own (see the module docstring)
    glob = dict(globals())
    glob["_coefficients"] = law.coefficients
    fn = types.FunctionType(advance.__code__, glob, advance.__name__, advance.__defaults__, advance.__closure__)
    fn.__qualname__ = f"advance_{name}_{flags}"
    fn.__doc__ = f"DEM time step: {law.description}; {flags}."
    return njit(cache=True, parallel=parallel, **KERNEL_OPTIONS)(fn)


@njit(cache=True, parallel=True)
def diagnostics(frc, vel, omg, mass, inv_inertia, pf, pfn, pov, wfn, wov, ptr, pj, wptr):  # pragma: no cover
    """Convergence measures: (sum |F_i| (N), kinetic energy of all particles (J), kinetic energy of the
    particles with >= 2 force-carrying contacts (J), sum |f_c| (N), n_contacts, sum f_n delta (J)).
    ``ptr``, ``pj``: the half pair list (CSR); ``wptr``: the per-particle rows of the wall candidates."""
    n = frc.shape[0]
    touch = np.zeros(n, np.int64)
    for i in range(n):  # contacts per particle, both sides of every pair and its walls
        for k in range(ptr[i], ptr[i + 1]):
            if pfn[k] > 0.0:
                touch[i] += 1
                touch[pj[k]] += 1
        for e in range(wptr[i], wptr[i + 1]):
            if wfn[e] > 0.0:
                touch[i] += 1
    sf = 0.0
    ke = 0.0
    kec = 0.0
    for p in prange(n):
        sf += math.sqrt(frc[p, 0] ** 2 + frc[p, 1] ** 2 + frc[p, 2] ** 2)
        e_p = 0.5 * mass[p] * (vel[p, 0] ** 2 + vel[p, 1] ** 2 + vel[p, 2] ** 2) + \
            0.5 * (omg[p, 0] ** 2 + omg[p, 1] ** 2 + omg[p, 2] ** 2) / inv_inertia[p]
        ke += e_p
        if touch[p] >= 2:
            kec += e_p
    sc = 0.0
    nc = 0
    work = 0.0
    for k in prange(pfn.shape[0]):
        if pfn[k] > 0.0:
            sc += math.sqrt(pf[k, 0] ** 2 + pf[k, 1] ** 2 + pf[k, 2] ** 2)
            nc += 1
            work += pfn[k] * pov[k]
    for e in range(wfn.shape[0]):
        if wfn[e] > 0.0:
            sc += wfn[e]
            nc += 1
            work += wfn[e] * wov[e]
    return sf, ke, kec, sc, nc, work


@njit(cache=True, parallel=True)
def transfer_history(old_ptr, old_j, old_shear, new_ptr, new_j, new_shear):  # pragma: no cover - jitted
    """Copy the tangential spring of every pair present in both sorted CSR lists (merge per row)."""
    n = new_ptr.shape[0] - 1
    for i in prange(n):
        a = old_ptr[i]
        ae = old_ptr[i + 1]
        for k in range(new_ptr[i], new_ptr[i + 1]):
            jj = new_j[k]
            while a < ae and old_j[a] < jj:
                a += 1
            if a < ae and old_j[a] == jj:
                new_shear[k, 0] = old_shear[a, 0]
                new_shear[k, 1] = old_shear[a, 1]
                new_shear[k, 2] = old_shear[a, 2]
            else:
                new_shear[k, 0] = 0.0
                new_shear[k, 1] = 0.0
                new_shear[k, 2] = 0.0


@njit(cache=True)
def incidence(n, pi, pj):  # pragma: no cover - jitted
    """Per-particle list of incident pairs: k for the i side, -(k + 1) for the j side (CSR)."""
    cnt = np.zeros(n + 1, np.int64)
    for k in range(pi.shape[0]):
        cnt[pi[k] + 1] += 1
        cnt[pj[k] + 1] += 1
    for p in range(n):
        cnt[p + 1] += cnt[p]
    fill = cnt[:-1].copy()
    idx = np.empty(cnt[n], np.int64)
    for k in range(pi.shape[0]):
        idx[fill[pi[k]]] = k
        fill[pi[k]] += 1
        idx[fill[pj[k]]] = -k - 1
        fill[pj[k]] += 1
    return cnt, idx

