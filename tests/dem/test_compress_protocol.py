"""The protocol of ``dem.compress``: where the steps go (``CompressionResult.phases``) and the stiffness continuation
(``compress(..., soft_modulus_factor=...)``) against exact lattice answers."""
import numpy as np
import pytest

from dem import CompressionSettings, compress, critical_time_step, get_material, random_loose, simple_cubic
from dem.compress import PHASES, RESTORE_STAGE_FACTOR, mass_scaling

MAT = get_material("zhang2011")
TIGHT = dict(unbalanced_force_tol=1e-7, kinetic_energy_tol=1e-12, stress_tol=1e-7, max_steps=200_000)
STRESS = 2e5


@pytest.fixture(scope="module")
def lattice():
    """A 3 x 3 x 3 simple cubic lattice compressed to STRESS: today's protocol and the stiffness continuation."""
    p = simple_cubic((3, 3, 3), 1e-3)
    real = compress(p, (MAT,), STRESS, effects=frozenset(), settings=CompressionSettings(**TIGHT))
    soft = compress(p, (MAT,), STRESS, effects=frozenset(),
                    settings=CompressionSettings(**TIGHT), soft_modulus_factor=0.01)
    return real, soft


def test_phases_add_up_to_the_steps_and_their_simulated_time():
    p = random_loose(100, 1e-3, diameter_std=0.2, solid_fraction=0.3, seed=4)
    r = compress(p, (MAT,), 1e5)
    assert r.converged
    ph = r.phases
    assert sum(ph[k]["steps"] for k in PHASES) == r.n_steps
    # every step is between dt_R and the cap dt_R of the adaptive step (ramp_max_time_step_factor in the ramp,
    # max_time_step_factor in the approach, settle_max_time_step_factor in the settling), so is the mean step of each
    # phase's simulated time
    s = CompressionSettings()
    # the Rayleigh-based step of the density-scaled small spheres (round 11: r_dt = max(r, r_mean))
    dt_r = 0.7 * critical_time_step(mass_scaling(p.radii, s, False), (MAT,))
    assert dt_r > 1.3 * 0.7 * critical_time_step(p.radii, (MAT,))
    for k, cap in (("ramp", s.ramp_max_time_step_factor), ("approach", s.max_time_step_factor),
                   ("settling", s.settle_max_time_step_factor)):
        assert ph[k]["steps"] * dt_r * (1 - 1e-12) <= ph[k]["time"] <= ph[k]["steps"] * cap * dt_r * (1 + 1e-12)
    t = sum(ph[k]["time"] for k in PHASES)
    assert t > 1.2 * r.n_steps * dt_r  # the step did grow
    assert ph["ramp"]["steps"] > 0 and ph["settling"]["steps"] > 0
    # the static criteria all held at the last check, and each failed last no later than the last check
    assert all(0 <= v <= r.n_steps for v in ph["last_failed"].values())
    assert max(ph["last_failed"].values()) < r.n_steps


def test_the_settling_cap_is_the_default_and_fixed_step_turns_every_adaptive_part_off():
    """Round 7: the settling phase runs at cap 3 / 0.6 by default (its simulated time per step above the
    densification's cap 2), and FIXED_STEP (max_time_step_factor 1, the settling cap off) is the Rayleigh-based step
    in every phase, as before issue 12."""
    from dem.compress import FIXED_STEP

    p = random_loose(100, 1e-3, diameter_std=0.2, solid_fraction=0.3, seed=4)
    dt_r = 0.7 * critical_time_step(mass_scaling(p.radii, CompressionSettings(), False), (MAT,))
    d = compress(p, (MAT,), 1e5)
    assert d.converged and d.phases["settling"]["time"] > 2.0 * d.phases["settling"]["steps"] * dt_r
    dt_r = 0.7 * critical_time_step(p.radii, (MAT,))  # FIXED_STEP: the real masses too
    f = compress(p, (MAT,), 1e5, settings=CompressionSettings(**FIXED_STEP))
    assert f.converged and f.time_step == pytest.approx(dt_r, rel=1e-12)
    for k in PHASES:
        assert f.phases[k]["time"] == pytest.approx(f.phases[k]["steps"] * dt_r, rel=1e-12)
    assert d.n_steps < f.n_steps


