"""``granetc bed``: the example scene through the CLI, serial and on 2 MPI ranks (``python -m granetc bed``)."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("dolfinx")

from markers import requires_mpirun  # noqa: E402

pytestmark = pytest.mark.dolfinx
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLE = os.path.join(ROOT, "examples", "bed_reactor.toml")
ENV = dict(os.environ, PYTHONPATH=ROOT, MPLBACKEND="Agg", OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")


def _run(cmd, tmp_path):
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=str(tmp_path), env=ENV, timeout=150)
    assert out.returncode == 0, out.stderr[-2000:]
    return out


def _bed(tmp_path, name, extra=()):
    return [sys.executable, "-m", "granetc", "bed", EXAMPLE, "--out", str(tmp_path / name), "--json",
            "--mesh-size", "0.008", *extra]


def test_cli_example_outputs(tmp_path):
    from granetc.cli import main

    out = _run(_bed(tmp_path, "serial"), tmp_path)
    s = json.loads(out.stdout)
    assert s["kind"] == "bed" and s["plan"]["continuum"]["heat_source"]
    s = s["bed"]
    for key in ("max_T", "min_T", "heat_flow_W", "energy_balance_error", "n_dofs", "solver_iterations", "timings"):
        assert key in s
    assert s["min_T"] >= 450.0 - 1e-9 and s["max_T"] > 500.0  # heated by the reaction above the 500 K wall
    # air at 1 bar, 500-526 K: the DEM law (examples/gas_sweep.toml) gives k ~ 0.58-0.78 W/(m K), more than
    # the 0.35 W/(m K) of the former constant-law example, which peaked at 553.2 K; the hot spot is ~526 K
    assert 515.0 < s["max_T"] < 535.0
    assert s["picard"]["nonlinear"] and s["picard"]["converged"] and s["picard"]["iterations"] >= 3
    assert s["gas_pressure_range"] == [1e5, 1e5] and s["temperature_range"][1] <= s["max_T"] + 1e-9
    assert s["energy_balance_error"] < 1e-6
    assert set(s["heat_flow_W"]) == {"wall", "top", "bottom"} and s["heat_flow_W"]["bottom"] == 0.0
    d = tmp_path / "serial"
    assert (d / "bed.xdmf").exists() and (d / "bed.h5").exists() and (d / "bed_profiles.png").exists()
    assert json.loads((d / "bed_summary.json").read_text())["max_T"] == s["max_T"]
    assert json.loads((d / "summary.json").read_text())["bed"]["max_T"] == s["max_T"]
    assert main(["bed", "--help"]) == 0
    assert main(["bed", str(tmp_path / "missing.toml")]) == 2
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "bed"\n[geometry]\nradus = 1.0\n')
    assert main(["bed", str(bad)]) == 2


@pytest.mark.mpi
@requires_mpirun
def test_mpi_two_ranks_equal_serial(tmp_path):
    serial = json.loads(_run(_bed(tmp_path, "s1", ["--no-xdmf", "--no-plots"]), tmp_path).stdout)["bed"]
    par = _run(["mpirun", "-n", "2", *_bed(tmp_path, "s2", ["--no-xdmf", "--no-plots"])], tmp_path)
    p = json.loads(par.stdout)["bed"]
    assert p["n_ranks"] == 2 and serial["n_ranks"] == 1 and p["n_dofs"] == serial["n_dofs"]
    for key in ("max_T", "min_T", "source_W"):
        assert p[key] == pytest.approx(serial[key], rel=1e-8), key
    for tag, q in serial["heat_flow_W"].items():
        assert p["heat_flow_W"][tag] == pytest.approx(q, rel=1e-8, abs=1e-8 * serial["source_W"]), tag


def test_dispatcher_registers_bed(capsys):
    from granetc.cli import main

    assert main(["bed", "--help"]) == 0
    assert "--mesh-size" in capsys.readouterr().out
