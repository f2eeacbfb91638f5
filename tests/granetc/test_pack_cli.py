"""granetc pack: JSON summary, output files, frozen states, bad input -> one line + exit 2."""
import json

import numpy as np
import pytest

import dem
from dem import detect_contacts, get_material, simple_cubic
from dem.io import load_packing, save_packing
from granetc.cli import main

FAST = ["--no-friction", "--unbalanced-force-tol", "1e-4"]


def test_pack_lattice_json_and_npz(tmp_path, capsys):
    out = tmp_path / "sc.npz"
    code = main(["pack", "--lattice", "sc", "--cells", "2", "2", "2", "--diameter", "2e-3", "--stress", "1e5",
                 "--out", str(out), "--json", *FAST])
    assert code == 0
    s = json.loads(capsys.readouterr().out)
    m = s["mechanics"]
    assert m["n_particles"] == 8 and m["converged"] and m["n_rattlers"] == 0 and s["status"] == "ok"
    assert m["coordination_number"] == pytest.approx(6.0)
    assert np.allclose(np.diag(m["stress_tensor"]), 1e5, rtol=2e-3)
    assert s["plan"]["mechanics"] == ["hertz"] and s["plan"]["effects"] == []
    for k in ("solid_fraction", "porosity", "unbalanced_force_ratio"):
        assert k in m
    assert "total" in s["timings"] and str(out) in s["files"]
    p, net, mats = load_packing(out)
    assert p.n == 8 and net.n_contacts == 12 and mats[0].name == "zhang2011"


def _frozen_file(tmp_path):
    p = simple_cubic((2, 2, 2), 1e-3)
    p = p.with_positions(p.positions * (1 - 1e-5) + 1e-8)
    mat = get_material("zhang2011")
    f = tmp_path / "frozen.npz"
    save_packing(f, p, detect_contacts(p, (mat,), tolerance=1e-6), (mat,))
    return f


def test_frozen_file_with_forces_skips_mechanics(tmp_path, monkeypatch, capsys):
    f = _frozen_file(tmp_path)

    def boom(*a, **k):
        raise AssertionError("compress must not run for a frozen packing")

    monkeypatch.setattr(dem, "compress", boom)  # the stages call dem.compress
    assert main(["pack", str(f), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["mechanics"]["frozen"] is True and s["mechanics"]["n_steps"] == 0 and s["plan"]["mechanics"] is None
    assert s["mechanics"]["n_contacts"] == 12
    with pytest.raises(AssertionError, match="must not run"):  # a stress option asks for mechanics
        main(["pack", str(f), "--stress", "1e5"])


@pytest.mark.parametrize("argv, word", [
    (["--lattice", "sc", "--diameter=-1e-3"], "diameter"),
    (["--lattice", "sc", "--diameter", "nan"], "diameter"),
    (["--random", "0"], "n must be >= 1"),
    (["--lattice", "sc", "--material", "unobtainium"], "unknown material"),
    (["--lattice", "sc", "--stress=-5"], "stress"),
    (["--lattice", "sc", "--seed", "3"], "not used by lattice = 'sc'"),
    (["--lattice", "sc", "--contact-model", "hooke"], "contact_model"),
    (["--lattice", "sc", "--periodic", "xq"], "--periodic"),
    (["--lattice", "sc", "--out", "p.txt"], "--out must end in .npz, .vtu, .data, .dump"),
    (["--lattice", "sc", "--frozen"], "needs a packing file"),
    (["--lattice", "sc", "--region", "0", "0", "0", "1", "1", "1"], "key 'region' is not used by lattice = 'sc'"),
])
def test_bad_input_is_one_line_and_exit_2(argv, word, capsys):
    assert main(["pack", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("granetc pack: error:"), err
    assert word in err, err


def test_bad_files_are_one_line_and_exit_2(tmp_path, capsys):
    mat = tmp_path / "m.toml"
    mat.write_text("densty = 1000\n")
    dump = tmp_path / "garbage.dump"
    dump.write_text("\x00\x01 not a dump")
    tiny = tmp_path / "tiny.dump"
    tiny.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1e-4\n0 1e-4\n0 1e-4\n"
                    "ITEM: ATOMS id type x y z radius\n1 1 0 0 0 1e-3\n")
    neg = tmp_path / "neg.dump"
    neg.write_text(tiny.read_text().replace("1e-4", "1").replace("0 0 0 1e-3", "0.5 0.5 0.5 -1e-3"))
    for argv, word in ((["--lattice", "sc", "--material", str(mat)], "did you mean 'density'"),
                       ([str(dump)], "not a LAMMPS dump"), ([str(tiny)], "smaller than the largest particle"),
                       ([str(neg)], "radii"), ([str(tmp_path / "missing.dump")], "does not exist")):
        assert main(["pack", *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and word in err, err


def test_help_mentions_the_options(capsys):
    assert main(["pack", "--help"]) == 0
    out = capsys.readouterr().out
    for opt in ("--lattice", "--cells", "--random", "--diameter-std", "--stress-xyz", "--material", "--seed",
                "--out", "--json", "--periodic", "--contact-model", "--set", "--frozen", "--relax", "--steps",
                "--region", "--contacts", "--gap-tolerance"):
        assert opt in out


def test_large_overlaps_are_reported(tmp_path, capsys):
    steel = tmp_path / "steel.toml"
    steel.write_text('name = "steel"\ndensity = 7800.0\nyoungs_modulus = 2e11\npoisson_ratio = 0.3\n')
    base = ["pack", "--lattice", "sc", "--cells", "2", "2", "2", "--diameter", "1e-4", "--material", str(steel),
            "--no-friction", "--unbalanced-force-tol", "1e-4", "--quiet"]
    assert main(base + ["--stress", "1e8"]) == 0
    out = capsys.readouterr().out
    assert "WARNING: the largest overlap is 2.4 % of the radius" in out  # the wall contacts (r_eff = r)
    assert main(base + ["--stress", "1e6", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert 1e-4 < s["mechanics"]["max_overlap_ratio"] < 0.01 and "WARNING" not in " ".join(s["report"])
