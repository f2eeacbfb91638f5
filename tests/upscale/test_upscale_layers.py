"""Layering: upscale sits below granetc and above dem; importing it pulls in neither granetc nor
(at import time) dem, numba, dolfinx or h5py."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

_CODE = """
import importlib, json, pkgutil, sys
import upscale
names = sorted(m.name for m in pkgutil.walk_packages(upscale.__path__, "upscale.") if not m.name.endswith("__main__"))
for name in names:
    importlib.import_module(name)
loaded = sorted({m.split(".")[0] for m in sys.modules} & {"granetc", "dem", "numba", "dolfinx", "h5py", "continuum"})
print(json.dumps({"file": upscale.__file__, "modules": names, "loaded": loaded}))
"""


def _run(code: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_importing_every_upscale_module_pulls_in_no_granetc_dem_numba_dolfinx_or_h5py():
    out = _run(_CODE)
    assert Path(out["file"]).resolve().parent == ROOT / "upscale"  # this checkout, not another install
    assert {"upscale.laws", "upscale.laws.power", "upscale.sweep", "upscale.table", "upscale.store",
            "upscale.cli"} <= set(out["modules"])
    assert out["loaded"] == []
