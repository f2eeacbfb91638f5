"""Only the effects a scene names are simulated: proofs by instrumentation.

- no ``contact-conduction``: dem.thermal is never imported, so no thermal state can exist;
- a frozen packing (a file with contact forces): the mechanics step is never called;
- smooth contacts: the roughness kernel is never evaluated (and the rough scene reaches it).
"""
from __future__ import annotations

import importlib
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import dem
import dem.io as io
from granetc.scene import load_scene, run_scene

ROOT = Path(__file__).resolve().parents[2]


class Called(AssertionError):
    pass


def _boom(*args, **kwargs):
    raise Called("a stage that the scene's effects do not call for was called")


def _frozen_sc(tmp_path, force=10.0, cells=(2, 2, 2), d=4e-3):
    """A simple cubic lattice with a prescribed normal force on every contact, saved with its contacts."""
    from dem.thermal.testing import lattice_network

    p = dem.simple_cubic(cells, 0.5 * d)
    net = lattice_network(p, force)
    path = tmp_path / "frozen.npz"
    io.save_packing(path, p, net)
    return path


def _rve_scene(tmp_path, effects, extra=""):
    path = tmp_path / "frozen_rve.toml"
    path.write_text(textwrap.dedent(f"""\
        kind = "rve"
        effects = {effects!r}
        [packing]
        lattice = "file"
        file = "frozen.npz"
        [thermal]
        bc = "walls"
        directions = "x"
        [output]
        dir = "{tmp_path / 'out'}"
        png = false
        vtu = false
        packing = false
        """).replace("'", '"') + extra)
    return path


def test_frozen_packing_never_calls_mechanics(tmp_path, monkeypatch):
    _frozen_sc(tmp_path, force=10.0)
    scene = load_scene(_rve_scene(tmp_path, ["contact-conduction", "wall-conduction"]))
    assert scene.frozen
    monkeypatch.setattr(dem, "compress", _boom)
    monkeypatch.setattr(sys.modules["dem.compress"], "compress", _boom)
    monkeypatch.setattr(sys.modules["dem.compress"], "_Engine", _boom)
    monkeypatch.setattr(importlib.import_module("dem.kernels"), "make_advance", _boom)
    out = run_scene(scene)
    assert out["plan"]["mechanics"] is None
    # exact: smooth simple cubic k_e = h / d = 2 k a / d, a = (3 F r_e / (4 E_e))^(1/3), r_e = d/4,
    # 1/E_e = 2 (1 - nu^2) / E (standard Hertz form)
    m = dem.get_material("zhang2011")
    d, F = 4e-3, 10.0
    a = (3.0 * F * (d / 4.0) * 2.0 * (1.0 - m.poisson_ratio ** 2) / (4.0 * m.youngs_modulus)) ** (1.0 / 3.0)
    assert out["k_e"]["x"] == pytest.approx(2.0 * m.conductivity * a / d, rel=1e-9)


def test_frozen_packing_rejects_mechanics_inputs(tmp_path):
    _frozen_sc(tmp_path)
    with pytest.raises(ValueError, match=r"frozen packing") as exc:
        load_scene(_rve_scene(tmp_path, ["contact-conduction", "wall-conduction"], "[compression]\nmax_steps = 10\n"))
    assert "[compression] is unused" in str(exc.value)
    with pytest.raises(ValueError, match="effect 'friction' is unused"):
        load_scene(_rve_scene(tmp_path, ["friction", "contact-conduction", "wall-conduction"]))
    # a stress asks for mechanics: the file is re-compressed, not used frozen
    again = load_scene(_rve_scene(tmp_path, ["friction", "contact-conduction", "wall-conduction"],
                                  "[loading]\nstress = 1e5\n"))
    assert not again.frozen


def test_smooth_scene_never_evaluates_the_roughness_kernel(tmp_path, monkeypatch):
    import dem.thermal.rough_resistance as rough

    _frozen_sc(tmp_path)
    monkeypatch.setattr(rough, "rough_resistance", _boom)
    monkeypatch.setattr(rough.ContactRoughness, "from_materials", classmethod(_boom))
    smooth = run_scene(load_scene(_rve_scene(tmp_path, ["contact-conduction", "wall-conduction"])))
    assert math.isfinite(smooth["k_e"]["x"]) and smooth["k_e"]["x"] > 0
    assert smooth["thermal"]["effects"] == ["contact-conduction", "wall-conduction"]
    # the instrument is on the path a rough scene takes
    rough_scene = load_scene(_rve_scene(tmp_path, ["contact-conduction", "wall-conduction", "rough-contact"]))
    with pytest.raises(Called):
        run_scene(rough_scene)


def test_scene_without_conduction_allocates_no_thermal_state(tmp_path):
    scene = tmp_path / "pack.toml"
    scene.write_text(textwrap.dedent(f"""\
        kind = "pack"
        effects = []
        [packing]
        lattice = "sc"
        cells = [2, 2, 2]
        diameter = 4e-3
        [loading]
        stress = 1e5
        [output]
        dir = "{tmp_path / 'out'}"
        png = false
        vtu = false
        """))
    code = textwrap.dedent(f"""\
        import json, sys
        from granetc.scene import load_scene, run_scene
        out = run_scene(load_scene({str(scene)!r}))
        print(json.dumps({{"thermal_imported": "dem.thermal" in sys.modules,
                          "plan_thermal": out["plan"]["thermal"], "keys": sorted(out)}}))
        """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    import json

    res = json.loads(r.stdout.strip().splitlines()[-1])
    assert res["thermal_imported"] is False
    assert res["plan_thermal"] is None
    assert "thermal" not in res["keys"]
