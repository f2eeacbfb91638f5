"""One test per dolfinx compatibility shim in continuum/_compat.py (run on 0.5.2 and 0.9)."""
from __future__ import annotations

import os

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from continuum import _compat  # noqa: E402

pytestmark = pytest.mark.dolfinx


@pytest.fixture(scope="module")
def box():
    from mpi4py import MPI

    return _compat.create_box(MPI.COMM_WORLD, [0, 0, 0], [1, 2, 3], [2, 2, 2])


def test_dolfinx_version():
    import dolfinx

    assert _compat.dolfinx_version() == tuple(int(v) for v in dolfinx.__version__.split(".")[:2])


def test_create_box_and_interval(box):
    from mpi4py import MPI

    assert box.topology.index_map(3).size_global == 6 * 8
    line = _compat.create_interval(MPI.COMM_WORLD, 7, 0.0, 2.0)
    assert line.topology.index_map(1).size_global == 7
    assert np.isclose(MPI.COMM_WORLD.allreduce(line.geometry.x[:, 0].max(), op=MPI.MAX), 2.0)


def test_functionspace_and_degree(box):
    V = _compat.functionspace(box, "Lagrange", 2)
    assert _compat.element_degree(V) == 2
    assert V.dofmap.index_map.size_global == 5**3  # P2 nodes of a 2x2x2-cube box
    W = _compat.functionspace(box, "DG", 0)
    assert W.dofmap.index_map.size_global == 48


def test_tensor_functionspace(box):
    from dolfinx import fem

    VK = _compat.tensor_functionspace(box, "DG", 0)
    K = fem.Function(VK)
    assert VK.dofmap.index_map_bs == 9
    assert K.ufl_shape == (3, 3)


def test_interpolation_points_dg0_is_centroid(box):
    ip = _compat.interpolation_points(_compat.functionspace(box, "DG", 0))
    assert ip.shape == (1, 3) and np.allclose(ip, 0.25)


def test_dofmap_cells(box):
    V = _compat.functionspace(box, "Lagrange", 1)
    cells = _compat.dofmap_cells(V)
    assert cells.ndim == 2 and cells.shape[1] == 4
    assert cells.shape[0] == box.topology.index_map(3).size_local + box.topology.index_map(3).num_ghosts


def test_petsc_vec_shares_memory(box):
    from dolfinx import fem

    u = fem.Function(_compat.functionspace(box, "Lagrange", 1))
    vec = _compat.petsc_vec(u)
    vec.set(3.0)
    assert np.allclose(u.x.array[: u.function_space.dofmap.index_map.size_local], 3.0)


def test_interpolate_callable(box):
    from dolfinx import fem

    u = fem.Function(_compat.functionspace(box, "Lagrange", 1))
    _compat.interpolate_callable(u, lambda x: 2 * x[0] + x[2])
    xyz = u.function_space.tabulate_dof_coordinates()
    assert np.allclose(u.x.array, 2 * xyz[:, 0] + xyz[:, 2])


def test_meshtags_and_locate_boundary_facets(box):
    f = _compat.locate_boundary_facets(box, lambda x: np.isclose(x[2], 3.0))
    from mpi4py import MPI

    assert MPI.COMM_WORLD.allreduce(f.size, op=MPI.SUM) >= 8  # 2x2 squares, 2 triangles each
    tags = _compat.meshtags(box, 2, f[::-1].copy(), np.full(f.size, 7))
    assert np.all(np.diff(tags.indices) > 0) and np.all(tags.values == 7)


def test_model_to_mesh_and_gmshio():
    from mpi4py import MPI

    gmsh = _compat.gmsh_initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    if MPI.COMM_WORLD.rank == 0:
        gmsh.model.add("cube")
        v = gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(3, [v], 1)
        faces = [t for _, t in gmsh.model.getBoundary([(3, v)], oriented=False)]
        gmsh.model.addPhysicalGroup(2, faces, 4)
        gmsh.option.setNumber("Mesh.CharacteristicLengthMax", 0.5)
        gmsh.model.mesh.generate(3)
    msh, ct, ft = _compat.model_to_mesh(gmsh.model, MPI.COMM_WORLD, 0, 3)
    gmsh.finalize()
    assert hasattr(_compat.gmshio_module(), "model_to_mesh")
    assert msh.topology.dim == 3 and set(np.unique(ft.values)) <= {4} and ft.dim == 2
    assert np.all(ct.values == 1)