def test_stiffness_continuation_ends_at_the_exact_hertz_state_of_the_real_modulus(lattice):
    """With soft_modulus_factor 0.01 the lattice is compressed at E/100, then E/10, then E (stages of at most
    RESTORE_STAGE_FACTOR); the end state is the real modulus' one: the same Hertz overlaps as without
    continuation (at E/100 they would be 100^(2/3) = 21.5 times larger) and the exact forces sigma A / 9."""
    real, soft = lattice
    assert real.converged and soft.converged
    stages = soft.phases["stages"]
    assert [s["youngs_modulus"][0] for s in stages] == pytest.approx([MAT.youngs_modulus / 100,
                                                                      MAT.youngs_modulus / 10, MAT.youngs_modulus])
    assert RESTORE_STAGE_FACTOR == 10.0 and all(s["converged"] for s in stages)
    assert sum(s["steps"] for s in stages) == soft.n_steps
    L = soft.packing.lengths
    np.testing.assert_allclose(soft.contacts.normal_force, STRESS * L[0] * L[1] / 9, rtol=1e-5)
    np.testing.assert_allclose(soft.contacts.overlap, real.contacts.overlap, rtol=1e-5)
    np.testing.assert_allclose(soft.packing.lengths, real.packing.lengths, rtol=1e-9)
    assert soft.time_step == pytest.approx(real.time_step, rel=1e-3)  # the real modulus' step at the end
    assert "stages" not in real.phases


@pytest.mark.parametrize("factor, kw, word", [(0.0, {}, "soft_modulus_factor"), (1.0, {}, "soft_modulus_factor"),
                                             (0.1, dict(minimiser="fire"), "minimiser")])
def test_bad_continuation_settings_are_rejected(factor, kw, word):
    with pytest.raises(ValueError, match=word):
        compress(simple_cubic((2, 2, 2), 1e-3), (MAT,), STRESS, settings=CompressionSettings(**kw),
                 soft_modulus_factor=factor)


def test_the_continuation_settings_are_not_in_the_bed_key():
    """soft_modulus_factor is an argument of compress, not a CompressionSettings field; the stress-following
    continuation's fields are settings (an upscale store records them) but settle_column does not read them, so
    the column bed cache key (dem.column.settle_settings_key) leaves them out."""
    from dem.column import settle_settings_key

    assert "soft_modulus_factor" not in CompressionSettings().to_dict()
    key = settle_settings_key(None)
    assert "soft_modulus_factor" not in key
    assert {"continuation_stress_ratio", "continuation_min_factor"} <= set(CompressionSettings().to_dict())
    assert not {"continuation_stress_ratio", "continuation_min_factor"} & set(key)


@pytest.mark.parametrize("stress, want", [(1e3, 0.01), (2e4, 0.01), (1e5, 1e5 / 9.646e6), (1e6, 1e6 / 9.646e6),
                                          (9.6e6, 9.6e6 / 9.646e6), (1e7, None), ((0.0, 0.0, 1e6), 1e6 / 9.646e6)])
def test_the_stress_following_factor_holds_sigma_over_the_soft_modulus(stress, want):
    """f = max(floor, min(1, sigma_max / (ratio E_min))), None (no continuation) where that is 1; ratio 1.4e-4 of
    zhang2011's E = 68.9 GPa is 9.646 MPa."""
    from dem.compress import _stress_vector, continuation_factor

    s = CompressionSettings(continuation_stress_ratio=1.4e-4)
    soft = MAT.replace(youngs_modulus=MAT.youngs_modulus / 10)  # the smallest modulus counts
    got = continuation_factor((MAT,), _stress_vector(stress), s)
    assert got == (None if want is None else pytest.approx(want, rel=1e-3))
    assert continuation_factor((MAT, soft), _stress_vector(1e5), s) == pytest.approx(1e6 / 9.646e6, rel=1e-3)
    assert continuation_factor((MAT,), _stress_vector(stress), CompressionSettings()) is None  # off by default


