"""The spin term of the adaptive step's contact limit (issue 12 round 9, ``spin_time_step_limit``): a sphere's
rotation on its tangential springs, I_p / (r_p^2 sum_c k_t,c) with the Mindlin k_t = 8 G* sqrt(R* delta), against
exact lattice answers, and where it applies (by default in each settling stage once it has stalled since its
highest check, round 10; frictional packings only)."""
import math

import numpy as np
import pytest

from dem import CompressionSettings, get_material, simple_cubic
from dem.contact import pair_tables

MAT = get_material("zhang2011")


def _squeezed_cubic(r=1e-3, delta=2e-7):
    """A periodic 3^3 simple cubic lattice at spacing a = 2r - delta: 6 contacts per sphere, each of overlap delta."""
    a = 2 * r - delta
    p = simple_cubic((3, 3, 3), r, periodic=(True, True, True))
    return type(p)(p.positions * (a / (2 * r)), p.radii, p.box_lo * (a / (2 * r)), p.box_hi * (a / (2 * r)),
                   p.periodic)


def _control(packing, settings, mech=frozenset({"friction"}), phase=None):
    from dem.compress import PHASES, _Engine, _PhaseLog, _TimeStepControl

    eng = _Engine(packing, (MAT,), np.full(3, 1e5), mech, settings)
    eng.run(1)
    log = None
    if phase is not None:
        log = _PhaseLog(settings)
        log.phase = PHASES.index(phase)
    return eng, _TimeStepControl(eng, settings, log)


def test_the_spin_limit_of_a_cubic_lattice_is_its_moment_of_inertia_over_six_mindlin_springs():
    """Every sphere of the lattice has 6 contacts of k_t = 8 G* sqrt(R* delta) (R* = r/2) acting at the lever arm r
    on I = 0.4 m r^2: the spin ratio is 0.4 m / (6 k_t); the translational one m / (6 k_n) with the Hertz tangent
    k_n = 2 E* sqrt(R* delta). For zhang2011 the spin ratio is the smaller (k_t / k_n = 4 G*/E* > 0.4), so with the
    spin limit on it sets the step: C sqrt(0.4 m / (6 k_t))."""
    r, delta = 1e-3, 2e-7
    s = CompressionSettings(max_time_step_factor=1000.0, contact_time_step_factor=0.4, spin_time_step_limit="always")
    eng, ctl = _control(_squeezed_cubic(r, delta), s)
    ptab = pair_tables((MAT,))[0]
    e_star, g_star = ptab[0, 0, 0], ptab[0, 0, 1]
    sq = math.sqrt(0.5 * r * delta)
    k_n, k_t = 2.0 * e_star * sq, 8.0 * g_star * sq
    m = 4 / 3 * math.pi * r ** 3 * MAT.density
    assert 0.4 / k_t < 1.0 / k_n  # the spin binds for this material
    ctl()
    assert ctl.particle_ratio == pytest.approx(m / (6 * k_n), rel=1e-9)
    assert ctl.rotation_ratio == pytest.approx(0.4 * m / (6 * k_t), rel=1e-9)
    assert eng.dt == pytest.approx(0.4 * math.sqrt(0.4 * m / (6 * k_t)), rel=1e-9)
    # off: the translational term alone, as before round 9
    eng, ctl = _control(_squeezed_cubic(r, delta), s.replace(spin_time_step_limit=None))
    ctl()
    assert ctl.rotation_ratio == math.inf
    assert eng.dt == pytest.approx(0.4 * math.sqrt(m / (6 * k_n)), rel=1e-9)


