"""dem never imports granetc (the CLI layer sits above the packages and calls down)."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_dem_imports_no_granetc():
    code = ("import sys, dem, dem.io, dem.compress, dem.frozen, dem.thermal, dem.thermal.export; "
            "print([m for m in sys.modules if m.split('.')[0] == 'granetc'])")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_no_package_below_granetc_mentions_it_in_an_import():
    for pkg in ("dem", "upscale", "continuum"):
        for path in (ROOT / pkg).rglob("*.py"):
            for line in path.read_text().splitlines():
                s = line.strip()
                assert not (s.startswith(("import granetc", "from granetc"))), f"{path}: {s}"
