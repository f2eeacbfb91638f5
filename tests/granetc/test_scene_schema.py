"""Scene validation: every bad scene fails `granetc scene check` with one clear line and exit 2."""
from __future__ import annotations

import json
import textwrap

import pytest

from granetc.cli import main
from granetc.scene import load_scene, scene_from_mapping
from granetc.scene.core import apply_overrides, parse_override
from granetc.scene.templates import template

PACK = """\
kind = "pack"
effects = ["friction"]
[packing]
lattice = "random"
n = 50
diameter = 4e-3
[loading]
stress = 1e5
"""

RVE = """\
kind = "rve"
effects = ["contact-conduction", "wall-conduction"]
[packing]
lattice = "sc"
cells = [2, 2, 2]
diameter = 4e-3
[loading]
stress = 1e5
"""


def _check(tmp_path, capsys, text):
    p = tmp_path / "s.toml"
    p.write_text(textwrap.dedent(text))
    rc = main(["scene", "check", str(p)])
    out = capsys.readouterr()
    return rc, out.out, out.err


# (scene text, a fragment the single error line must contain)
BAD = {
    "typo in a top-level key": (PACK + "[lodaing]\nstress = 1\n", "did you mean 'loading'"),
    "typo in a scene key": (PACK.replace("n = 50", "nn = 50"), "did you mean 'n'"),
    "typo in a material key": (PACK + "[material]\nyoungs_modulos = 1e9\n", "did you mean 'youngs_modulus'"),
    "typo in the kind": (PACK.replace('kind = "pack"', 'kind = "rev"'), "did you mean 'rve'"),
    "unknown effect": (PACK.replace('["friction"]', '["fricton"]'), "did you mean 'friction'"),
    "wrong type": (PACK.replace("n = 50", 'n = "fifty"'), "[packing].n must be an integer"),
    "wrong type of a vector": (PACK.replace("stress = 1e5", 'stress = [1e5, 1e5]'), "[loading].stress must be"),
    "wrong type in a material": (PACK + '[material]\ndensity = "heavy"\n', "density must be a finite number"),
    "negative stress": (PACK.replace("stress = 1e5", "stress = -1e5"), "stress must be > 0 Pa"),
    "negative stress component": (PACK.replace("stress = 1e5", "stress = [1e5, -1.0, 1e5]"), "stress must be > 0 Pa"),
    "effect needing another effect": (PACK.replace('["friction"]', '["rough-contact"]'),
                                      "needs effect 'contact-conduction'"),
    "rough-contact with zero roughness": (
        RVE.replace('"wall-conduction"]', '"wall-conduction", "rough-contact"]')
        + "[material]\nroughness = 0.0\n", "effect 'rough-contact' needs [material].roughness > 0"),
    "an effect this kind does not implement": (
        RVE.replace('"wall-conduction"]', '"wall-conduction", "heat-source"]'),
        "effect 'heat-source' is not used by kind = 'rve'"),
    "an effect nothing implements": (RVE.replace('"wall-conduction"]', '"wall-conduction", "thermal-expansion"]'),
                                     "unknown effect 'thermal-expansion'"),
    "border thickness with walls": (RVE + "[thermal]\nborder_thickness = 1e-3\n",
                                    "[thermal].border_thickness is used only with bc = 'border'"),
    "mechanics effect on a frozen packing": (
        'kind = "pack"\neffects = ["friction"]\n[packing]\nlattice = "file"\nfile = "FROZEN"\n',
        "effect 'friction' is unused"),
    "walls bc without wall-conduction": (RVE.replace(', "wall-conduction"]', ']')
                                         + "[thermal]\nbc = \"walls\"\n", "needs effect 'wall-conduction'"),
    "explicit-only key with the steady solver": (RVE + "[thermal]\nzeta = 1e-5\n",
                                                 "[thermal].zeta is used only with solver = 'explicit'"),
    "transient with the steady solver": (
        RVE.replace('"wall-conduction"]', '"wall-conduction", "transient"]'), "effect 'transient' is unused"),
    "wall-conduction with border regions": (RVE + "[thermal]\nbc = \"border\"\n",
                                            "effect 'wall-conduction' is unused"),
    "typo in a thermal key": (RVE + "[thermal]\nsolvr = \"steady\"\n",
                              "did you mean 'solver'"),
    "unused parameter: roughness without rough-contact": (RVE + "[material]\nroughness = 1e-7\n",
                                                          "used only by effect 'rough-contact'"),
    "unused parameter: gravity vector without gravity": (PACK + "[compression]\ngravity = [0.0, 0.0, -9.81]\n",
                                                         "used only by effect 'gravity'"),
    "unused parameter: friction coefficient without friction": (
        PACK.replace('["friction"]', "[]") + "[material]\nfriction = 0.3\n", "used only by effect 'friction'"),
    "unused parameter: a thermal section without conduction": (PACK + "[thermal]\nsolver = \"steady\"\n",
                                                               "unknown key 'thermal'"),
    "unused parameter: cells for a random packing": (PACK.replace("n = 50", "n = 50\ncells = [2, 2, 2]"),
                                                     "'cells' is not used by lattice = 'random'"),
    "rve without conduction": (RVE.replace('["contact-conduction", "wall-conduction"]', "[]"),
                               "kind = 'rve' needs effect 'contact-conduction'"),
    "an empty stress table": (PACK.replace("stress = 1e5", "stress = []"), "[loading].stress must be"),
    "missing kind": (PACK.replace('kind = "pack"', ""), "scene has no 'kind'"),
    "effects not a list": (PACK.replace('["friction"]', '"friction"'), "effects must be a list"),
    "duplicate effect": (PACK.replace('["friction"]', '["friction", "friction"]'), "listed twice"),
    "unknown lattice": (PACK.replace('"random"', '"fcc2"'), "did you mean 'fcc'"),
    "lattice without its size": (RVE.replace("cells = [2, 2, 2]", ""), "needs 'cells'"),
    "not TOML": ("kind = \n", "not valid TOML"),
    "unknown material preset": (PACK + 'material = "zhang2012"\n'.replace("material", "") , ""),
}
BAD.pop("unknown material preset")
BAD["unknown material preset"] = ('material = "zhang2012"\n' + PACK, "unknown material 'zhang2012'")


