"""granetc rve and kind = "rve" scenes with bc = "periodic" and slope_convention (frozen packings: no mechanics)."""
import argparse
import json

import numpy as np
import pytest

import dem
import dem.io
from dem.thermal.testing import lattice_etc, lattice_network, lattice_stress_network
from granetc.cli import main
from granetc.kinds import rve
from granetc.scene import execute, scene_from_mapping

ZHANG = dem.get_material("zhang2011")
R = 2e-3


def _bcc_file(tmp_path, stress=1e6):
    pk = dem.bcc((3, 3, 3), R, periodic=(True, True, True))
    net = lattice_stress_network(pk, "bcc", np.eye(3) * stress)
    f = tmp_path / "bcc.npz"
    dem.io.save_packing(f, pk, net, (ZHANG,))
    return f


def test_cli_periodic_frozen_bcc_matches_closed_form(tmp_path, capsys):
    f = _bcc_file(tmp_path)
    assert main(["rve", str(f), "--bc", "periodic", "--direction", "all", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    k = lattice_etc("bcc", R, np.eye(3) * 1e6, ZHANG)[0, 0]
    np.testing.assert_allclose(out["thermal"]["etc_eigenvalues"], k, rtol=1e-9)
    assert out["thermal"]["bc"] == "periodic" and "wall-conduction" not in out["thermal"]["effects"]
    assert out["thermal"]["n_inner"] == 54 and "bc_implied_by" not in out["thermal"]


def test_scene_bc_periodic(tmp_path):
    f = _bcc_file(tmp_path)
    data = {"kind": "rve", "effects": ["contact-conduction"], "packing": {"lattice": "file", "file": str(f)},
            "thermal": {"bc": "periodic", "directions": "all"}}
    summary, _ = execute(scene_from_mapping(data, name="p", base_dir=tmp_path), None)
    np.testing.assert_allclose(summary["etc_tensor"], lattice_etc("bcc", R, np.eye(3) * 1e6, ZHANG),
                               rtol=1e-9, atol=1e-12)
    with pytest.raises(ValueError, match="wall-conduction"):
        scene_from_mapping({**data, "effects": ["contact-conduction", "wall-conduction"]}, name="p", base_dir=tmp_path)
    with pytest.raises(ValueError, match="explicit"):
        scene_from_mapping({**data, "thermal": {"bc": "periodic", "solver": "explicit"}}, name="p", base_dir=tmp_path)


def _args(argv):
    p = argparse.ArgumentParser()
    rve.add_arguments(p)
    return p.parse_args(argv)


def test_periodic_xyz_implies_bc_periodic_and_says_so():
    args = _args(["--lattice", "bcc", "--cells", "4", "4", "4", "--diameter", "4e-3", "--stress", "1e6",
                  "--periodic", "xyz", "--no-friction", "--direction", "all", "--json"])
    data, name, base = rve.scene_from_args(args)
    assert data["thermal"]["bc"] == "periodic" and "wall-conduction" not in data["effects"]
    scene = scene_from_mapping(data, name=name, base_dir=base)
    assert scene.thermal.bc == "periodic"
    result = {"thermal": {"bc": "periodic"}, "report": [], "files": [], "status": "ok"}
    assert rve.finish_cli(scene, result, {"_state": {"etc": "no export asked for"}}, args) == 0
    assert result["thermal"]["bc_implied_by"] == "--periodic xyz"
    assert "implied by --periodic xyz" in result["report"][-1]
    # partly periodic, or an explicit --bc: no implication
    assert _args(["--periodic", "xy"]).bc is None
    assert rve.scene_from_args(_args(["--periodic", "xy"]))[0]["thermal"].get("bc") is None
    assert rve.scene_from_args(_args(["--periodic", "xyz", "--bc", "border"]))[0]["thermal"]["bc"] == "border"


PAPER_ROUGH = {2: 1.9992, 4: 1.5490, 8: 1.0679}


@pytest.mark.parametrize("cells", [2, 4, 8])
def test_cli_table2_rough_column_with_paper_slope_convention(tmp_path, capsys, cells):
    """Table 2 set-up (SC in a 16 mm box, 5.43e5 Pa, F = sigma d^2), frozen: the paper's rough column within 0.5 %."""
    d = 16e-3 / cells
    pk = dem.simple_cubic((cells,) * 3, d / 2)
    f = tmp_path / "sc.npz"
    dem.io.save_packing(f, pk, lattice_network(pk, 5.43e5 * d * d), (ZHANG,))
    assert main(["rve", str(f), "--rough", "--slope-convention", "paper", "--direction", "x", "--json"]) == 0
    k = json.loads(capsys.readouterr().out)["k_e"]["x"]
    assert k == pytest.approx(PAPER_ROUGH[cells], rel=5e-3)
    assert main(["rve", str(f), "--rough", "--direction", "x", "--json"]) == 0  # physical: R_s 251x smaller
    k_phys = json.loads(capsys.readouterr().out)["k_e"]["x"]
    assert k_phys > 2.79


def test_slope_convention_needs_rough_contact(tmp_path):
    f = _bcc_file(tmp_path)
    assert main(["rve", str(f), "--bc", "periodic", "--slope-convention", "paper"]) == 2


@pytest.mark.parametrize("lattice, cells", [("sc", (3, 3, 3)), ("bcc", (4, 4, 4)), ("fcc", (3, 3, 3))])
def test_compressed_periodic_lattice_matches_closed_form(capsys, lattice, cells):
    """The issue's interface: a periodic cell servo-compressed to 1 MPa, then the periodic thermal mode; the
    tensor equals the closed form at the stress the cell carries and at its compressed lengths (1e-6), and is
    isotropic to 1e-9."""
    d = 4e-3
    argv = ["rve", "--lattice", lattice, "--cells", *map(str, cells), "--diameter", str(d), "--stress", "1e6",
            "--periodic", "xyz", "--no-friction", "--direction", "all", "--json", "--quiet"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["thermal"]["bc"] == "periodic" and out["thermal"]["bc_implied_by"] == "--periodic xyz"
    m = out["mechanics"]
    sigma = np.asarray(m["stress_tensor"])
    length = np.asarray(m["box_hi"]) - np.asarray(m["box_lo"])
    length0 = np.asarray(dem.LATTICES[lattice](cells, d / 2, periodic=(True,) * 3).lengths)
    K = lattice_etc(lattice, d / 2, sigma, ZHANG, stretch=length / length0)
    np.testing.assert_allclose(out["etc_tensor"], K, rtol=1e-6, atol=1e-6 * np.abs(K).max())
    ev = out["thermal"]["etc_eigenvalues"]
    assert max(ev) - min(ev) < 1e-9 * max(ev)