def test_the_spin_limit_counts_the_wall_contacts_with_the_walls_own_springs():
    """One sphere squeezed by delta between two z walls with wall friction: two contacts of k_t = 8 G*_w sqrt(r
    delta) (G*_w the sphere-wall constant of dem.contact.pair_tables); frictionless walls add none."""
    from dem import Packing
    from dem.compress import _Engine, _TimeStepControl

    r, delta = 1e-3, 2e-6
    p = Packing(np.zeros((1, 3)), np.array([r]), np.full(3, -2 * r), np.array([2 * r, 2 * r, r]))
    s = CompressionSettings(max_time_step_factor=1000.0, contact_time_step_factor=0.5, wall_friction=0.3,
                            spin_time_step_limit="always")
    eng = _Engine(p, (MAT,), np.array([0.0, 0.0, 1e5]), frozenset({"friction"}), s)
    eng.wall_pos[4:] = (-(r - delta), r - delta)
    eng.rebuild()
    eng.run(1)
    ctl = _TimeStepControl(eng, s)
    ctl()
    g_w = pair_tables((MAT,))[1][0, 1]
    m = 4 / 3 * math.pi * r ** 3 * MAT.density
    assert ctl.rotation_ratio == pytest.approx(0.4 * m / (2 * 8.0 * g_w * math.sqrt(r * delta)), rel=1e-9)
    eng = _Engine(p, (MAT,), np.array([0.0, 0.0, 1e5]), frozenset({"friction"}), s.replace(wall_friction=0.0))
    eng.wall_pos[4:] = (-(r - delta), r - delta)
    eng.rebuild()
    eng.run(1)
    ctl = _TimeStepControl(eng, s.replace(wall_friction=0.0))
    ctl()
    assert ctl.rotation_ratio == math.inf


@pytest.mark.parametrize("phase, on", [("ramp", False), ("approach", False), ("settling", True)])
def test_the_settle_spin_limit_applies_in_the_settling_phase_only(phase, on):
    s = CompressionSettings(max_time_step_factor=1000.0, settle_max_time_step_factor=1000.0,
                            spin_time_step_limit="settle")
    eng, ctl = _control(_squeezed_cubic(), s, phase=phase)
    ctl()
    assert (ctl.rotation_ratio < math.inf) == on
    # frictionless spheres have no tangential springs: never
    eng, ctl = _control(_squeezed_cubic(), s, mech=frozenset(), phase=phase)
    ctl()
    assert ctl.rotation_ratio == math.inf


def _state(ufr, ker):
    return {"stress_error": 0.0, "unbalanced_force_ratio": ufr, "kinetic_energy_ratio": ker, "n_contacts": 10}


def test_round_9s_spin_limit_waits_for_the_settling_to_stall():
    """``"stall"`` (round 9's default): off in the settling until ``spin_stall_checks`` checks in a row bring no new
    lowest max(unbalanced force ratio / tol, kinetic energy ratio / tol), then on to the end; progress restarts the
    count, and no phase before the settling counts."""
    from dem.compress import PHASES, _PhaseLog

    s = CompressionSettings(max_time_step_factor=1000.0, settle_max_time_step_factor=1000.0, spin_stall_checks=3,
                            spin_time_step_limit="stall")
    tol_u, tol_k = s.unbalanced_force_tol, s.kinetic_energy_tol
    eng, ctl = _control(_squeezed_cubic(), s, phase="settling")
    log = ctl.log
    on = []
    # the kinetic energy sets the measure at first (20 tol), then the force (40 tol, no progress), ...
    for step, (u, k) in enumerate([(1 * tol_u, 20 * tol_k), (10 * tol_u, 10 * tol_k), (40 * tol_u, 1 * tol_k),
                                   (5 * tol_u, 5 * tol_k), (11 * tol_u, 0.0), (12 * tol_u, 0.0), (10 * tol_u, 0.0),
                                   (1 * tol_u, 1 * tol_k)], start=1):
        log.check(step * 100, _state(u, k))
        ctl()
        on.append(ctl.rotation_ratio < math.inf)
        ctl.rotation_ratio = math.inf
    # new lowest at checks 1, 2, 4 (20, 10, 5 tol); 3 and 5-7 none: the third in a row (check 7) stalls it, for good
    assert on == [False] * 6 + [True, True]
    assert log.stalled_at == 700 and log.to_dict()["stalled_at"] == 700
    # the approach does not count
    log = _PhaseLog(s)
    log.phase = PHASES.index("approach")
    for step in range(1, 10):
        log.phase = PHASES.index("approach")
        log.check(step * 100, _state(tol_u, tol_k) | {"stress_error": 1.0})
    assert log.stalled_at is None


def test_the_default_is_round_10s_stall_rule():
    s = CompressionSettings()
    assert (s.spin_time_step_limit, s.spin_stall_checks, s.spin_stall_progress) == ("stall-peak", 30, 0.05)