@pytest.mark.parametrize("kw, word", [(dict(continuation_stress_ratio=0.0), "continuation_stress_ratio"),
                                      (dict(continuation_stress_ratio=-1e-4), "continuation_stress_ratio"),
                                      (dict(continuation_min_factor=1.0), "continuation_min_factor"),
                                      (dict(continuation_min_factor=0.0), "continuation_min_factor")])
def test_bad_stress_following_settings_are_rejected(kw, word):
    with pytest.raises(ValueError, match=word):
        CompressionSettings(**kw)


def test_a_fire_minimiser_ignores_the_stress_following_continuation():
    """FIRE sets its own step, so it ignores continuation_stress_ratio as it ignores max_time_step_factor: the same
    packing, bit for bit, with and without it; an explicit soft_modulus_factor argument with FIRE is an error."""
    p = random_loose(20, 1e-3, solid_fraction=0.3, seed=1)
    for minimiser in ("fire", "fire-settle"):
        a = compress(p, (MAT,), STRESS, settings=CompressionSettings(minimiser=minimiser))
        b = compress(p, (MAT,), STRESS, settings=CompressionSettings(continuation_stress_ratio=1e-4,
                                                                     minimiser=minimiser))
        assert a.converged and "stages" not in b.phases and a.n_steps == b.n_steps
        np.testing.assert_array_equal(a.packing.positions, b.packing.positions)
    with pytest.raises(ValueError, match="soft_modulus_factor.*minimiser"):
        compress(p, (MAT,), STRESS, settings=CompressionSettings(minimiser="fire"), soft_modulus_factor=0.1)


def test_stress_following_continuation_on_a_ladder_ends_at_the_exact_hertz_states(lattice):
    """A ladder as a sweep runs it: the lattice (touching, no overlap: a loose start) to STRESS / 10 (f at the
    floor 0.01: E/100, E/10, E), then from that static state to STRESS: the spheres overlap there, so no
    continuation (f would be 0.0207); each rung ends at the real modulus' exact Hertz state, the second at the
    overlaps of the direct compression. The explicit soft_modulus_factor argument still applies to such a rung."""
    real, _ = lattice
    s = CompressionSettings(continuation_stress_ratio=1.4e-4, **TIGHT)
    low = compress(simple_cubic((3, 3, 3), 1e-3), (MAT,), STRESS / 10, effects=frozenset(), settings=s)
    assert low.converged and low.phases["soft_modulus_factor"] == pytest.approx(0.01)
    L = low.packing.lengths
    np.testing.assert_allclose(low.contacts.normal_force, STRESS / 10 * L[0] * L[1] / 9, rtol=1e-5)
    high = compress(low.packing, (MAT,), STRESS, effects=frozenset(), settings=s)
    assert high.converged and "stages" not in high.phases
    forced = compress(low.packing, (MAT,), STRESS, effects=frozenset(), settings=s, soft_modulus_factor=0.05)
    assert forced.converged and [st["converged"] for st in forced.phases["stages"]] == [True, True, True]
    for r in (high, forced):
        L = r.packing.lengths
        np.testing.assert_allclose(r.contacts.normal_force, STRESS * L[0] * L[1] / 9, rtol=1e-5)
        np.testing.assert_allclose(r.contacts.overlap, real.contacts.overlap, rtol=1e-5)


def test_touching_tells_a_loose_start_from_a_static_one_across_periodic_images():
    from dem import Packing
    from dem.compress import _touching

    loose = random_loose(60, 1e-3, solid_fraction=0.3, periodic=(True, True, True), seed=2)
    assert not _touching(loose)
    # two spheres overlapping by 1 % only through the periodic image along x
    L = 10e-3
    p = Packing(np.array([[0.2e-3, 5e-3, 5e-3], [L - 0.79e-3, 5e-3, 5e-3]]), np.full(2, 0.5e-3), np.zeros(3),
                np.full(3, L), np.array([True, True, True]))
    assert _touching(p)
    assert not _touching(Packing(p.positions, p.radii, p.box_lo, p.box_hi, np.array([False, True, True])))


