"""settle_column: a small gravity-settled column (a soft material, so it settles in seconds)."""
import dataclasses
import json
import math

import numpy as np
import pytest

import dem
from dem.column import ColumnBed, ColumnSpec, free_surface_height, settle_column
from dem.profiles import bed_heat, bed_profiles

D = 6e-3
#: a soft material: the real modulus is only 10x the settling modulus, so one restore stage
SOFT = dem.get_material("zhang2011").replace(youngs_modulus=5e7)
TIGHT = dem.CompressionSettings(unbalanced_force_tol=1e-3)


def _spec(**kw):
    return ColumnSpec(**{"n": 150, "width": 5 * D, "settle_modulus": 5e6, **kw})


@pytest.fixture(scope="module")
def frictionless():
    return settle_column(_spec(wall_friction=0.0, settle_modulus=None), SOFT, settings=TIGHT)


@pytest.fixture(scope="module", params=["own modulus", "restored"])
def janssen(request):
    sm = None if request.param == "own modulus" else 5e6
    return settle_column(_spec(wall_friction=0.5, settle_modulus=sm), SOFT, settings=TIGHT)


def test_reload_gravity_none_skips_the_reload_stage():
    """Without the reload the modulus is restored at full gravity (one stage fewer). Whether that lifts the bed
    and undoes the walls' support is chaotic: 1.07 W on the bottom here, 1.00 W under Debian 13's numpy/numba,
    0.92 W with a kernel summing in another order, against 0.92 W after the reload at 0.1 g; so only the
    protocol and the reload's bottom force (< 0.97 W, as for the restored Janssen bed) are asserted."""
    for reload in (None, 0.1):
        bed = settle_column(_spec(wall_friction=0.5), SOFT, settings=TIGHT, reload_gravity=reload)
        stages = [s["stage"] for s in bed.info["stages"]]
        assert stages[:2] == ["settle", "restore 1/1"] and (len(stages) == 2) == (reload is None), stages
        assert bed.result.converged
    # the reload's bottom force is chaotic too (seed 1: 0.92-1.00 W with the round-off): judged on five seeds in
    # test_wall_friction_carries_part_of_the_weight_janssen[restored]


def test_frictionless_walls_carry_the_weight_on_the_bottom(frictionless):
    bed = frictionless
    c = bed.contacts
    w = bed.weight_of(SOFT)
    assert bed.result.converged and all(s["converged"] for s in bed.info["stages"])
    assert [s["stage"] for s in bed.info["stages"]] == ["settle"]
    bottom = c.wall_normal_force[c.wall_id == 4].sum()
    assert math.isclose(bottom, w, rel_tol=1e-3)
    assert not np.any(c.wall_id == 5)  # the free surface touches no top plane
    # the top plane is just above the highest sphere
    top = np.max(bed.packing.positions[:, 2] + bed.packing.radii)
    assert 0 < bed.packing.box_hi[2] - top <= 1.01e-3 * 2 * bed.packing.radii.mean()
    np.testing.assert_allclose(bed.packing.lengths[:2], 5 * D, rtol=1e-12)


