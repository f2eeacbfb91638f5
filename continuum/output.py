"""Outputs: XDMF (mesh + T + K) for ParaView, PNG profiles and the JSON summary (rank 0, atomic)."""
from __future__ import annotations

import json
import os
import secrets
from typing import Any, Callable

import numpy as np

from . import _compat

__all__ = ["write_outputs", "write_summary", "write_xdmf", "profiles", "plot_profiles", "TransientWriter",
           "atomic_write", "atomic_write_text"]


def atomic_write(path: str, write: Callable[[str], None]) -> str:
    """Call ``write(tmp)`` on a new file beside ``path``, then ``os.replace`` it onto ``path``.

    The one atomic writer of continuum: a crash leaves the old file or the new one, never a
    partial one. The temporary file is created with mode 0666 minus the umask, as ``open``
    would (so the result is 0644 with umask 022, not ``tempfile.mkstemp``'s 0600), and keeps
    the suffix of ``path`` (matplotlib picks the format from it).
    """
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    base, suffix = os.path.basename(path), os.path.splitext(path)[1]
    for _ in range(100):
        tmp = os.path.join(d, f".{base}.{secrets.token_hex(4)}.tmp{suffix}")
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            break
        except FileExistsError:
            continue
    else:
        raise FileExistsError(f"cannot create a temporary file beside {path}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def atomic_write_text(path: str, text: str) -> str:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write`)."""
    def write(tmp: str) -> None:
        with open(tmp, "w") as f:
            f.write(text)

    return atomic_write(path, write)


def _outpath(config: Any, suffix: str) -> str:
    return os.path.join(config.output.directory, f"{config.output.prefix}{suffix}")


def _p1_for_output(T: Any) -> Any:
    """XDMF stores Lagrange data of the mesh's coordinate degree: interpolate higher degrees to P1."""
    from dolfinx import fem

    if _compat.element_degree(T.function_space) == 1:
        return T
    V1 = _compat.functionspace(T.function_space.mesh, "Lagrange", 1)
    T1 = fem.Function(V1, name=T.name)
    T1.interpolate(T)
    return T1


def _dg0_for_output(K: Any) -> Any:
    from dolfinx import fem

    if _compat.element_degree(K.function_space) == 0:
        K.name = "K"
        return K
    V0 = _compat.tensor_functionspace(K.function_space.mesh, "DG", 0)
    K0 = fem.Function(V0, name="K")
    K0.interpolate(K)
    return K0


class TransientWriter:
    """XDMF time series: mesh and K once, then T at each requested time."""

    def __init__(self, config: Any, mesh_data: Any, K: Any) -> None:
        from dolfinx.io import XDMFFile

        os.makedirs(config.output.directory, exist_ok=True) if mesh_data.mesh.comm.rank == 0 else None
        mesh_data.mesh.comm.barrier()
        self.path = _outpath(config, ".xdmf")
        self._f = XDMFFile(mesh_data.mesh.comm, self.path, "w")
        self._f.write_mesh(mesh_data.mesh)
        _compat.write_function_xdmf(self._f, _dg0_for_output(K), 0.0)

    def write(self, T: Any, t: float) -> None:
        T.name = "T"
        _compat.write_function_xdmf(self._f, _p1_for_output(T), float(t))

    def close(self) -> None:
        self._f.close()


def write_xdmf(result: Any) -> str:
    """mesh + T + K into ``<prefix>.xdmf`` (collective)."""
    w = TransientWriter(result.config, result.mesh_data, result.conductivity)
    w.write(result.temperature, 0.0)
    w.close()
    return w.path


def profiles(result: Any, bins: int = 40) -> dict[str, np.ndarray] | None:
    """Axial (z) and radial (r from the tube axis) temperature profiles on rank 0 (None elsewhere).

    Each profile is the mean, min and max of T over the dofs in ``bins`` slabs (z) or annuli (r).
    A 1-D mesh gives the profile along x only (as "axial").
    """
    T = result.temperature
    V = T.function_space
    comm = V.mesh.comm
    n = V.dofmap.index_map.size_local
    xyz = V.tabulate_dof_coordinates()[:n]
    vals = T.x.array[:n]
    parts = comm.gather((xyz, vals), root=0)
    if comm.rank != 0:
        return None
    xyz = np.concatenate([p[0] for p in parts])
    vals = np.concatenate([p[1] for p in parts])
    info = result.mesh_data.info
    out: dict[str, np.ndarray] = {}
    coords = {"axial": xyz[:, 0] if V.mesh.topology.dim == 1 else xyz[:, 2]}
    if V.mesh.topology.dim > 1:
        coords["radial"] = info.radial(xyz.T)
    for key, c in coords.items():
        edges = np.linspace(c.min(), c.max() + 1e-12 * max(1.0, abs(c.max())), bins + 1)
        idx = np.clip(np.digitize(c, edges) - 1, 0, bins - 1)
        cnt = np.bincount(idx, minlength=bins)
        keep = cnt > 0
        mean = np.bincount(idx, vals, minlength=bins)[keep] / cnt[keep]
        lo = np.full(bins, np.inf)
        hi = np.full(bins, -np.inf)
        np.minimum.at(lo, idx, vals)
        np.maximum.at(hi, idx, vals)
        centre = 0.5 * (edges[:-1] + edges[1:])
        out[key] = np.vstack([centre[keep], mean, lo[keep], hi[keep]])
    return out


def plot_profiles(prof: dict[str, np.ndarray], path: str, title: str = "") -> str:
    """PNG with the axial and radial profiles (mean line, min-max band)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(prof)
    fig, axes = plt.subplots(1, len(keys), figsize=(5.0 * len(keys), 3.8), squeeze=False)
    labels = {"axial": "z (m)", "radial": "r (m)"}
    for ax, key in zip(axes[0], keys):
        c, mean, lo, hi = prof[key]
        ax.fill_between(c, lo, hi, alpha=0.25, label="min-max")
        ax.plot(c, mean, "-", lw=1.8, label="mean")
        ax.set_xlabel(labels[key] if len(keys) > 1 else "x (m)")
        ax.set_ylabel("T (K)")
        ax.set_title(f"{key} profile")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    try:
        return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110))
    finally:
        plt.close(fig)


def write_outputs(result: Any, xdmf: bool | None = None) -> dict[str, str]:
    """XDMF and PNG per ``config.output`` (the JSON summary is written by ``write_summary``)."""
    cfg = result.config
    comm = result.mesh_data.mesh.comm
    files: dict[str, str] = {}
    if comm.rank == 0:
        os.makedirs(cfg.output.directory, exist_ok=True)
    comm.barrier()
    if (cfg.output.xdmf if xdmf is None else xdmf):
        files["xdmf"] = write_xdmf(result)
    if cfg.output.plots:
        prof = profiles(result)
        path = _outpath(cfg, "_profiles.png")
        if comm.rank == 0 and prof is not None:
            plot_profiles(prof, path, title=cfg.name)
        files["profiles_png"] = path
    if cfg.output.summary:
        files["summary"] = _outpath(cfg, "_summary.json")
    return files


def _jsonable(obj: Any) -> Any:
    """Plain JSON data from dicts, sequences and numpy values (the one plainifier of continuum)."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


def summary_json(result: Any) -> str:
    data = dict(result.summary)
    data["files"] = dict(result.files)
    return json.dumps(_jsonable(data), indent=2, sort_keys=True)


def write_summary(result: Any) -> str:
    """``<prefix>_summary.json`` on rank 0 (atomic)."""
    path = _outpath(result.config, "_summary.json")
    if result.mesh_data.mesh.comm.rank == 0:
        atomic_write_text(path, summary_json(result) + "\n")
    result.files["summary"] = path
    return path
