"""granetc.upscale: RVE sweeps, ETC tables, constitutive laws. Uses dem (lazily); never imports dolfinx.

- :mod:`upscale.spec`: :class:`SweepSpec` (the grid, replicates, seeds).
- :mod:`upscale.sweep`: :func:`run_sweep` (concurrent.futures: local processes or mpi4py.futures).
- :mod:`upscale.table`: the HDF5 ETC table (:func:`load_table`, :func:`format_table`).
- :mod:`upscale.cache`: :func:`cached_law` (a sweep's law, computed once per spec fingerprint).
- :mod:`upscale.laws`: K(sigma, phi) laws (interp, power, series) and :func:`load_law`; the interp
  law of a sweep with gas-pressure/temperature axes is K(sigma, phi, T, p_gas).

Importing ``upscale`` imports neither dem, numba nor dolfinx.
"""
from .laws import ConductivityLaw, ConstantLaw, InterpLaw, PowerLaw, SeriesLaw, fit_law, load_law
from .spec import PackingProtocol, SweepSpec
from .cache import cached_law


def run_sweep(*args, **kwargs):  # noqa: D401 - thin lazy wrapper
    """See :func:`upscale.sweep.run_sweep`."""
    from .sweep import run_sweep as _run

    return _run(*args, **kwargs)


def load_table(path):
    """See :func:`upscale.table.load_table`."""
    from .table import load_table as _load

    return _load(path)


__all__ = ["ConductivityLaw", "ConstantLaw", "InterpLaw", "PowerLaw", "SeriesLaw", "fit_law", "load_law",
           "PackingProtocol", "SweepSpec", "run_sweep", "load_table", "cached_law"]
