import json
import math

import numpy as np
import pytest

import dem
from granetc.cli import main
from dem.thermal.testing import lattice_network
from thermal_refs import hertz_conductance


@pytest.mark.slow  # runs dem.compress (its Numba compile dominates)
def test_rve_generated_sc_json(capsys, zhang):
    assert main(["rve", "--lattice", "sc", "--cells", "4", "4", "4", "--diameter", "4e-3", "--stress", "1e5",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("etc_tensor", "etc_eigenvalues", "etc_asymmetry", "k_e", "stress_tensor", "solid_fraction",
                "coordination_number", "n_particles", "n_contacts", "n_floating", "solver", "timings"):
        assert key in out, key
    sxx = out["stress_tensor"][0][0]
    assert math.isclose(sxx, 1e5, rel_tol=1e-2)
    k_exp = hertz_conductance(sxx * 4e-3 ** 2, 1e-3, zhang) / 4e-3  # SC: F = sigma d^2, k_e = h / d
    assert set(out["k_e"]) == {"x", "y", "z"}
    assert all(math.isclose(v, k_exp, rel_tol=1e-3) for v in out["k_e"].values())
    assert out["n_particles"] == 64 and out["modulus_form"] == "standard"


def test_rve_frozen_file_json_matches_library(tmp_path, capsys, zhang):
    pk = dem.simple_cubic((4, 4, 4), 2e-3)
    net = lattice_network(pk, 1e5 * 4e-3 ** 2)  # SC under 1e5 Pa: F = sigma d^2
    f = tmp_path / "sc.npz"
    dem.io.save_packing(f, pk, net, (zhang,))
    assert main(["rve", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("etc_tensor", "etc_eigenvalues", "etc_asymmetry", "k_e", "stress_tensor", "solid_fraction",
                "coordination_number", "n_particles", "n_contacts", "n_floating", "solver", "timings"):
        assert key in out, key
    k_exp = hertz_conductance(1e5 * 4e-3 ** 2, 1e-3, zhang) / 4e-3
    assert all(math.isclose(v, k_exp, rel_tol=1e-9) for v in out["k_e"].values())
    np.testing.assert_allclose(out["etc_eigenvalues"], k_exp, rtol=1e-9)
    assert math.isclose(out["stress_tensor"][0][0], 1e5, rel_tol=1e-9)
    assert out["packing_source"] == "file (frozen forces)"


def test_rve_file_border_exports(tmp_path, capsys, zhang):
    pk = dem.simple_cubic((6, 6, 6), 1e-3)
    net = lattice_network(pk, 2.0)
    f = tmp_path / "pk.npz"
    dem.io.save_packing(f, pk, net, (zhang,))
    exp, vtu, png = tmp_path / "net.npz", tmp_path / "t.vtu", tmp_path / "fig"
    assert main(["rve", str(f), "--bc", "border", "--border-thickness", "1d", "--direction", "y", "--rough",
                 "--json", "--export-network", str(exp), "--vtu", str(vtu), "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out["k_e"]) == ["y"] and out["bc"] == "border" and "rough-contact" in out["effects"]
    z = np.load(exp)
    assert z["pairs"].shape == (net.n_contacts, 2) and np.all(np.isfinite(z["temperature"]))
    assert np.all(z["conductance"] > 0) and z["heat_flow"].shape == (net.n_contacts,)
    import meshio

    m = meshio.read(vtu)
    assert m.points.shape[0] == pk.n and "temperature" in m.point_data
    assert (tmp_path / "fig_profile.png").stat().st_size > 0 and (tmp_path / "fig_network.png").stat().st_size > 0


def test_rve_user_errors(tmp_path, capsys):
    assert main(["rve", str(tmp_path / "missing.npz")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["rve", "--cells", "2", "2", "2", "--bc", "border", "--border-thickness", "5d"]) == 2
    assert "inner region" in capsys.readouterr().err
    assert main(["rve", "--border-thickness", "abc", "--bc", "border"]) == 2