def test_a_bad_spin_limit_is_rejected_naming_the_choices():
    with pytest.raises(ValueError, match=r"spin_time_step_limit must be one of None, 'always', 'settle', 'stall', "
                                         r"'stall-peak'"):
        CompressionSettings(spin_time_step_limit="on")
    for bad in (0, 2.5, True, None):
        with pytest.raises(ValueError, match=r"spin_stall_checks must be an integer >= 1"):
            CompressionSettings(spin_stall_checks=bad)
    for bad in (-0.1, 1.0, True, None, math.nan):
        with pytest.raises(ValueError, match=r"spin_stall_progress must be a number in \[0, 1\)"):
            CompressionSettings(spin_stall_progress=bad)


def _m_sequence(log, ms, tol_u, first=1):
    """Feed ``log`` settling checks whose measure max(ufr / tol_u, ker / tol_k) is ``ms`` (set by the force)."""
    for step, m in enumerate(ms, start=first):
        log.check(step * 100, _state(m * tol_u, 0.0))


def test_the_peak_rule_lets_the_opening_transient_pass_and_stalls_without_relative_progress():
    """``"stall-peak"`` (round 10): the lowest restarts at every new highest m of the settling (the opening
    transient, a low first check and m rising while the packing rearranges, is progress to come, not a stall), and a
    check is progress only below (1 - ``spin_stall_progress``) x the lowest (the lattice's cycle decays by 1e-4 per
    check: with 0 it would never stall). Round 9's ``"stall"`` on the same checks stalls in the transient."""
    from dem.compress import PHASES, _PhaseLog

    ms = [5, 20, 40, 30, 20, 10, 9.8, 9.7, 9.6, 9.0]
    for rule, stalled in (("stall-peak", 900), ("stall", 400)):
        s = CompressionSettings(spin_time_step_limit=rule, spin_stall_checks=3, spin_stall_progress=0.05)
        log = _PhaseLog(s)
        log.phase = PHASES.index("settling")
        _m_sequence(log, ms, s.unbalanced_force_tol)
        assert log.stalled_at == stalled, rule
    # with spin_stall_progress 0 the slow decay is progress at every check: no stall
    s = CompressionSettings(spin_time_step_limit="stall-peak", spin_stall_checks=3, spin_stall_progress=0.0)
    log = _PhaseLog(s)
    log.phase = PHASES.index("settling")
    _m_sequence(log, ms, s.unbalanced_force_tol)
    assert log.stalled_at is None
    # a check without contacts to judge by (m = inf) is skipped: neither a new highest nor a check without progress
    s = CompressionSettings(spin_time_step_limit="stall-peak", spin_stall_checks=3)
    log = _PhaseLog(s)
    log.phase = PHASES.index("settling")
    _m_sequence(log, [40, 10, math.inf, 9.9, 9.8, 9.7], s.unbalanced_force_tol)
    assert log.stalled_at == 600


def test_each_restore_stage_is_judged_on_its_own():
    """Stiffness continuation: with ``"stall-peak"`` the tracker restarts with each restore stage (stalled in the
    soft stage, the spin limit is off again at the next stage's start until that stage stalls) and the result
    records each stage's stall; round 9's ``"stall"`` keeps one tracker over all stages (reachable as it was)."""
    s = CompressionSettings(max_time_step_factor=1000.0, settle_max_time_step_factor=1000.0,
                            spin_time_step_limit="stall-peak", spin_stall_checks=2)
    eng, ctl = _control(_squeezed_cubic(), s, phase="settling")
    log = ctl.log
    tol = s.unbalanced_force_tol
    _m_sequence(log, [40, 30, 30, 30], tol)
    assert log.stalled_at == 400 and log.first_stalled == 400
    ctl()
    assert ctl.spin_on
    log.new_stage(1000)
    assert log.stalled_at is None and log.phase == 2
    ctl()
    assert not ctl.spin_on  # the new stage starts without the spin limit
    _m_sequence(log, [5, 40, 20, 10], tol)  # the stage's own opening transient, then progress
    assert log.stalled_at is None
    _m_sequence(log, [10, 10], tol, first=5)
    assert log.stalled_at == 1000 + 600  # the offset of the stages before
    assert log.to_dict()["stalled_at"] == 400  # the first stall of the compression
    r9 = CompressionSettings(spin_time_step_limit="stall", spin_stall_checks=2)
    from dem.compress import _PhaseLog

    log = _PhaseLog(r9)
    log.phase = 2
    _m_sequence(log, [40, 30, 30, 30], tol)
    log.new_stage(1000)
    assert log.stalled_at == 400  # carried over, as in round 9


