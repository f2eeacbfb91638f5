"""The two front doors agree: ``granetc KIND --options`` and ``granetc run`` of the equivalent TOML file
validate the same scene and give the same results (JSON compared key by key, timings aside)."""
from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest

import dem
from dem.thermal.testing import lattice_network
from granetc.cli import main


def _json(capsys, argv) -> dict:
    code = main(argv)
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def _strip(d):
    """Drop what legitimately differs between the doors: timings, file lists, the scene name."""
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if k not in ("timings", "files", "scene")}
    if isinstance(d, list):
        return [_strip(v) for v in d]
    return d


def _assert_same(a, b, path=""):
    if isinstance(a, dict):
        assert set(a) == set(b), (path, sorted(set(a) ^ set(b)))
        for k in a:
            _assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-12, abs=1e-300), path
    else:
        assert a == b, path


STUDIES = [
    ("pack", ["--lattice", "sc", "--cells", "2", "2", "2", "--diameter", "2e-3", "--stress", "2e5", "--no-friction"],
     """kind = "pack"
        [packing]
        lattice = "sc"
        cells = [2, 2, 2]
        diameter = 2e-3
        [loading]
        stress = 2e5
     """),
    ("pack", ["--lattice", "chain", "--cells", "5", "1", "1", "--diameter", "4e-3"],  # default stress, friction on
     """kind = "pack"
        effects = ["friction"]
        [packing]
        lattice = "chain"
        n = 5
        diameter = 4e-3
     """),
    ("rve", ["--lattice", "sc", "--cells", "3", "3", "3", "--diameter", "4e-3", "--stress", "1e5", "--no-friction",
             "--direction", "all"],
     """kind = "rve"
        effects = ["contact-conduction", "wall-conduction"]
        [packing]
        lattice = "sc"
        cells = [3, 3, 3]
        diameter = 4e-3
        [loading]
        stress = 1e5
        [thermal]
        directions = "all"
     """),
]


@pytest.mark.parametrize("kind, argv, toml", STUDIES, ids=["pack-sc", "pack-chain-defaults", "rve-sc"])
def test_options_and_scene_file_give_the_same_json(tmp_path, capsys, kind, argv, toml):
    scene = tmp_path / f"{kind}.toml"
    scene.write_text(textwrap.dedent(toml))
    by_options = _json(capsys, [kind, *argv, "--json"])
    by_file = _json(capsys, ["run", str(scene), "--out", str(tmp_path / "out"), "--json"])
    _assert_same(_strip(by_options), _strip(by_file))
    assert by_file["files"] and not by_options["files"]  # only the scene run writes its directory


def test_frozen_rve_border_study_both_ways(tmp_path, capsys):
    zhang = dem.get_material("zhang2011")
    pk = dem.simple_cubic((6, 6, 6), 1e-3)
    dem.io.save_packing(tmp_path / "sc.npz", pk, lattice_network(pk, 2.0), (zhang,))
    scene = tmp_path / "rve.toml"
    scene.write_text(textwrap.dedent("""\
        kind = "rve"
        effects = ["contact-conduction", "rough-contact"]
        [packing]
        lattice = "file"
        file = "sc.npz"
        [thermal]
        bc = "border"
        border_thickness = "1d"
        directions = "xz"
        """))
    by_options = _json(capsys, ["rve", str(tmp_path / "sc.npz"), "--bc", "border", "--border-thickness", "1d",
                                "--direction", "xz", "--rough", "--json"])
    by_file = _json(capsys, ["run", str(scene), "--out", str(tmp_path / "o"), "--json"])
    _assert_same(_strip(by_options), _strip(by_file))
    assert np.isfinite(by_file["k_e"]["x"]) and by_file["k_e"]["x"] == pytest.approx(by_file["k_e"]["z"], rel=1e-9)


def test_the_same_mistake_gets_the_same_error(tmp_path, capsys):
    scene = tmp_path / "bad.toml"
    scene.write_text('kind = "pack"\n[packing]\nlattice = "sc"\ncells = [2, 2, 2]\nseed = 3\n')
    assert main(["pack", "--lattice", "sc", "--cells", "2", "2", "2", "--seed", "3"]) == 2
    err_options = capsys.readouterr().err.split("error:", 1)[1]
    assert main(["run", str(scene)]) == 2
    err_file = capsys.readouterr().err.split("error:", 1)[1]
    assert err_options == err_file and "not used by lattice = 'sc'" in err_file
