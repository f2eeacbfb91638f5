"""Every dolfinx API difference the continuum package meets, in one place.

Supported: dolfinx 0.5.2 (Debian 12) and 0.9 (Debian 13); the newer names
(``dolfinx.io.gmsh``, ``MeshData``, ``Function.x.petsc_vec``) are handled where
cheap. Each shim has its own test in ``tests/continuum/test_compat.py``.
Nothing here imports dolfinx at module import time.
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np

__all__ = [
    "dolfinx_version", "functionspace", "tensor_functionspace", "model_to_mesh", "gmshio_module",
    "petsc_vec", "interpolation_points", "dofmap_cells", "write_function_xdmf", "write_meshtags_xdmf",
    "create_box", "create_interval", "meshtags", "petsc_modules", "interpolate_callable",
    "interpolate_function",
]


def dolfinx_version() -> tuple[int, int]:
    """(major, minor) of the installed dolfinx."""
    import dolfinx

    parts = dolfinx.__version__.split(".")
    return int(parts[0]), int(parts[1])


def functionspace(mesh: Any, family: str, degree: int) -> Any:
    """Scalar Lagrange/DG space: ``fem.functionspace`` (>=0.7) or ``fem.FunctionSpace`` (0.5/0.6)."""
    from dolfinx import fem

    if hasattr(fem, "functionspace"):
        return fem.functionspace(mesh, (family, degree))
    return fem.FunctionSpace(mesh, (family, degree))


def tensor_functionspace(mesh: Any, family: str, degree: int) -> Any:
    """A (gdim, gdim) tensor space: ``functionspace(mesh, (f, p, (d, d)))`` or ``TensorFunctionSpace``."""
    from dolfinx import fem

    gdim = mesh.geometry.dim
    if hasattr(fem, "functionspace"):
        return fem.functionspace(mesh, (family, degree, (gdim, gdim)))
    return fem.TensorFunctionSpace(mesh, (family, degree))


def gmshio_module() -> Any:
    """``dolfinx.io.gmshio`` (0.5-0.9) or ``dolfinx.io.gmsh`` (0.10+)."""
    import dolfinx.io

    try:
        from dolfinx.io import gmshio  # type: ignore[attr-defined]

        return gmshio
    except ImportError:  # pragma: no cover - dolfinx >= 0.10
        from dolfinx.io import gmsh as gmshio  # type: ignore[no-redef]

        return gmshio


def model_to_mesh(model: Any, comm: Any, rank: int, gdim: int) -> tuple[Any, Any, Any]:
    """(mesh, cell_tags, facet_tags) from a gmsh model; 0.5-0.9 return a tuple, 0.10+ a ``MeshData``."""
    out = gmshio_module().model_to_mesh(model, comm, rank, gdim=gdim)
    if hasattr(out, "mesh"):  # pragma: no cover - dolfinx >= 0.10
        return out.mesh, out.cell_tags, out.facet_tags
    return out[0], out[1], out[2]


def petsc_modules() -> tuple[Any, Any]:
    """(petsc4py.PETSc, dolfinx.fem.petsc); the submodule must be imported explicitly in every version."""
    from petsc4py import PETSc

    import dolfinx.fem.petsc as fem_petsc

    return PETSc, fem_petsc


def petsc_vec(u: Any) -> Any:
    """The PETSc Vec of a Function: ``u.x.petsc_vec`` (>=0.8) or ``u.vector`` (0.5-0.7)."""
    x = u.x
    if hasattr(type(x), "petsc_vec") or hasattr(x, "petsc_vec"):
        return x.petsc_vec
    return u.vector


def interpolation_points(V: Any) -> np.ndarray:
    """Reference interpolation points of V's element (a property in 0.5, a method later)."""
    ip = V.element.interpolation_points
    return np.asarray(ip() if callable(ip) else ip)


def dofmap_cells(V: Any) -> np.ndarray:
    """Cell -> dofs as a 2-D int array (0.5: AdjacencyList, 0.8+: ndarray)."""
    dl = V.dofmap.list
    if isinstance(dl, np.ndarray):
        return dl
    arr = np.asarray(dl.array)
    return arr.reshape(-1, len(dl.links(0)) if arr.size else 1)


def interpolate_callable(u: Any, f: Callable[[np.ndarray], np.ndarray]) -> None:
    """``u.interpolate(f)`` with f on (3, N) points -> (value_size, N) values (same in all versions)."""
    u.interpolate(f)
    u.x.scatter_forward()


def interpolate_function(dst: Any, src: Any) -> None:
    """``dst.interpolate(src)`` for two Functions on the same mesh (same call in 0.5 and 0.9), then scatter."""
    dst.interpolate(src)
    dst.x.scatter_forward()


def write_function_xdmf(xdmf: Any, u: Any, t: float = 0.0) -> None:
    """``XDMFFile.write_function``; the (0.5 and 0.9) argument order is (u, t)."""
    xdmf.write_function(u, t)


def write_meshtags_xdmf(xdmf: Any, tags: Any, mesh: Any) -> None:
    """``write_meshtags(tags)`` (0.5) or ``write_meshtags(tags, mesh.geometry)`` (0.7+)."""
    try:
        xdmf.write_meshtags(tags, mesh.geometry)
    except TypeError:
        xdmf.write_meshtags(tags)


def create_box(comm: Any, lower: Any, upper: Any, n: Any) -> Any:
    """Structured tetrahedral box; 0.5 and 0.9 share the keyword form."""
    from dolfinx import mesh

    return mesh.create_box(comm, [np.asarray(lower, float), np.asarray(upper, float)], list(n),
                           cell_type=mesh.CellType.tetrahedron)


