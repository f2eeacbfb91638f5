"""granetc rve: the ETC of generated and frozen packings, exports, and user errors."""
import json
import math

import numpy as np
import pytest

import dem
from dem.thermal.testing import lattice_network
from granetc.cli import main

ZHANG = dem.get_material("zhang2011")


def hertz_conductance(force, r_e, mat):
    """Independent Eq. (14): h = 2 k (3 F r_e / 4 E_e)^(1/3), identical spheres, 1/E_e = 2 (1 - nu^2)/E."""
    e_e = mat.youngs_modulus / (2 * (1 - mat.poisson_ratio ** 2))
    return 2 * mat.conductivity * (3 * force * r_e / (4 * e_e)) ** (1 / 3)


@pytest.mark.slow  # runs dem.compress (its Numba compile dominates)
def test_rve_generated_sc_json(capsys):
    assert main(["rve", "--lattice", "sc", "--cells", "4", "4", "4", "--diameter", "4e-3", "--stress", "1e5",
                 "--direction", "all", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    sxx = out["mechanics"]["stress_tensor"][0][0]
    assert math.isclose(sxx, 1e5, rel_tol=1e-2)
    k_exp = hertz_conductance(sxx * 4e-3 ** 2, 1e-3, ZHANG) / 4e-3  # SC: F = sigma d^2, k_e = h / d
    assert set(out["k_e"]) == {"x", "y", "z"}
    assert all(math.isclose(v, k_exp, rel_tol=1e-3) for v in out["k_e"].values())
    assert out["mechanics"]["n_particles"] == 64 and out["thermal"]["modulus_form"] == "standard"


def _sc_file(tmp_path, cells=(4, 4, 4), r=2e-3, force=1e5 * 4e-3 ** 2):
    pk = dem.simple_cubic(cells, r)
    net = lattice_network(pk, force)
    f = tmp_path / "sc.npz"
    dem.io.save_packing(f, pk, net, (ZHANG,))
    return f, pk, net


def test_rve_frozen_file_json_matches_closed_form(tmp_path, capsys):
    f, _, _ = _sc_file(tmp_path)  # SC under 1e5 Pa: F = sigma d^2
    assert main(["rve", str(f), "--direction", "all", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    k_exp = hertz_conductance(1e5 * 4e-3 ** 2, 1e-3, ZHANG) / 4e-3
    assert all(math.isclose(v, k_exp, rel_tol=1e-9) for v in out["k_e"].values())
    np.testing.assert_allclose(out["thermal"]["etc_eigenvalues"], k_exp, rtol=1e-9)
    np.testing.assert_allclose(np.diag(out["etc_tensor"]), k_exp, rtol=1e-9)
    assert math.isclose(out["mechanics"]["stress_tensor"][0][0], 1e5, rel_tol=1e-9)
    assert out["mechanics"]["packing_source"].startswith("file (frozen")
    assert out["plan"]["mechanics"] is None


def test_one_direction_reports_no_tensor(tmp_path, capsys):
    f, _, _ = _sc_file(tmp_path)
    assert main(["rve", str(f), "--json"]) == 0  # the default direction is x
    out = json.loads(capsys.readouterr().out)
    assert list(out["k_e"]) == ["x"] and out["etc_tensor"] is None


def test_rve_file_border_exports(tmp_path, capsys):
    f, pk, net = _sc_file(tmp_path, (6, 6, 6), 1e-3, 2.0)
    exp, vtu, png = tmp_path / "net.npz", tmp_path / "t.vtu", tmp_path / "fig"
    assert main(["rve", str(f), "--bc", "border", "--border-thickness", "1d", "--direction", "y", "--rough",
                 "--json", "--export-network", str(exp), "--vtu", str(vtu), "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out["k_e"]) == ["y"] and out["thermal"]["bc"] == "border"
    assert "rough-contact" in out["thermal"]["effects"]
    assert out["thermal"]["border_thickness"] == pytest.approx(2e-3)
    z = np.load(exp)
    assert z["pairs"].shape == (net.n_contacts, 2) and np.all(np.isfinite(z["temperature"]))
    assert np.all(z["conductance"] > 0) and z["heat_flow"].shape == (net.n_contacts,)
    import meshio

    m = meshio.read(vtu)
    assert m.points.shape[0] == pk.n and "temperature" in m.point_data
    assert (tmp_path / "fig_profile.png").stat().st_size > 0 and (tmp_path / "fig_network.png").stat().st_size > 0


def test_rve_user_errors(tmp_path, capsys):
    f, _, _ = _sc_file(tmp_path, (2, 2, 2))
    for argv, word in (([str(tmp_path / "missing.npz")], "does not exist"),
                       ([str(f), "--bc", "border", "--border-thickness", "5d"], "inner region"),
                       ([str(f), "--border-thickness", "abc", "--bc", "border"], "border_thickness"),
                       ([str(f), "--border-thickness", "1e-3"], "used only with bc = 'border'"),
                       ([str(f), "--zeta", "1e-3"], "used only with solver = 'explicit'"),
                       ([str(f), "--direction", "w"], "directions"),
                       ([str(f), "--bc", "periodic"], "bc")):
        assert main(["rve", *argv]) == 2, argv
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and word in err, (argv, err)


def test_unconverged_packing_reports_no_etc_unless_allowed(capsys):
    argv = ["rve", "--lattice", "sc", "--cells", "2", "2", "2", "--diameter", "4e-3", "--no-friction",
            "--max-steps", "10", "--json"]
    assert main(argv) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "not static" and out["mechanics"]["converged"] is False
    assert out["k_e"] == {} and out["etc_tensor"] is None and out["thermal"] is None
    assert main(argv + ["--allow-unconverged"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["mechanics"]["converged"] is False and out["k_e"]["x"] > 0


def test_a_failing_case_keeps_the_others(tmp_path, capsys):
    f, _, _ = _sc_file(tmp_path, (6, 6, 6), 1e-3, 2.0)
    scene = tmp_path / "study.toml"
    scene.write_text(f'''kind = "rve"
effects = ["contact-conduction"]
[packing]
lattice = "file"
file = "{f}"
[thermal]
bc = "border"
border_thickness = "1d"
[[cases]]
name = "thin border"
[[cases]]
name = "too thick"
thermal = {{ border_thickness = 5e-2 }}
''')
    out = tmp_path / "o"
    assert main(["run", str(scene), "--out", str(out), "--json"]) == 1
    s = json.loads(capsys.readouterr().out)
    rows = {r["name"]: r for r in s["cases"]}
    assert rows["too thick"]["status"].startswith("failed: border_thickness")
    assert rows["thin border"]["status"] == "ok" and rows["thin border"]["k_e"]["x"] > 0
    assert (out / "cases" / "thin_border" / "summary.json").is_file()
    assert "Traceback" in (out / "cases" / "too_thick" / "error.txt").read_text()


def test_unwritable_outputs_are_refused_before_running(tmp_path, capsys):
    import os

    f, _, _ = _sc_file(tmp_path, (2, 2, 2))
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o500)
    if os.access(ro, os.W_OK):  # root ignores permissions: use a path under a regular file instead
        bad = tmp_path / "file.txt"
        bad.write_text("x")
        target = bad / "t.vtu"
    else:
        target = ro / "t.vtu"
    assert main(["rve", str(f), "--vtu", str(target)]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_one_direction_has_no_tensor_in_the_thermal_summary_either(tmp_path, capsys):
    f, _, _ = _sc_file(tmp_path)
    assert main(["rve", str(f), "--direction", "y", "--json"]) == 0
    th = json.loads(capsys.readouterr().out)["thermal"]
    assert th["etc_tensor"] is None and th["etc_symmetric"] is None and list(th["k_e"]) == ["y"]


def test_a_late_failure_keeps_the_compressed_packing(tmp_path, capsys, monkeypatch):
    """Single runs write progressively: the packing is on disk before the heat stage starts."""
    from granetc.scene import stages

    def broken(*a, **k):
        raise ValueError("heat stage broke")

    monkeypatch.setattr(stages, "thermal", broken)
    scene = tmp_path / "s.toml"
    scene.write_text('kind = "rve"\neffects = ["friction", "contact-conduction", "wall-conduction"]\n'
                     '[packing]\nlattice = "sc"\ncells = [2, 2, 2]\ndiameter = 4e-3\n[output]\nvtu = true\n')
    out = tmp_path / "o"
    assert main(["run", str(scene), "--out", str(out)]) == 2
    assert "heat stage broke" in capsys.readouterr().err
    pk, contacts, _ = dem.io.load_packing(out / "packing.npz")
    assert pk.n == 8 and contacts is not None and contacts.n_contacts == 12
    assert not (out / "packing.vtu").exists()  # written with the temperatures, after the heat stage