def test_petsc_assembly_shims(box):
    """apply_lifting + set_bc + ghost update give the right Dirichlet rows of a mass system."""
    import ufl
    from dolfinx import fem

    PETSc, fem_petsc = _compat.petsc_modules()
    V = _compat.functionspace(box, "Lagrange", 1)
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    a = fem.form(ufl.inner(ufl.grad(u), ufl.grad(v)) * ufl.dx)
    L = fem.form(fem.Constant(box, np.float64(0.0)) * v * ufl.dx)
    facets = _compat.locate_boundary_facets(box, lambda x: np.full(x.shape[1], True))
    dofs = fem.locate_dofs_topological(V, 2, facets)
    g = fem.Function(V)
    _compat.interpolate_callable(g, lambda x: 1.0 + x[0])
    bc = fem.dirichletbc(g, dofs)
    A = _compat.assemble_matrix(a, [bc])
    b = _compat.create_vector(L)
    b.set(5.0)
    _compat.assemble_vector_into(b, L)  # zeroes first: the stale 5.0 must not survive
    _compat.apply_lifting(b, a, [bc])
    _compat.ghost_update_reverse_add(b)
    _compat.set_bc(b, [bc])
    x = b.duplicate()
    ksp = PETSc.KSP().create(box.comm)
    ksp.setOperators(A)
    ksp.setType("preonly")
    ksp.getPC().setType("lu")
    ksp.solve(b, x)
    _compat.ghost_update_forward(x)
    T = fem.Function(V)
    _compat.petsc_vec(T).array[:] = x.array
    T.x.scatter_forward()
    xyz = V.tabulate_dof_coordinates()
    assert np.allclose(T.x.array, 1.0 + xyz[:, 0], atol=1e-10)  # harmonic linear function


def test_xdmf_writers(box, tmp_path):
    from dolfinx import fem
    from dolfinx.io import XDMFFile
    from mpi4py import MPI

    path = str(tmp_path / "t.xdmf") if MPI.COMM_WORLD.size == 1 else os.devnull
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("serial file check")
    u = fem.Function(_compat.functionspace(box, "Lagrange", 1), name="T")
    K = fem.Function(_compat.tensor_functionspace(box, "DG", 0), name="K")
    f = _compat.locate_boundary_facets(box, lambda x: np.isclose(x[0], 0.0))
    tags = _compat.meshtags(box, 2, f, np.ones(f.size))
    with XDMFFile(box.comm, path, "w") as xf:
        xf.write_mesh(box)
        _compat.write_function_xdmf(xf, u, 0.0)
        _compat.write_function_xdmf(xf, K, 0.0)
        _compat.write_meshtags_xdmf(xf, tags, box)
    text = open(path).read()
    assert 'Name="T"' in text and 'Name="K"' in text


def test_create_mesh_from_cells():
    from mpi4py import MPI

    x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], dtype=np.float64)
    cells = np.array([[0, 1, 2, 3], [1, 2, 3, 4]], dtype=np.int64)
    if MPI.COMM_WORLD.rank != 0:
        x, cells = x[:0], cells[:0]
    msh = _compat.create_mesh_from_cells(MPI.COMM_WORLD, cells, x, "tetrahedron")
    assert msh.topology.index_map(3).size_global == 2


def test_gmsh_initialize_twice():
    gmsh = _compat.gmsh_initialize()
    gmsh = _compat.gmsh_initialize()  # must not raise on a live session
    gmsh.finalize()


def test_exterior_facets_and_midpoints(box):
    from mpi4py import MPI

    f = _compat.exterior_facets(box)
    mid = _compat.entity_midpoints(box, 2, f)
    # every exterior facet midpoint lies on one of the six faces of [0,1]x[0,2]x[0,3]
    on = np.isclose(mid, 0.0) | np.isclose(mid, [1.0, 2.0, 3.0])
    assert mid.shape == (f.size, 3) and np.all(on.any(axis=1))
    n_owned = f[f < box.topology.index_map(2).size_local].size
    assert MPI.COMM_WORLD.allreduce(n_owned, op=MPI.SUM) == 2 * 2 * (2 * 2 + 2 * 2 + 2 * 2)