@pytest.mark.parametrize("case", sorted(BAD), ids=lambda c: c.replace(" ", "-"))
def test_bad_scene_fails_check_with_one_line(tmp_path, capsys, case):
    text, fragment = BAD[case]
    if "FROZEN" in text:
        import dem
        from dem.thermal.testing import lattice_network

        pk = dem.simple_cubic((2, 2, 2), 1e-3)
        dem.io.save_packing(tmp_path / "frozen.npz", pk, lattice_network(pk, 1.0))
        text = text.replace("FROZEN", "frozen.npz")
    rc, out, err = _check(tmp_path, capsys, text)
    assert rc == 2, (case, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("granetc scene: error: ")
    assert fragment in lines[0], lines[0]


def test_good_scene_check_reports_kernels(tmp_path, capsys):
    rc, out, err = _check(tmp_path, capsys, PACK)
    assert rc == 0, err
    assert "mechanics: hertz + friction" in out
    assert "thermal: off (no thermal state is allocated)" in out
    assert "tangential spring history" in out


def test_smooth_rve_check_names_only_the_smooth_paths(tmp_path, capsys):
    rc, out, err = _check(tmp_path, capsys, RVE)
    assert rc == 0, err
    assert "mechanics: hertz (frictionless)" in out
    assert "thermal: contact-conduction + wall-conduction; steady solver" in out
    assert "tangential spring history" not in out and "rough" not in out


def test_rough_rve_plan_names_the_rough_pairs(tmp_path, capsys):
    text = RVE.replace('"wall-conduction"]', '"wall-conduction", "rough-contact"]') \
        .replace("diameter = 4e-3", "diameter = 4e-3\nrough_pairs = [[0, 1]]")
    p = tmp_path / "s.toml"
    p.write_text(text)
    assert main(["scene", "check", str(p), "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert "rough-contact" in plan["thermal"] and plan["rough_pairs"] == [[0, 1]]


def test_check_json_plan(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text(PACK)
    assert main(["scene", "check", str(p), "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["ok"] and plan["thermal"] is None and plan["mechanics"] == ["hertz", "friction"]


def test_defaults_are_those_of_the_specs():
    s = scene_from_mapping({"kind": "pack", "packing": {"lattice": "sc", "cells": [2, 2, 2]}})
    assert s.loading.stress_xyz == (1e5, 1e5, 1e5) and s.packing.diameter is None and s.effects == frozenset()


def test_inline_material_overrides_preset():
    data = {"kind": "pack", "effects": ["friction"], "material": {"preset": "zhang2011", "friction": 0.2},
            "packing": {"lattice": "random", "n": 10, "diameter": 1e-3}, "loading": {"stress": 1e4}}
    s = scene_from_mapping(data)
    assert s.material.friction == 0.2 and s.material.youngs_modulus == 6.89e10
    assert s.loading.stress_xyz == (1e4, 1e4, 1e4)


def test_overrides_are_toml_values(tmp_path):
    assert parse_override("packing.n=200") == (["packing", "n"], 200)
    assert parse_override("loading.stress=[1e5, 2e5, 3e5]")[1] == [1e5, 2e5, 3e5]
    assert parse_override("packing.lattice=sc")[1] == "sc"
    d = apply_overrides({"packing": {"n": 1}}, ["packing.n=5", "output.dir=x"])
    assert d == {"packing": {"n": 5}, "output": {"dir": "x"}}
    p = tmp_path / "s.toml"
    p.write_text(PACK)
    assert load_scene(p, ["packing.n=7"]).packing.n == 7
    with pytest.raises(ValueError, match="--set needs KEY=VALUE"):
        parse_override("packing.n")


def test_cases_validate_each_case():
    data = {"kind": "rve", "effects": ["contact-conduction", "wall-conduction"],
            "packing": {"lattice": "sc", "cells": [2, 2, 2], "diameter": 8e-3}, "loading": {"stress": 1e5},
            "cases": [{"name": "a"}, {"name": "b", "packing": {"cells": [4, 4, 4], "diameter": 4e-3}},
                      {"name": "rough", "effects": ["contact-conduction", "wall-conduction", "rough-contact"]}]}
    s = scene_from_mapping(data)
    assert [c.name for c in s.cases] == ["a", "b", "rough"]
    assert s.cases[1].packing.cells == (4, 4, 4) and s.cases[1].packing.diameter == 4e-3
    assert "rough-contact" in s.cases[2].effects and "rough-contact" not in s.cases[0].effects
    data["cases"].append({"name": "bad", "loading": {"stress": -1.0}})
    with pytest.raises(ValueError, match="cases.*'bad'.*stress must be > 0"):
        scene_from_mapping(data)


@pytest.mark.parametrize("kind", ["pack", "rve", "sweep", "compare", "bed"])
def test_template_is_accepted_by_check(tmp_path, capsys, kind):
    p = tmp_path / f"{kind}.toml"
    assert main(["scene", "new", kind, "-o", str(p)]) == 0
    capsys.readouterr()
    rc = main(["scene", "check", str(p)])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert main(["scene", "new", kind, "-o", str(p)]) == 2  # no silent overwrite
    assert "exists" in capsys.readouterr().err


def test_new_unknown_kind(capsys):
    assert main(["scene", "new", "sweeep"]) == 2
    assert "did you mean 'sweep'" in capsys.readouterr().err


def test_template_names_every_kind():
    for kind in ("pack", "rve", "sweep", "bed", "compare"):
        assert f'kind = "{kind}"' in template(kind)


def test_synthetic_sweep_plan_allocates_no_particles(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text('kind = "sweep"\neffects = ["friction", "contact-conduction"]\n[sweep]\npoint = "synthetic"\n'
                 'stress = [1e4, 1e5]\nn_particles = 300\n')
    assert main(["scene", "check", str(p), "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["mechanics"] == plan["thermal"] == "synthetic" and plan["arrays"] == []
    assert main(["scene", "check", str(p)]) == 0
    text = capsys.readouterr().out
    assert "synthetic points" in text and "arrays:" not in text and "velocities" not in text
    p.write_text(p.read_text().replace('point = "synthetic"\n', '') + '[thermal]\nbc = "border"\n')  # DEM: particles
    assert main(["scene", "check", str(p), "--json"]) == 0
    assert "velocities (N,3)" in json.loads(capsys.readouterr().out)["arrays"]