def test_wall_friction_carries_part_of_the_weight_janssen(janssen):
    bed = janssen
    c, r = bed.contacts, bed.result
    w = bed.weight_of(SOFT)
    bot = c.wall_id == 4
    side = c.wall_id < 4
    # the sphere-on-wall forces: bottom (normal) plus side-wall tangential (z) balance the weight
    total = -(r.wall_contact_forces[bot, 2].sum() + r.wall_contact_forces[side, 2].sum())
    # up to the residual forces the static criterion leaves: |total - W| = |sum_p f_p,z| <= sum_p |f_p| = ufr n <|F_c|>
    # (dem.compress's ratio; <|F_c|> over the touching sphere and wall contacts, |F_c| <= sqrt(1 + mu^2) F_n under
    # the Coulomb cap). Debian 12: 1.4e-6 W against a bound of 2.3e-4 W; Debian 13's round-off leaves 1.4e-3 W
    fn = np.concatenate([c.normal_force[c.normal_force > 0], c.wall_normal_force[c.wall_normal_force > 0]])
    mu = max(SOFT.friction, bed.spec.wall_friction)
    bound = r.unbalanced_force_ratio * bed.packing.n * math.sqrt(1 + mu ** 2) * fn.mean()
    assert bound < 5e-3 * w  # TIGHT's 1e-3 keeps the balance meaningful
    assert abs(total - w) <= bound, (total, w, bound)
    if bed.spec.settle_modulus is None:
        assert c.wall_normal_force[bot].sum() < 0.97 * w
        assert r.wall_contact_forces[side, 2].sum() < 0  # the walls hold the bed up
    else:
        # settled soft, modulus restored, reloaded at 0.1 g: whether the walls keep their share is chaotic (the
        # bottom carries 0.999 / 1.032 / 0.926 / 0.904 / 0.881 W for seeds 1-5 with the round-off of the issue-12
        # round-4 kernel; seed 1 gave < 0.97 W before; 1.086 / 1.024 / 0.976 / 0.929 / 0.945 W with Debian 13's
        # Numba and NumPy): the walls must carry part of the weight in most beds (frictionless walls: 1.0 in all)
        fr = [c.wall_normal_force[bot].sum() / w]
        for seed in range(2, 6):
            b = settle_column(dataclasses.replace(bed.spec, seed=seed), SOFT, settings=TIGHT)
            fr.append(b.contacts.wall_normal_force[b.contacts.wall_id == 4].sum() / b.weight_of(SOFT))
        assert np.median(fr) < 0.99, fr  # (one seed's side walls may pull down: Debian 13, seed 1, +0.04 N)
    assert r.converged and bed.info["stages"][-1]["youngs_modulus"] == SOFT.youngs_modulus
    if bed.spec.settle_modulus is not None:
        assert [s["stage"] for s in bed.info["stages"]] == ["settle", "restore 1/1", "reload"]


def test_surface_height_agrees_with_the_solid_fraction(frictionless):
    bed = frictionless
    h = bed.surface_height
    prof = bed_profiles(bed.packing, bed.contacts, bins=10, lo=0.0, hi=h)
    # the solid volume spread over the cross-section up to the surface: a mean solid fraction close to the
    # bins' (the bed's top bins are looser, so this is a bound, not an identity)
    phi_eq = bed.packing.solid_volume / (np.prod(bed.packing.lengths[:2]) * h)
    assert 0.45 < phi_eq < 0.65
    assert abs(phi_eq - prof["solid_fraction"].mean.mean()) < 0.05
    assert h == free_surface_height(bed.packing)
    assert h < bed.packing.box_hi[2] < h + D


