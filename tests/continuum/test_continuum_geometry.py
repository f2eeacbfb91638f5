"""Geometry inputs: gmsh box builder, user .geo/.msh files with physical names, meshio formats."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from _continuum_helpers import NO_OUTPUT, dirichlet  # noqa: E402

from continuum import BedConfig, Geometry, Material, solve_steady, solve_transient, TimeSettings  # noqa: E402
from continuum.geometry import build_mesh  # noqa: E402

pytestmark = pytest.mark.dolfinx
LINEAR = "280 + 20*x - 10*y + 5*z"


def _linear_error(res):
    xyz = res.temperature.function_space.tabulate_dof_coordinates()
    return np.max(np.abs(res.temperature.x.array - (280 + 20 * xyz[:, 0] - 10 * xyz[:, 1] + 5 * xyz[:, 2])))


GEO = """
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 0.5, 0.5};
Physical Volume("bed") = {1};
Physical Surface("cold") = {1};
Physical Surface("hot") = {2};
Physical Surface("sides") = {3, 4, 5, 6};
Mesh.CharacteristicLengthMax = 0.25;
"""


def test_user_geo_file_physical_names(tmp_path):
    geo = tmp_path / "slab.geo"
    geo.write_text(GEO)
    g = Geometry(kind="file", path=str(geo))
    md = build_mesh(g)
    assert set(md.tags) == {"cold", "hot", "sides"}
    # x = 0 (cold) and x = 1 (hot) faces of the OCC box; 1-D conduction through the slab
    cfg = BedConfig(geometry=g, material=Material(law={"form": "constant", "k": 2.0}),
                    bcs=(dirichlet("cold", 300.0), dirichlet("hot", 350.0)), output=NO_OUTPUT)
    res = solve_steady(cfg, write=False)
    assert res.summary["heat_flow_W"]["cold"] == pytest.approx(2.0 * 50.0 * 0.25, rel=1e-8)
    assert res.summary["heat_flow_W"]["sides"] == 0.0
    # the same mesh saved as .msh reads back with the same names
    import gmsh

    from continuum import _compat

    _compat.gmsh_initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(str(geo))
    gmsh.model.mesh.generate(3)
    gmsh.write(str(tmp_path / "slab.msh"))
    gmsh.finalize()
    md2 = build_mesh(Geometry(kind="file", path=str(tmp_path / "slab.msh")))
    assert set(md2.tags) == {"cold", "hot", "sides"}


def test_meshio_file_gets_boundary_tag(tmp_path):
    import meshio

    from continuum import _compat

    # a 2x2x2 structured tet box written to VTU: no physical groups -> "boundary"
    from mpi4py import MPI

    box = _compat.create_box(MPI.COMM_SELF, [0, 0, 0], [1, 1, 1], [2, 2, 2])
    cells = _compat.dofmap_cells(_compat.functionspace(box, "Lagrange", 1))
    pts = _compat.functionspace(box, "Lagrange", 1).tabulate_dof_coordinates()
    path = tmp_path / "box.vtu"
    meshio.write(str(path), meshio.Mesh(pts, [("tetra", cells)]))
    cfg = BedConfig(geometry=Geometry(kind="file", path=str(path)), bcs=(dirichlet("boundary", LINEAR),),
                    material=Material(law={"form": "constant", "k": 1.0}), output=NO_OUTPUT)
    res = solve_steady(cfg, write=False)
    assert res.summary["n_cells"] == 48
    assert _linear_error(res) < 1e-9


def test_gmsh_box_and_dg1_conductivity():
    K = [[2.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 0.5]]
    cfg = BedConfig(geometry=Geometry(kind="box", mesher="gmsh", lower=(0, 0, 0), upper=(1, 1, 1), mesh_size=0.4),
                    material=Material(law={"form": "constant", "tensor": K}, conductivity_space="DG1"),
                    bcs=tuple(dirichlet(t, LINEAR) for t in ("xmin", "xmax", "ymin", "ymax", "bottom", "top")),
                    output=NO_OUTPUT)
    res = solve_steady(cfg, write=False)
    assert _linear_error(res) < 1e-9
    assert np.allclose(res.conductivity.x.array.reshape(-1, 3, 3), K)


def test_transient_outputs_written(tmp_path):
    from continuum import Output

    cfg = BedConfig(geometry=Geometry(kind="box", lower=(0, 0, 0), upper=(0.1, 0.1, 0.1), cells=(3, 3, 3)),
                    bcs=(dirichlet("bottom", 350.0),),
                    time=TimeSettings(dt=50.0, t_end=200.0, initial_temperature=300.0, output_every=2),
                    output=Output(directory=str(tmp_path / "out")))
    res = solve_transient(cfg)
    assert (tmp_path / "out" / "bed.xdmf").exists() and (tmp_path / "out" / "bed_profiles.png").exists()
    assert "Time" in (tmp_path / "out" / "bed.xdmf").read_text()
    assert res.history["t"][-1] == pytest.approx(200.0) and res.history["max_T"][-1] <= 350.0 + 1e-9
    assert np.all(np.diff(res.history["mean_T"]) > 0)  # heating from below
    assert res.summary["energy_balance_error"] < 1e-6
    assert (tmp_path / "out" / "bed_summary.json").exists()
