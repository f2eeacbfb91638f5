"""LAMMPS/LIGGGHTS interop (dem.io writers and readers, dem.frozen) and the public stepping API (dem.simulate).

The bed in tests/data/liggghts_bed_400 was settled under gravity by LIGGGHTS 3.8 (Debian's package)
with tests/liggghts/settle.py; its contacts file is LIGGGHTS' ``compute pair/gran/local id force
contactArea``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.frozen import box_excess, crop, freeze, frozen_result, particle_extent
from dem.io import (read_lammps_atoms, read_lammps_contacts, read_lammps_data, read_lammps_dump, write_lammps_data,
                    write_lammps_dump)

BED = Path(__file__).resolve().parents[1] / "data" / "liggghts_bed_400"
SOFT = dem.load_material(str(BED / "material.toml"))
MAT = dem.get_material("zhang2011")


def _poly(seed=0, periodic=(False, True, False)):
    rng = np.random.default_rng(seed)
    p = dem.random_loose(60, 3e-3, diameter_std=0.2, seed=seed, periodic=periodic)
    return dem.Packing(p.positions, p.radii, p.box_lo, p.box_hi, p.periodic, rng.integers(0, 2, p.n))


# ----------------------------------------------------------------------------------------- writers
def test_data_file_round_trip_is_exact(tmp_path):
    p = _poly(periodic=(False, False, False))
    m2 = dem.Material(name="b", density=7800.0)
    f = write_lammps_data(tmp_path / "bed.data", p, (MAT, m2))
    text = f.read_text().splitlines()
    assert "60 atoms" in text and "2 atom types" in text and "Atoms" in text
    q, rho = read_lammps_data(f)
    for a in ("positions", "radii", "box_lo", "box_hi", "material_ids"):
        assert np.array_equal(getattr(q, a), getattr(p, a)), a
    np.testing.assert_array_equal(rho, np.where(p.material_ids == 0, MAT.density, 7800.0))
    # atom lines are "id type diameter density x y z"
    first = text[text.index("Atoms") + 2].split()
    assert int(first[0]) == 1 and int(first[1]) == p.material_ids[0] + 1
    assert float(first[2]) == 2 * p.radii[0] and float(first[4]) == p.positions[0, 0]


def test_dump_round_trip_is_exact_with_periodic_flags(tmp_path):
    p = _poly()
    f = write_lammps_dump(tmp_path / "bed.dump", p, timestep=7)
    q, ids, ts = read_lammps_atoms(f)
    assert ts == 7 and list(ids) == list(range(1, p.n + 1))
    for a in ("positions", "radii", "box_lo", "box_hi", "periodic", "material_ids"):
        assert np.array_equal(getattr(q, a), getattr(p, a)), a


def test_writers_need_a_material_per_id(tmp_path):
    with pytest.raises(ValueError, match="material id 1"):
        write_lammps_data(tmp_path / "x.data", _poly(), (MAT,))


# ----------------------------------------------------------------------------------------- refusals
DUMP = """ITEM: TIMESTEP
100
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
0 0.01
0 0.01
0 0.01
ITEM: ATOMS id type x y z radius
1 1 0.002 0.005 0.005 0.001
2 1 0.004 0.005 0.005 0.001
"""


@pytest.mark.parametrize("text, word", [
    (DUMP.replace("BOX BOUNDS ff ff ff\n0 0.01\n0 0.01\n0 0.01",
                  "BOX BOUNDS xy xz yz ff ff ff\n0 0.01 0.001\n0 0.01 0\n0 0.01 0"), "triclinic"),
    (DUMP.replace("z radius", "z vx").replace("0.005 0.001", "0.005 0.0"), "no radius"),
    ("ITEM: UNITS\nlj\n" + DUMP, "units 'lj'"),
    ("ITEM: UNITS\nsi\n" + DUMP + "ITEM: UNITS\ncgs\n" + DUMP, "mixes unit styles"),
    (DUMP.replace("2 1 0.004", "1 1 0.004"), "appears twice"),
])
def test_dump_reader_refuses_what_it_cannot_honour(tmp_path, text, word):
    f = tmp_path / "bad.dump"
    f.write_text(text)
    with pytest.raises(ValueError, match=word):
        read_lammps_dump(f)


def test_si_units_line_is_accepted(tmp_path):
    f = tmp_path / "si.dump"
    f.write_text("ITEM: UNITS\nsi\n" + DUMP)
    assert read_lammps_dump(f).n == 2


def test_data_reader_refuses_triclinic_and_other_atom_styles(tmp_path):
    f = write_lammps_data(tmp_path / "a.data", _poly(periodic=(False, False, False)), (MAT, MAT))
    text = f.read_text()
    (tmp_path / "tri.data").write_text(text.replace("\n\nAtoms", "\n0.0 0.0 0.0 xy xz yz\n\nAtoms"))
    with pytest.raises(ValueError, match="triclinic"):
        read_lammps_data(tmp_path / "tri.data")
    (tmp_path / "atomic.data").write_text(text.replace("\nAtoms\n", "\nAtoms # atomic\n"))
    with pytest.raises(ValueError, match="atom_style 'atomic'"):
        read_lammps_data(tmp_path / "atomic.data")


def test_contacts_reader_refuses_unknown_layouts(tmp_path):
    _, ids, _ = read_lammps_atoms(BED / "bed.dump")
    lines = (BED / "contacts.dump").read_text().splitlines()
    k = lines.index(next(ln for ln in lines if ln.startswith("ITEM: ENTRIES")))
    cut = lines[:k + 1] + [" ".join(ln.split()[:5]) for ln in lines[k + 1:]]
    (tmp_path / "c.dump").write_text("\n".join(cut) + "\n")
    with pytest.raises(ValueError, match="5 columns per entry match no known"):
        read_lammps_contacts(tmp_path / "c.dump", ids)
    with pytest.raises(ValueError, match="not a 'dump local' frame"):
        read_lammps_contacts(BED / "bed.dump", ids)


# ----------------------------------------------------------------------------------------- frozen imports
def _bed():
    pk, ids, _ = read_lammps_atoms(BED / "bed.dump")
    lo, hi = particle_extent(pk)
    return pk, ids, np.maximum(lo, pk.box_lo), np.minimum(hi, pk.box_hi)


def test_liggghts_contact_forces_are_compressive_and_hertzian():
    pk, ids, _, _ = _bed()
    fc = read_lammps_contacts(BED / "contacts.dump", ids)
    assert fc.n_dropped == 0 and fc.contact_area is not None and np.all(fc.i < fc.j)
    fs = freeze(pk, SOFT, file_contacts=fc)
    geo = freeze(pk, SOFT)
    assert fs.source == "contacts file" and geo.source == "overlaps"
    net = fs.contacts
    assert fs.info["n_tensile_clipped"] <= 0.01 * net.n_contacts  # -f.n is the compressive force
    # the same pairs touch, and LIGGGHTS' Hertz force equals the elastic law at the overlaps (6-digit dump)
    assert set(zip(net.i, net.j)) == set(zip(geo.contacts.i, geo.contacts.j))
    big = net.normal_force > np.median(net.normal_force)
    ratio = geo.contacts.normal_force[big] / net.normal_force[big]
    assert np.median(ratio) == pytest.approx(1.0, abs=0.01)


def test_frozen_bed_obeys_the_static_balances():
    """A static bed on a frictionless floor at z = 0 between frictionless side walls, open top (exact at rest):
    the floor carries the weight, and the Love-Weber sum_c f_z l_z equals the virial g sum_p m_p z_p."""
    pk, ids, lo, hi = _bed()
    bed, keep = crop(pk, lo, hi)
    assert keep.size == pk.n and np.array_equal(bed.box_lo, lo)
    fs = freeze(bed, SOFT, file_contacts=read_lammps_contacts(BED / "contacts.dump", ids), keep=keep,
                n_original=pk.n)
    res = frozen_result(bed, fs.contacts, SOFT, forces=fs.forces)
    mass = 4.0 / 3.0 * math.pi * bed.radii ** 3 * SOFT.density
    virial = 9.81 * float(np.sum(mass * (bed.positions[:, 2] - 0.0)))
    floor = fs.contacts.wall_id == 4
    assert fs.contacts.wall_normal_force[floor].sum() == pytest.approx(9.81 * mass.sum(), rel=2e-3)
    assert res.stress_tensor[2, 2] * bed.volume == pytest.approx(virial, rel=2e-3)
    assert res.frozen and res.contact_forces is not None
    # forces from the overlaps: normal only (the file's tangential parts are missing), ~1 % low here
    geo = freeze(bed, SOFT)
    assert frozen_result(bed, geo.contacts, SOFT).stress_tensor[2, 2] * bed.volume == pytest.approx(virial, rel=0.03)


def test_crop_region_and_box_excess():
    pk, _, lo, hi = _bed()
    assert box_excess(pk, pk.box_lo, pk.box_hi)[2] > 10  # the LIGGGHTS header box holds the empty headspace
    assert np.all(box_excess(pk, lo, hi) < 1e-9)
    mid = 0.5 * (lo + hi)
    sub, keep = crop(pk, lo, np.array([hi[0], hi[1], mid[2]]))
    assert sub.n == int(np.sum(pk.positions[:, 2] <= mid[2])) and sub.box_hi[2] == mid[2]
    np.testing.assert_array_equal(sub.positions, pk.positions[keep])
    with pytest.raises(ValueError, match="holds no sphere"):
        crop(pk, hi + 1.0, hi + 2.0)
    per = dem.simple_cubic((4, 4, 4), 1e-3, periodic=(True, False, False))
    assert crop(per, per.box_lo, per.box_hi)[0].periodic[0]
    assert not crop(per, per.box_lo, per.box_hi - [1e-3, 0, 0])[0].periodic[0]


# ----------------------------------------------------------------------------------------- dem.simulate
@pytest.fixture(scope="module")
def dense():
    return dem.compress(dem.random_loose(120, 4e-3, diameter_std=0.2, seed=3), MAT, 1e4).packing


def test_simulate_resumes_exactly_including_spring_history(dense, tmp_path):
    eff = ("friction", "gravity")
    whole = dem.simulate(dense, MAT, steps=1200, effects=eff)
    half = dem.simulate(dense, MAT, steps=600, effects=eff)
    assert half.state.shear_pairs.shape[0] > 0 and half.n_steps == 600
    half.state.save(tmp_path / "state.npz")
    rest = dem.simulate(dem.SimulationState.load(tmp_path / "state.npz"), MAT, steps=600, effects=eff)
    assert rest.state.step == 1200 and rest.state.time == pytest.approx(whole.state.time, rel=1e-12)
    moved = np.abs(whole.packing.positions - dense.positions).max()
    assert moved > 1e-7
    assert np.abs(rest.packing.positions - whole.packing.positions).max() <= 1e-6 * moved
    # dropping the tangential springs changes the trajectory: the history is what made it exact
    s = half.state
    bare = dem.SimulationState(s.packing, s.velocities, s.angular_velocities, s.wall_velocities, s.time, s.step)
    other = dem.simulate(bare, MAT, steps=600, effects=eff)
    assert np.abs(other.packing.positions - whole.packing.positions).max() > 1e-3 * moved


def test_simulate_fixed_walls_stay_and_servo_walls_reach_the_stress(dense):
    fixed = dem.simulate(dense, MAT, steps=500, effects=("friction", "gravity"))
    np.testing.assert_array_equal(fixed.packing.box_lo, dense.box_lo)
    np.testing.assert_array_equal(fixed.packing.box_hi, dense.box_hi)
    servo = dem.simulate(dense, MAT, walls="servo", stress=2e4)
    assert servo.static and servo.averages.mean_stress == pytest.approx(2e4, rel=0.01)
    zero = dem.simulate(dense, MAT, steps=0)
    assert zero.n_steps == 0 and np.array_equal(zero.packing.positions, dense.positions)


@pytest.mark.parametrize("kw, word", [({"stress": 1e4}, "only used with walls='servo'"),
                                      ({"walls": "servo"}, "needs a target stress"),
                                      ({"walls": "moving"}, "walls must be one of"),
                                      ({"steps": -1}, "steps must be"),
                                      ({"dt": 1.0}, "above the stability bound")])
def test_simulate_bad_arguments(dense, kw, word):
    with pytest.raises(ValueError, match=word):
        dem.simulate(dense, MAT, **kw)