def create_interval(comm: Any, n: int, a: float, b: float) -> Any:
    """Uniform 1-D mesh of [a, b] with n cells."""
    from dolfinx import mesh

    return mesh.create_interval(comm, n, [a, b])


def meshtags(msh: Any, dim: int, indices: np.ndarray, values: np.ndarray) -> Any:
    """Sorted, int32 ``dolfinx.mesh.meshtags`` (same call in 0.5 and 0.9)."""
    from dolfinx import mesh

    order = np.argsort(indices)
    return mesh.meshtags(msh, dim, np.asarray(indices, np.int32)[order], np.asarray(values, np.int32)[order])


def ghost_update_reverse_add(vec: Any) -> None:
    """Accumulate ghost contributions to owners (same in petsc4py 3.17 and 3.22)."""
    from petsc4py import PETSc

    vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)


def ghost_update_forward(vec: Any) -> None:
    """Copy owner values into ghosts."""
    from petsc4py import PETSc

    vec.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)


def set_bc(b: Any, bcs: list[Any], x0: Any = None, scale: float = 1.0) -> None:
    """``fem.petsc.set_bc(b, bcs, x0, scale)`` (0.5-0.9 signature)."""
    _, fem_petsc = petsc_modules()
    if x0 is None:
        fem_petsc.set_bc(b, bcs)
    else:
        fem_petsc.set_bc(b, bcs, x0, scale)


def apply_lifting(b: Any, a: Any, bcs: list[Any], x0: Any = None, scale: float = 1.0) -> None:
    """``fem.petsc.apply_lifting(b, [a], [bcs], x0=[x0], scale)`` (0.5-0.9 signature)."""
    _, fem_petsc = petsc_modules()
    if x0 is None:
        fem_petsc.apply_lifting(b, [a], bcs=[bcs])
    else:
        fem_petsc.apply_lifting(b, [a], bcs=[bcs], x0=[x0], scale=scale)


def locate_boundary_facets(msh: Any, marker: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Exterior facets where ``marker(x)`` holds at all vertices (needs facet->cell connectivity)."""
    from dolfinx import mesh

    tdim = msh.topology.dim
    msh.topology.create_connectivity(tdim - 1, tdim)
    return mesh.locate_entities_boundary(msh, tdim - 1, marker)


def create_mesh_from_cells(comm: Any, cells: np.ndarray, x: np.ndarray, cell_name: str) -> Any:
    """Mesh from a linear cell array (0.5: ufl element domain, 0.8+: basix.ufl element)."""
    from dolfinx import mesh

    gdim = x.shape[1]
    try:
        import basix.ufl
        import ufl

        if hasattr(basix.ufl, "element") and dolfinx_version() >= (0, 8):
            domain = ufl.Mesh(basix.ufl.element("Lagrange", cell_name, 1, shape=(gdim,)))
            return mesh.create_mesh(comm, cells, x, domain)
    except ImportError:  # pragma: no cover
        pass
    import ufl

    domain = ufl.Mesh(ufl.VectorElement("Lagrange", ufl.Cell(cell_name, geometric_dimension=gdim), 1))
    return mesh.create_mesh(comm, cells, x, domain)


def element_degree(V: Any) -> int:
    """Polynomial degree of V's element (ufl: method; basix.ufl: property)."""
    d = V.ufl_element().degree
    return int(d() if callable(d) else d)


def gmsh_initialize() -> Any:
    """``gmsh.initialize`` without gmsh's SIGINT handler where supported (gmsh 4.8 lacks the
    ``interruptible`` flag and ``isInitialized``); finalizes a leftover session first."""
    import inspect

    import gmsh

    if hasattr(gmsh, "isInitialized") and gmsh.isInitialized():
        gmsh.finalize()
    if "interruptible" in inspect.signature(gmsh.initialize).parameters:
        gmsh.initialize(interruptible=False)
    else:
        gmsh.initialize()
    return gmsh


def exterior_facets(msh: Any) -> np.ndarray:
    """Local indices of exterior facets (``exterior_facet_indices(topology)``, 0.5 and 0.9)."""
    from dolfinx import mesh

    tdim = msh.topology.dim
    msh.topology.create_connectivity(tdim - 1, tdim)
    return np.asarray(mesh.exterior_facet_indices(msh.topology), dtype=np.int32)


def entity_midpoints(msh: Any, dim: int, entities: np.ndarray) -> np.ndarray:
    """(N, 3) midpoints of mesh entities (m)."""
    from dolfinx import mesh

    return np.asarray(mesh.compute_midpoints(msh, dim, np.asarray(entities, dtype=np.int32))).reshape(-1, 3)


def assemble_matrix(a_form: Any, bcs: list[Any]) -> Any:
    """Assembled PETSc matrix with Dirichlet rows/columns (``fem.petsc.assemble_matrix``, 0.5-0.10)."""
    _, fem_petsc = petsc_modules()
    A = fem_petsc.assemble_matrix(a_form, bcs=bcs)
    A.assemble()
    return A


def create_vector(L_form: Any) -> Any:
    """PETSc vector for a linear form: ``create_vector(L)`` (0.5-0.9) or ``create_vector(V)`` (0.10+)."""
    _, fem_petsc = petsc_modules()
    try:
        return fem_petsc.create_vector(L_form)
    except (TypeError, AttributeError):  # pragma: no cover - dolfinx >= 0.10 takes the function space(s)
        return fem_petsc.create_vector(L_form.function_spaces[0])


def assemble_vector_into(b: Any, L_form: Any) -> None:
    """Zero ``b`` and assemble ``L_form`` into it."""
    _, fem_petsc = petsc_modules()
    with b.localForm() as loc:
        loc.set(0.0)
    fem_petsc.assemble_vector(b, L_form)