def test_the_continuation_records_each_stages_stall():
    """``result.phases["stages"]`` has each stage's ``stalled_at``: with ``"stall-peak"`` each stall lies within its
    own stage (its own tracker), where round 9's single tracker records the soft stage's stall for all three. A short
    ``spin_stall_checks`` of 5 makes the soft stage of this small packing stall under both rules; whether a later
    stage comes to rest before it stalls is up to the round-off (all three stall on Debian 12, one later stage does
    not on Debian 13), so only the stalls that happen are placed. (The restart itself is checked exactly on
    scripted checks above.)"""
    import dem
    from dem.compress import ROUND10

    p = dem.random_loose(60, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=3)
    for rule in ("stall-peak", "stall"):
        s = CompressionSettings(spin_time_step_limit=rule, continuation_stress_ratio=1.4e-4, threads=1,
                                spin_stall_checks=5, **ROUND10)  # (round 11's masses: no stage stalls here)
        res = dem.compress(p, (MAT,), 1e5, settings=s)
        assert res.converged and len(res.phases["stages"]) == 3
        stalls = [st["stalled_at"] for st in res.phases["stages"]]
        ends = np.cumsum([st["steps"] for st in res.phases["stages"]])
        assert res.phases["stalled_at"] == stalls[0] is not None
        if rule == "stall-peak":
            for k, at in enumerate(stalls):  # each within its own stage (so never the soft stage's, carried on)
                assert at is None or (ends[k - 1] if k else 0) < at <= ends[k], (k, at, ends)
        else:
            assert stalls == [stalls[0]] * 3


#: the first 100 settling checks (steps 3,900-13,800) of the 18,112-sphere assembly at 100 kPa with round 8's
#: protocol, max(ufr / tol, ker / tol) to 3 digits (benchmarks/results/r10_stall10/trace_18k_r8.json): low at the
#: settling's start, rising to 11,800 while the packing rearranges (39 checks), then falling
OPENING_18K = [
    7630, 7160, 6410, 7770, 7630, 7800, 8380, 8110, 8160, 8410, 7650, 8070, 8000, 8760, 9030, 8530, 9290, 9270, 9590,
    9920, 10700, 10300, 9650, 10200, 10500, 10400, 10300, 10300, 10400, 11200, 11000, 11100, 11400, 11600, 10900,
    11000, 10800, 11100, 11800, 11300, 11000, 11200, 11300, 11100, 10800, 10900, 11100, 10900, 10900, 10700, 10800,
    10700, 10400, 10300, 11100, 10500, 10200, 10100, 10300, 10500, 10700, 10600, 10400, 10100, 10300, 10400, 10600,
    10500, 10400, 10000, 9860, 9800, 9600, 9580, 9280, 9310, 9580, 9790, 9210, 8660, 8620, 8560, 8800, 8800, 8600,
    8220, 8020, 8000, 8130, 7850, 7560, 7670, 7750, 7830, 7670, 7390, 7310, 7250, 7200, 7180]


def test_the_18k_opening_transient_is_not_a_stall_for_round_10s_rule():
    """Round 9's rule stalled the 18k settling at step 6,100 (20 checks without one below its third check, 6,410),
    from where its shorter step cost 74,500 steps against round 8's 62,400; round 10's rule lets it pass (the lowest
    restarts at each new highest, the fall after the peak brings 5 % within 18 checks at most)."""
    from dem.compress import PHASES, _PhaseLog

    for rule, want in (({}, None), ({"spin_time_step_limit": "stall", "spin_stall_checks": 20}, 3900 + 100 * 22)):
        s = CompressionSettings().replace(**rule)
        log = _PhaseLog(s)
        log.phase = PHASES.index("settling")
        for k, m in enumerate(OPENING_18K):
            log.check(3900 + 100 * k, _state(m * s.unbalanced_force_tol, 0.0))
        assert log.stalled_at == want, rule