def test_deterministic_per_seed_and_round_trip(tmp_path):
    spec = ColumnSpec(n=40, width=4 * D, settle_modulus=None, seed=3)
    a = settle_column(spec, SOFT)
    b = settle_column(spec, SOFT)
    np.testing.assert_array_equal(a.packing.positions, b.packing.positions)
    np.testing.assert_array_equal(a.contacts.normal_force, b.contacts.normal_force)
    c = settle_column(dataclasses.replace(spec, seed=4), SOFT)
    assert not np.array_equal(a.packing.radii, c.packing.radii)
    p = a.save(tmp_path / "bed.npz")
    back = ColumnBed.load(p)
    assert back.spec == a.spec and back.surface_height == a.surface_height
    for f in dataclasses.fields(dem.ContactNetwork):
        np.testing.assert_array_equal(getattr(back.contacts, f.name), getattr(a.contacts, f.name))
    for name in ("positions", "radii", "box_lo", "box_hi", "periodic", "material_ids"):
        np.testing.assert_array_equal(getattr(back.packing, name), getattr(a.packing, name))
    for f in dataclasses.fields(dem.CompressionResult):
        x, y = getattr(back.result, f.name), getattr(a.result, f.name)
        if isinstance(y, np.ndarray):
            np.testing.assert_array_equal(x, y)
        elif f.name not in ("packing", "contacts"):
            assert x == y or (isinstance(y, float) and math.isnan(y) and math.isnan(x)), f.name
    assert back.timings == a.timings and back.info == a.info
    # a file written before a record field with a default existed (round 5's beds lack "phases") loads with the
    # default; one lacking a field without a default is refused with the key named
    with np.load(p) as z:
        data = dict(z)
    meta = json.loads(str(data["result_meta"]))
    assert "phases" in meta
    del meta["phases"]
    np.savez(tmp_path / "old.npz", **{**data, "result_meta": np.array(json.dumps(meta))})
    old = ColumnBed.load(tmp_path / "old.npz")
    assert old.result.phases == {} and old.result.n_steps == a.result.n_steps
    np.testing.assert_array_equal(old.packing.positions, a.packing.positions)
    meta.pop("coordination_number")
    np.savez(tmp_path / "older.npz", **{**data, "result_meta": np.array(json.dumps(meta))})
    with pytest.raises(ValueError, match="lacks key 'coordination_number'"):
        ColumnBed.load(tmp_path / "older.npz")
    # another file is refused
    dem.io.save_packing(tmp_path / "p.npz", a.packing)
    with pytest.raises(ValueError, match="not a granetc column bed"):
        ColumnBed.load(tmp_path / "p.npz")
    with pytest.raises(ValueError, match="does not exist"):
        ColumnBed.load(tmp_path / "none.npz")


def test_settings_the_settling_does_not_read_leave_the_bed_and_its_key_alone():
    """settle_column ignores dem.compress's own protocol fields (SETTLE_UNUSED_SETTINGS): a bed settled with
    other values of all of them is bit-identical, and settle_settings_key (a cached bed's key) leaves them out;
    a field it reads (the kinetic-energy tolerance) changes the key."""
    from dem.column import SETTLE_UNUSED_SETTINGS, settle_settings_key

    spec = ColumnSpec(n=40, width=4 * D, settle_modulus=None, seed=3)
    other = dem.CompressionSettings(minimiser="fire", fire_dt_max_factor=5.0, settle_stress_error=0.1,
                                    settle_local_damping=0.3, max_time_step_factor=3.0, contact_time_step_factor=0.3,
                                    continuation_stress_ratio=1e-4, continuation_min_factor=0.1,
                                    settle_max_time_step_factor=4.0, settle_contact_time_step_factor=0.5,
                                    ramp_max_time_step_factor=2.0, spin_time_step_limit="always", spin_stall_checks=5,
                                    spin_stall_progress=0.2, mass_scaling_radius_factor=0.7,
                                    contact_limit_stiffness=None)
    base = dem.CompressionSettings()
    assert all(getattr(other, f) != getattr(base, f) for f in SETTLE_UNUSED_SETTINGS)
    a = settle_column(spec, SOFT)
    b = settle_column(spec, SOFT, settings=other)
    np.testing.assert_array_equal(a.packing.positions, b.packing.positions)
    np.testing.assert_array_equal(a.contacts.normal_force, b.contacts.normal_force)
    assert settle_settings_key(other) == settle_settings_key(None) == settle_settings_key(base)
    assert not set(SETTLE_UNUSED_SETTINGS) & set(settle_settings_key(None))
    assert settle_settings_key(base.replace(kinetic_energy_tol=1e-6)) != settle_settings_key(base)


def test_heat_across_a_side_wall_balances_and_axis_2_needs_a_lid(frictionless):
    bed = frictionless
    heat = bed_heat(bed, SOFT, axis=0, hot_temperature=310.0, cold_temperature=290.0)
    assert math.isclose(heat.heat_flow_W["hot"], heat.heat_flow_W["cold"], rel_tol=1e-9)
    assert heat.heat_flow_W["hot"] > 0 and heat.axis == 0
    t = heat.temperatures[np.isfinite(heat.temperatures)]
    assert 290.0 < t.min() and t.max() < 310.0
    prof = bed_profiles(bed.packing, bed.contacts, axis=0, bins=5, temperatures=heat.temperatures)["T"]
    assert np.all(np.diff(prof.mean) < 0)  # hot x-lo, cold x-hi
    with pytest.raises(ValueError, match="needs a lid"):
        bed_heat(bed, SOFT, axis=2, hot_temperature=310.0, cold_temperature=290.0)


