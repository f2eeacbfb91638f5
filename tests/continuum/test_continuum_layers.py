"""Layering: continuum sits below granetc and sees only upscale.laws; importing it pulls in no granetc
and no dem, and config/fields (plain numpy) import no dolfinx."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _loaded(imports: str) -> dict:
    code = (f"import json, sys, continuum\n{imports}\n"
            "print(json.dumps({'file': continuum.__file__, 'loaded': sorted({m.split('.')[0] for m in sys.modules}"
            " & {'granetc', 'dem', 'numba', 'dolfinx', 'gmsh', 'petsc4py', 'mpi4py'})}))")
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_config_and_fields_import_no_granetc_dem_or_fenicsx():
    out = _loaded("import continuum.config, continuum.fields, upscale.laws")
    assert Path(out["file"]).resolve().parent == ROOT / "continuum"  # this checkout, not another install
    assert out["loaded"] == []


def test_every_continuum_module_imports_no_granetc_or_dem():
    out = _loaded("import importlib, pkgutil\n"
                  "for m in pkgutil.walk_packages(continuum.__path__, 'continuum.'):\n"
                  "    if not m.name.endswith('__main__'):\n"
                  "        importlib.import_module(m.name)")
    assert not {"granetc", "dem", "numba"} & set(out["loaded"]), out["loaded"]
