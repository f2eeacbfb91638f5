"""The protocol of ``dem.compress``: where the steps go (``CompressionResult.phases``) and the stiffness continuation
(``compress(..., soft_modulus_factor=...)``) against exact lattice answers."""
import numpy as np
import pytest

from dem import CompressionSettings, compress, critical_time_step, get_material, random_loose, simple_cubic
from dem.compress import PHASES, RESTORE_STAGE_FACTOR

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
    # every step is between dt_R and the cap (max_time_step_factor) dt_R of the adaptive step, so is the mean step
    # of the simulated time
    dt_r = 0.7 * critical_time_step(p.radii, (MAT,))
    cap = CompressionSettings().max_time_step_factor
    t = sum(ph[k]["time"] for k in PHASES)
    assert r.n_steps * dt_r * (1 - 1e-12) <= t <= r.n_steps * cap * dt_r * (1 + 1e-12)
    assert t > 1.2 * r.n_steps * dt_r  # the step did grow
    assert ph["ramp"]["steps"] > 0 and ph["settling"]["steps"] > 0
    # the static criteria all held at the last check, and each failed last no later than the last check
    assert all(0 <= v <= r.n_steps for v in ph["last_failed"].values())
    assert max(ph["last_failed"].values()) < r.n_steps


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


def test_the_continuation_is_no_setting_so_stored_settings_and_bed_keys_do_not_move():
    """soft_modulus_factor is an argument of compress, not a CompressionSettings field: the resolved settings an
    upscale store records and the column bed cache key (dem.column.settle_settings_key) are those of round 4."""
    from dem.column import settle_settings_key

    assert "soft_modulus_factor" not in CompressionSettings().to_dict()
    assert "soft_modulus_factor" not in settle_settings_key(None)