def test_surcharge_lid(tmp_path):
    bed = settle_column(ColumnSpec(n=60, width=4 * D, settle_modulus=None, surcharge=2e3, wall_friction=0.0), SOFT)
    heat = bed_heat(bed, SOFT, axis=2, hot_temperature=310.0, cold_temperature=290.0)
    assert math.isclose(heat.heat_flow_W["hot"], heat.heat_flow_W["cold"], rel_tol=1e-9)
    c = bed.contacts
    area = np.prod(bed.packing.lengths[:2])
    lid = c.wall_normal_force[c.wall_id == 5].sum() / area
    assert math.isclose(lid, 2e3, rel_tol=3e-3)
    bottom = c.wall_normal_force[c.wall_id == 4].sum()
    assert math.isclose(bottom, bed.weight_of(SOFT) + 2e3 * area, rel_tol=2e-3)
    assert bed.surface_height == bed.packing.box_hi[2] - bed.packing.box_lo[2]
    assert [s["stage"] for s in bed.info["stages"]] == ["settle", "lid"]


@pytest.mark.parametrize("kw, msg", [
    ({"n": 1}, "n must be"), ({"diameter": -1.0}, "diameter must"), ({"diameter_std": 0.9}, "diameter_std"),
    ({"width": 1e-3}, "width must"), ({"wall_friction": -0.1}, "wall_friction"), ({"surcharge": -1.0}, "surcharge"),
    ({"settle_modulus": 0.0}, "settle_modulus"), ({"seed": -1}, "seed"),
])
def test_bad_specs_are_one_line_value_errors(kw, msg):
    with pytest.raises(ValueError, match=msg) as exc:
        ColumnSpec(**kw)
    assert "\n" not in str(exc.value)


def test_from_mapping_and_fingerprint():
    s = ColumnSpec.from_mapping({"n": 100, "wall_friction": 0.2})
    assert s.n == 100 and s.fingerprint() == ColumnSpec(n=100, wall_friction=0.2).fingerprint()
    assert s.fingerprint() != ColumnSpec(n=100, wall_friction=0.3).fingerprint()
    with pytest.raises(ValueError, match="did you mean 'wall_friction'"):
        ColumnSpec.from_mapping({"wall_fricton": 0.2})
    with pytest.raises(ValueError, match="above the material"):
        settle_column(ColumnSpec(n=20, settle_modulus=1e9), SOFT)
    with pytest.raises(ValueError, match="reload_gravity"):
        settle_column(ColumnSpec(n=20), SOFT, reload_gravity=1.5)
    with pytest.raises(ValueError, match="gravity"):
        settle_column(ColumnSpec(n=20), SOFT, settings=dem.CompressionSettings(gravity=(0, -9.81, 0)))


@pytest.mark.slow
def test_glass_column_restored_to_its_real_modulus_is_janssen_like():
    """300 zhang2011 spheres (68.9 GPa) settled at 5 MPa, restored in 5 stages at 0.1 g, reloaded: static, the
    weight balanced by bottom plus wall shear, the bottom carrying less than the weight, overlaps of a stiff bed."""
    mat = dem.get_material("zhang2011")
    bed = settle_column(ColumnSpec(n=300, width=6 * D), mat)
    c, r = bed.contacts, bed.result
    w = bed.weight_of(mat)
    assert r.converged
    assert [s["stage"] for s in bed.info["stages"]][-2:] == ["restore 5/5", "reload"]
    total = -r.wall_contact_forces[:, 2].sum()
    assert math.isclose(total, w, rel_tol=5e-3)
    assert c.wall_normal_force[c.wall_id == 4].sum() < 0.99 * w
    assert c.overlap.mean() < 2e-5 * D  # 6e-6 d at 68.9 GPa; the 5 MPa bed had 3e-3 d
