"""mpi4py.futures and the local process pool give identical tables (seeds fixed)."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from upscale.sweep import run_sweep
from upscale.table import load_table

ROOT = Path(__file__).resolve().parents[2]

SCENE = """[sweep]
name = "mpi"
point = "synthetic"
stress = {min = 1e4, max = 1e7, num = 4}
replicates = 3
packing = [{kind = "random", friction = 0.0}, {kind = "random", friction = 0.5}]
[sweep.synthetic]
noise = 0.02
"""


@pytest.mark.mpi
def test_mpi4py_futures_with_two_workers_matches_local(tmp_path):
    mpiexec = shutil.which("mpiexec")
    if mpiexec is None:
        pytest.skip("mpiexec not found")
    pytest.importorskip("mpi4py")
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    # rank 0 runs granetc, ranks 1-2 are the two workers
    cmd = [mpiexec, "--oversubscribe", "-n", "3", sys.executable, "-m", "mpi4py.futures", "-m", "granetc",
           "sweep", str(scene), "--out", str(tmp_path / "mpi"), "--executor", "mpi", "--no-progress"]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "24/24 RVEs done" in r.stdout
    from upscale.cli import read_sweep_file

    local = run_sweep(read_sweep_file(scene), tmp_path / "local", executor="local", workers=2, progress=False)
    assert load_table(tmp_path / "mpi").data_equal(load_table(local.table))


def test_mpi_executor_outside_the_launcher_is_a_clear_error(tmp_path, synthetic_spec):
    pytest.importorskip("mpi4py")
    code = ("import sys; from upscale.sweep import make_executor\n"
            "try:\n    make_executor('mpi', 2, None)\nexcept ValueError as e:\n    print(e)\n")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert "python -m mpi4py.futures -m granetc" in r.stdout
