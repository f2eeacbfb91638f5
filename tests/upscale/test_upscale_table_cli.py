"""The HDF5 table (self-describing, round trip), its text/PNG views, and the CLI end to end."""
from __future__ import annotations

import json

import numpy as np
import pytest

from granetc.cli import main
from upscale.table import format_table, load_table, save_table

SCENE = """kind = "sweep"
[sweep]
name = "cli"
point = "synthetic"
stress = {min = 1e4, max = 1e7, num = 4}
replicates = 2
diameter = [4e-3, 6e-3]
packing = [{kind = "random", friction = 0.0}, {kind = "random", friction = 0.5}]
[sweep.synthetic]
form = "series"
reference_diameter = 6e-3
noise = 0.01
"""


def test_table_file_is_self_describing_and_round_trips(make_table, tmp_path):
    import h5py

    t = make_table()
    path = save_table(t, tmp_path / "t.h5")
    with h5py.File(path) as f:
        assert f.attrs["format"] == "granetc-etc-table"
        prov = json.loads(f.attrs["provenance"])
        assert prov["sweep"]["spec"]["replicates"] == 3 and len(prov["seeds"]) == 6
        assert {"numpy", "scipy", "python"} <= set(prov["versions"])
        assert f["points/K_mean"].attrs["units"] == "W/(m K)"
        assert f["points/target_stress"].attrs["units"] == "Pa"
        assert "standard deviation" in f["points/k_std"].attrs["description"]
        assert f["points/K_mean"].shape == (8, 3, 3)
    back = load_table(path)
    assert back.data_equal(t)
    assert list(back.points["packing"]) == list(t.points["packing"])


def test_format_table_lists_every_point(make_table):
    text = format_table(make_table())
    rows = [ln for ln in text.splitlines() if ln.strip().startswith(("1e+0",))]
    assert len(rows) == 8
    assert "±" in text and "random-mu0.5" in text


def test_cli_sweep_show_plot_fit_eval(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    out = tmp_path / "out"
    assert main(["sweep", str(scene), "--out", str(out), "--executor", "serial", "--no-progress", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["sweep"]["n_done"] == 32 and summary["sweep"]["n_failed"] == 0 and summary["status"] == "ok"
    assert main(["table", "show", str(out)]) == 0
    assert "granetc ETC table" in capsys.readouterr().out
    png = tmp_path / "t.png"
    assert main(["table", "plot", str(out / "table.h5"), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert capsys.readouterr().out.strip() == str(png)
    law = tmp_path / "series.json"
    assert main(["law", "fit", str(out), "--form", "series", "--out", str(law), "--json"]) == 0
    fit = json.loads(capsys.readouterr().out)
    assert fit["form"] == "series"
    # missing selection is a one-line user error (exit 2)
    assert main(["law", "fit", str(out), "--form", "power", "--out", str(tmp_path / "p.json")]) == 2
    assert "--select diameter=VALUE" in capsys.readouterr().err
    assert main(["law", "fit", str(out), "--form", "power", "--select", "diameter=6e-3",
                 "--out", str(tmp_path / "p.json")]) == 0
    capsys.readouterr()
    from upscale.laws import load_law

    py = load_law(law)
    br = py.branches.branches[0]  # evaluate on branch 0 at its second stress
    s, phi = float(br.stress[1]), float(br.porosity[1])  # plain floats: numpy 2 reprs np.float64(...)
    rc = main(["law", "eval", str(law), "--stress", f"{s!r}", "--porosity", f"{phi!r}", "--diameter", "4e-3",
               "--json"])
    assert rc == 0, capsys.readouterr().err
    ev = json.loads(capsys.readouterr().out)
    assert ev["k"][0] == pytest.approx(float(py.k(s, phi, diameter=4e-3)), rel=1e-12)
    assert np.asarray(ev["K"]).shape == (1, 3, 3)
    assert main(["law", "eval", str(law), "--stress", "1e9", "--porosity", "0.3"]) == 2
    assert "outside the validity range" in capsys.readouterr().err
    assert main(["law", "show", str(law)]) == 0
    assert "series law" in capsys.readouterr().out
    # re-running the finished sweep does nothing new
    assert main(["sweep", str(scene), "--out", str(out), "--executor", "serial", "--no-progress", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["sweep"]["n_skipped"] == 32


def test_sweep_file_errors(tmp_path, capsys):
    bad = tmp_path / "b.toml"
    bad.write_text('[sweep]\nreplicate = 3\n')
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "did you mean 'replicates'" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")]) == 2
