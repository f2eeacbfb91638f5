"""[gas] / [radiation] scene tables and the rve gas/radiation options (effects gas-conduction, radiation)."""
from __future__ import annotations

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest

from dem.thermal import GasSettings, RadiationSettings
from granetc.cli import main
from granetc.scene.core import load_scene, run_scene, scene_from_mapping

DATA = Path(__file__).resolve().parents[1] / "dem" / "thermal" / "data" / "compressed_500.npz"


def _scene(**extra):
    data = {"kind": "rve", "effects": ["contact-conduction"], "packing": {"lattice": "file", "file": str(DATA)},
            "thermal": {"bc": "border", "directions": "xyz"}}
    for k, v in extra.items():
        if k == "effects":
            data["effects"] = data["effects"] + v
        else:
            data[k] = v
    return data


def test_tables_build_the_path_settings():
    s = scene_from_mapping(_scene(effects=["gas-conduction", "radiation"], gas={"species": "helium", "pressure": 2e3},
                                  radiation={"emissivity": 0.7, "temperature": 800.0}))
    assert s.path_settings == {"gas-conduction": GasSettings(species="helium", pressure=2e3),
                               "radiation": RadiationSettings(emissivity=0.7, temperature=800.0)}
    s = scene_from_mapping(_scene(effects=["gas-conduction"]))  # no table: the defaults
    assert s.path_settings == {"gas-conduction": GasSettings()}
    assert scene_from_mapping(_scene()).path_settings == {}


@pytest.mark.parametrize("extra, msg", [
    (dict(gas={"pressure": 1e3}), r"\[gas\] is used only by effect 'gas-conduction'"),
    (dict(radiation={"emissivity": 0.5}), r"\[radiation\] is used only by effect 'radiation'"),
    (dict(effects=["gas-conduction"], gas={"presure": 1e3}), r"\[gas\] unknown gas key.*did you mean 'pressure'"),
    (dict(effects=["gas-conduction"], gas={"species": "xenon"}), r"\[gas\] gas species must be one of"),
    (dict(effects=["radiation"], radiation={"emissivity": 2.0}), r"\[radiation\] radiation emissivity"),
])
def test_table_errors(extra, msg):
    with pytest.raises(ValueError, match=msg):
        scene_from_mapping(_scene(**extra))


def _json(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def test_cli_and_toml_agree_and_gas_raises_k(tmp_path, capsys):
    argv = ["rve", str(DATA), "--bc", "border", "--direction", "all", "--json"]
    vac = _json(capsys, argv)
    gas = _json(capsys, argv + ["--gas", "argon", "--gas-pressure", "1e4", "--emissivity", "0.8",
                                "--temperature", "700"])
    assert gas["thermal"]["effects"] == ["contact-conduction", "gas-conduction", "radiation"]
    assert all(gas["k_e"][a] > vac["k_e"][a] for a in "xyz")
    toml = tmp_path / "g.toml"
    toml.write_text(textwrap.dedent(f"""
        kind = "rve"
        effects = ["contact-conduction", "gas-conduction", "radiation"]
        [packing]
        lattice = "file"
        file = "{DATA}"
        [thermal]
        bc = "border"
        directions = "xyz"
        [gas]
        species = "argon"
        pressure = 1e4
        temperature = 700.0
        [radiation]
        emissivity = 0.8
        temperature = 700.0
        """))
    res = run_scene(load_scene(toml), out=None)
    assert np.allclose([res["k_e"][a] for a in "xyz"], [gas["k_e"][a] for a in "xyz"], rtol=1e-12)


def test_cli_continuum_gas_and_errors(capsys):
    import argparse

    from granetc.kinds import rve

    p = argparse.ArgumentParser()
    rve.add_arguments(p)
    data, _, _ = rve.scene_from_args(p.parse_args([str(DATA), "--bc", "border", "--gas-conductivity", "0.03"]))
    assert data["gas"] == {"species": "none", "conductivity": 0.03} and "gas-conduction" in data["effects"]
    assert scene_from_mapping(data).path_settings["gas-conduction"].jump_length == 0.0
    assert main(["rve", str(DATA), "--gas-pressure", "1e3"]) == 2
    assert "--gas-pressure needs --gas" in capsys.readouterr().err
    assert main(["rve", str(DATA), "--temperature", "500"]) == 2
    assert "--temperature needs" in capsys.readouterr().err


def test_a_sweep_scene_takes_a_top_level_gas_table(tmp_path, capsys):
    """[gas] at the top of a sweep scene is the base table of its gas_pressure axis (one front door)."""
    import json

    from granetc.cli import main

    scene = tmp_path / "s.toml"
    scene.write_text('kind = "sweep"\neffects = ["contact-conduction", "wall-conduction", "gas-conduction"]\n'
                     '[gas]\nspecies = "air"\n[sweep]\npoint = "dem"\nstress = [1e5]\npacking = ["sc"]\n'
                     'n_particles = 27\nreplicates = 1\ngas_pressure = [1e3, 1e5]\n')
    assert main(["sweep", str(scene), "--out", str(tmp_path / "o"), "--executor", "serial", "--json", "--quiet"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["sweep"]["n_done"] == 2 and s["status"] == "ok"
    assert main(["scene", "check", str(scene)]) == 0
    capsys.readouterr()
    scene.write_text(scene.read_text().replace(', "gas-conduction"]', "]").replace("gas_pressure = [1e3, 1e5]\n", ""))
    assert main(["scene", "check", str(scene)]) == 2
    assert "gas table is read only by the effect 'gas-conduction'" in capsys.readouterr().err