def test_a_settling_cap_lengthens_the_step_in_the_settling_phase_only():
    """settle_max_time_step_factor / settle_contact_time_step_factor: with the fixed step before the settling
    phase and cap 3 / 0.6 in it, the lattice ends at the exact Hertz state with a step above dt_R, and the
    ramp and approach ran at dt_R."""
    p = simple_cubic((3, 3, 3), 1e-3)
    s = CompressionSettings(max_time_step_factor=1.0, settle_max_time_step_factor=3.0,
                            settle_contact_time_step_factor=0.6, **TIGHT)
    r = compress(p, (MAT,), STRESS, effects=frozenset(), settings=s)
    assert r.converged
    dt_r = 0.7 * critical_time_step(p.radii, (MAT,))
    assert 1.2 * dt_r < r.time_step <= 3.0 * dt_r * (1 + 1e-12)
    for ph in ("ramp", "approach"):
        assert r.phases[ph]["time"] == pytest.approx(r.phases[ph]["steps"] * dt_r, rel=1e-12)
    assert r.phases["settling"]["time"] > 1.2 * r.phases["settling"]["steps"] * dt_r
    L = r.packing.lengths
    np.testing.assert_allclose(r.contacts.normal_force, STRESS * L[0] * L[1] / 9, rtol=1e-5)


def test_the_ramp_runs_at_the_rayleigh_step_by_default():
    """Round 8: ramp_max_time_step_factor = 1 (the default) keeps the ramp (until the stress is within 50 %) at dt_R
    exactly, the approach still adapts up to cap 2; None gives the ramp the approach's cap again (round 7); a ramp cap
    above 1 on its own turns the step control on."""
    from dem.compress import FIXED_STEP

    p = random_loose(100, 1e-3, diameter_std=0.2, solid_fraction=0.3, seed=4)
    dt_r = 0.7 * critical_time_step(mass_scaling(p.radii, CompressionSettings(), False), (MAT,))
    d = compress(p, (MAT,), 1e5)
    assert d.converged and d.phases["ramp"]["steps"] > 0
    assert d.phases["ramp"]["time"] == pytest.approx(d.phases["ramp"]["steps"] * dt_r, rel=1e-12)
    assert d.phases["approach"]["time"] > 1.2 * d.phases["approach"]["steps"] * dt_r
    r7 = compress(p, (MAT,), 1e5, settings=CompressionSettings(ramp_max_time_step_factor=None))
    assert r7.converged and r7.phases["ramp"]["time"] > 1.2 * r7.phases["ramp"]["steps"] * dt_r
    # a ramp cap alone turns the step control on: cap 2 in the ramp, the fixed step after it
    ramp = compress(p, (MAT,), 1e5, settings=CompressionSettings(**{**FIXED_STEP, "ramp_max_time_step_factor": 2.0}))
    dt_r = 0.7 * critical_time_step(p.radii, (MAT,))  # FIXED_STEP: the real masses
    assert ramp.converged and ramp.phases["ramp"]["time"] > 1.2 * ramp.phases["ramp"]["steps"] * dt_r
    for k in ("approach", "settling"):
        assert ramp.phases[k]["time"] == pytest.approx(ramp.phases[k]["steps"] * dt_r, rel=1e-12)


@pytest.mark.parametrize("kw, word", [(dict(settle_max_time_step_factor=0.5), "settle_max_time_step_factor"),
                                      (dict(ramp_max_time_step_factor=0.9), "ramp_max_time_step_factor"),
                                      (dict(ramp_max_time_step_factor=float("nan")), "ramp_max_time_step_factor"),
                                      (dict(settle_contact_time_step_factor=1.5), "settle_contact_time_step_factor")])
def test_bad_settling_caps_are_rejected(kw, word):
    with pytest.raises(ValueError, match=word):
        CompressionSettings(**kw)
