"""granetc pack/rve with packings from other DEM codes: --frozen, --relax, --steps, --region, --contacts, --out .data/.dump.

Acceptance of issue 11: ``granetc rve DUMP --frozen --bc border ... --direction all --json`` on a bed
settled by LIGGGHTS gives the tensor of the bed itself (the default region is the particles'
extent), equal to the Python-API value on the cropped box. The default suite uses the shipped
400-sphere LIGGGHTS bed (tests/data/liggghts_bed_400); the slow test settles 5000 spheres with
Debian's ``liggghts`` where it is installed.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.frozen import particle_extent
from dem.io import read_lammps_atoms, read_lammps_data, read_lammps_dump
from granetc.cli import main

ROOT = Path(__file__).resolve().parents[2]
BED = ROOT / "tests" / "data" / "liggghts_bed_400"
sys.path.insert(0, str(ROOT / "tests" / "liggghts"))
import settle  # noqa: E402

needs_liggghts = pytest.mark.skipif(shutil.which("liggghts") is None,
                                    reason="LIGGGHTS is not installed (Debian: apt-get install liggghts)")


def _json(capsys, argv) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def _api_tensor(dump: Path, material: Path, thickness: float, box: str = "extent") -> np.ndarray:
    """The Python-API ETC tensor of a frozen dump: detect_contacts + compute_etc on the given box."""
    from dem.thermal import ThermalSettings, compute_etc

    pk = read_lammps_dump(dump)
    if box == "extent":
        lo, hi = particle_extent(pk)
        pk = dem.Packing(pk.positions, pk.radii, np.maximum(lo, pk.box_lo), np.minimum(hi, pk.box_hi))
    mat = dem.load_material(str(material))
    net = dem.detect_contacts(pk, mat)
    etc = compute_etc(pk, net, (mat,), ThermalSettings(bc="border", border_thickness=thickness, directions="xyz"),
                      effects={"contact-conduction"})
    return np.asarray(etc.tensor)


def _acceptance(capsys, dump: Path, material: Path, thickness: float) -> dict:
    out = _json(capsys, ["rve", str(dump), "--frozen", "--material", str(material), "--bc", "border",
                         "--border-thickness", str(thickness), "--direction", "all", "--json"])
    np.testing.assert_allclose(out["etc_tensor"], _api_tensor(dump, material, thickness), rtol=1e-9, atol=0)
    mech = out["mechanics"]
    assert mech["mode"] == "frozen" and mech["frozen_contacts"]["contacts"] == "overlaps of the packing"
    assert mech["n_contacts"] == mech["frozen_contacts"]["n_contacts"] > 0
    reg = mech["region"]
    assert reg["region_source"].startswith("the particles' extent") and "much larger" in reg["warning"]
    assert reg["file_box_excess_diameters"][2] > 5
    return out


def test_frozen_liggghts_bed_gives_the_tensor_of_the_bed_itself(capsys):
    out = _acceptance(capsys, BED / "bed.dump", BED / "material.toml", 0.004)
    # the header box (with the empty headspace) would give a much lower tensor: it is not what we report
    header = _api_tensor(BED / "bed.dump", BED / "material.toml", 0.004, box="header")
    assert np.linalg.eigvalsh(0.5 * (header + header.T)).max() < 0.7 * min(out["thermal"]["etc_eigenvalues"])


def test_contacts_file_path_agrees_with_the_overlaps(capsys):
    common = ["--frozen", "--material", str(BED / "material.toml"), "--bc", "border", "--border-thickness", "0.004",
              "--direction", "all", "--json"]
    geo = _json(capsys, ["rve", str(BED / "bed.dump"), *common])
    fil = _json(capsys, ["rve", str(BED / "bed.dump"), "--contacts", str(BED / "contacts.dump"), *common])
    fc = fil["mechanics"]["frozen_contacts"]
    assert fc["contacts"] == "contacts file contacts.dump" and fc["forces"].startswith("contacts file")
    assert fc["n_wall_contacts"] == geo["mechanics"]["n_wall_contacts"] and fc["contact_area_mean"] > 0
    assert fil["mechanics"]["packing_source"].startswith("file (frozen: contacts and forces from the contacts file")
    # LIGGGHTS' Hertz forces and granetc's elastic law at the 6-digit overlaps: the same conductances within 1 %
    np.testing.assert_allclose(fil["thermal"]["etc_eigenvalues"], geo["thermal"]["etc_eigenvalues"], rtol=0.01)


def test_text_output_says_which_path_and_where_the_forces_came_from(capsys):
    assert main(["pack", str(BED / "bed.dump"), "--frozen", "--material", str(BED / "material.toml")]) == 0
    cap = capsys.readouterr()
    assert "frozen:" in cap.out and "contacts from overlaps of the packing" in cap.out and "wall contacts" in cap.out
    assert "forces from hertz elastic law" in cap.out and "RVE region (the particles' extent" in cap.out
    assert "WARNING: the file's box is much larger than the packing" in cap.err


def test_a_file_without_forces_needs_an_explicit_choice(capsys):
    assert main(["rve", str(BED / "bed.dump")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and all(w in err for w in ("--frozen", "--relax", "--stress")), err


def test_gap_tolerance_and_region(capsys):
    base = ["pack", str(BED / "bed.dump"), "--frozen", "--material", str(BED / "material.toml"), "--json"]
    tight = _json(capsys, base)["mechanics"]
    loose = _json(capsys, base + ["--gap-tolerance", "1e-4"])["mechanics"]
    assert loose["n_contacts"] > tight["n_contacts"] and loose["frozen_contacts"]["gap_tolerance"] == 1e-4
    pk = read_lammps_dump(BED / "bed.dump")
    region = [0.0, 0.0, 0.0, 0.02, 0.02, 0.01]
    sub = _json(capsys, base + ["--region", *map(str, region)])["mechanics"]
    assert sub["n_particles"] == int(np.sum(pk.positions[:, 2] <= 0.01))
    assert sub["box_lo"] == region[:3] and sub["box_hi"] == region[3:]
    assert sub["region"]["region_source"] == "[packing].region"


def test_relax_and_steps_keep_the_walls_fixed(capsys):
    mat = str(BED / "material.toml")
    out = _json(capsys, ["pack", str(BED / "bed.dump"), "--relax", "--gravity", "--material", mat, "--json"])
    mech = out["mechanics"]
    assert mech["mode"] == "relax" and mech["converged"] and mech["n_steps"] > 0
    assert mech["box_hi"] == mech["region"]["region_hi"] and mech["box_lo"] == mech["region"]["region_lo"]
    assert "friction" in mech["effects"]
    out = _json(capsys, ["pack", "--random", "60", "--steps", "150", "--json"])
    assert out["mechanics"]["mode"] == "relax" and out["mechanics"]["n_steps"] == 150
    out = _json(capsys, ["pack", "--random", "60", "--steps", "150", "--stress", "1e4", "--json"])
    assert out["mechanics"]["mode"] == "compress" and out["mechanics"]["n_steps"] == 150
    assert out["mechanics"]["packing_source"] == "generated, 150 steps with servo walls"


def test_export_data_and_dump_round_trip_through_the_cli(tmp_path, capsys):
    for suffix in (".data", ".dump"):
        f = tmp_path / f"bed{suffix}"
        first = _json(capsys, ["pack", "--lattice", "fcc", "--cells", "2", "2", "2", "--diameter", "3e-3",
                               "--stress", "1e5", "--out", str(f), "--json"])
        pk = read_lammps_data(f)[0] if suffix == ".data" else read_lammps_atoms(f)[0]
        assert pk.n == first["mechanics"]["n_particles"] == 32
        np.testing.assert_array_equal(pk.box_hi, first["mechanics"]["box_hi"])
        again = _json(capsys, ["pack", str(f), "--frozen", "--json"])["mechanics"]
        # the walls overlap the outermost spheres: the region is the box, and the frozen state is the compressed
        # one (up to the compression's residual damping forces, unbalanced force ratio < 5e-3); the lattice's shear
        # stresses are those residuals and the locked-in tangential forces the frozen state does not have, which
        # depend on how it came to rest (a few Pa when round-off sends it through the spin limit cycle and the
        # stalled settling's spin limit, docs/dem.md round 9; < 1 Pa on round 10's direct path; 18 Pa, 1.8e-4 of the
        # mean, on round 11's, whose elastic contact limit takes longer steps in the approach): at most 5e-4 of it
        assert again["box_lo"] == first["mechanics"]["box_lo"] and again["box_hi"] == first["mechanics"]["box_hi"]
        mean = np.trace(first["mechanics"]["stress_tensor"]) / 3
        np.testing.assert_allclose(again["stress_tensor"], first["mechanics"]["stress_tensor"], rtol=5e-3,
                                   atol=5e-4 * mean)
        assert again["n_contacts"] == first["mechanics"]["n_contacts"]


def test_scene_keys_and_their_errors(tmp_path, capsys):
    from granetc.scene import load_scene

    def scene(loading="", packing=""):
        p = tmp_path / "s.toml"
        p.write_text(f'kind = "pack"\neffects = []\n[packing]\nlattice = "file"\nfile = "{BED / "bed.dump"}"\n'
                     f'{packing}\n[loading]\n{loading}\n')
        return load_scene(p)

    assert scene('mode = "frozen"\ngap_tolerance = 1e-5').sections["mode"] == "frozen"
    for loading, packing, word in (('mode = "frozen"\nstress = 1e5', "", "stress is unused"),
                                   ("gap_tolerance = 1e-5", "", "only used with mode"),
                                   ('mode = "frozen"\nsteps = 10', "", "steps is unused"),
                                   ('mode = "squash"', "", "not one of compress, relax, frozen"),
                                   ('mode = "relax"', f'contacts = "{BED / "contacts.dump"}"', "only used with"),
                                   ('mode = "frozen"', "region = [0, 0, 0, 1, 1]", "region"),
                                   ("", "", "--frozen")):
        with pytest.raises(ValueError, match=word):
            scene(loading, packing)


@needs_liggghts
def test_liggghts_example_continues_a_granetc_packing(tmp_path, capsys):
    shutil.copy(ROOT / "examples" / "liggghts" / "in.continue", tmp_path)
    shutil.copy(ROOT / "examples" / "liggghts" / "soft.toml", tmp_path)
    first = _json(capsys, ["pack", "--random", "150", "--diameter", "3e-3", "--stress", "1e3", "--material",
                           str(tmp_path / "soft.toml"), "--out", str(tmp_path / "bed.data"), "--json"])
    r = subprocess.run(["liggghts", "-in", "in.continue", "-echo", "none"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0 and "ERROR" not in r.stdout, r.stdout[-2000:]
    back = _json(capsys, ["pack", str(tmp_path / "continued.dump"), "--frozen", "--contacts",
                          str(tmp_path / "continued_contacts.dump"), "--material", str(tmp_path / "soft.toml"),
                          "--json"])["mechanics"]
    assert back["n_particles"] == 150
    # LIGGGHTS kept the walls where the data file put them: the stress stays near the 1 kPa it was made at
    s0 = np.trace(first["mechanics"]["stress_tensor"]) / 3
    assert 0.5 * s0 < np.trace(back["stress_tensor"]) / 3 < 2.0 * s0


@pytest.mark.slow
@needs_liggghts
def test_acceptance_on_a_5000_sphere_liggghts_bed(tmp_path, capsys):
    r = settle.settle(5000, tmp_path / "bed5000", width=0.05, height=0.125, steps=30000, dt=1e-5)
    out = _acceptance(capsys, r["dump"], r["material"], 0.012)
    assert out["mechanics"]["n_particles"] == 5000
