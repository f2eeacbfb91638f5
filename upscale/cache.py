"""A law computed once per sweep spec: ``cached_law(spec, form, cache_dir)``.

Layout of the cache directory::

    <cache_dir>/sweeps/<spec.cache_key()>/        a sweep store (upscale.store), resumed by run_sweep
        sweep.json, rves/..., table.h5
        law-<form>.json                          the fitted law (law.save; upscale.laws.load_law)
        law-<form>.cost.json                     seconds of the call that made it (sweep + fit)

The key is :meth:`upscale.spec.SweepSpec.cache_key`: the fingerprint (everything in the spec that changes
the results, not the name) and, for DEM sweeps, a hash of the resolved compression and thermal settings, so
a changed spec or a changed default gets another directory and an unchanged one computes nothing: run_sweep finds
every RVE on disk and the law file is read back. A law file is only written from a complete sweep (no
failed RVE), so a law in the cache is always the fit of the whole sweep.
"""
from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import Any, Mapping

from ._mapping import stable_hash
from .spec import SweepSpec

__all__ = ["cached_law", "sweep_cache_dir"]


def sweep_cache_dir(spec: SweepSpec | Mapping[str, Any], cache_dir: str | os.PathLike) -> Path:
    """The store directory of ``spec`` in ``cache_dir``: ``cache_dir/sweeps/<spec.cache_key()>``."""
    if not isinstance(spec, SweepSpec):
        spec = SweepSpec.from_mapping(spec)
    return Path(cache_dir).expanduser().resolve() / "sweeps" / spec.cache_key()


def cached_law(spec: SweepSpec | Mapping[str, Any], form: str, cache_dir: str | os.PathLike, *,
               progress: Any = None, workers: int | None = None, **fit_options: Any) -> tuple[Any, dict[str, Any]]:
    """The law of ``form`` fitted to the sweep ``spec``, computed at most once per (spec, form).

    Args:
        spec: the sweep (a :class:`SweepSpec` or its ``[sweep]`` mapping).
        form: a fit form of :data:`upscale.laws.FIT_FORMS` (``interp``, ``power``, ``series``).
        cache_dir: the cache root (created); the sweep lives in ``cache_dir/sweeps/<fingerprint>/``.
        progress: truthy: draw run_sweep's progress bar on stderr; None/False: quiet.
        workers: worker processes of the sweep; ``1`` runs it in this process (no pool),
            None: one per core.
        **fit_options: passed to the form's ``fit`` (e.g. ``porosity_tolerance``).

    Returns:
        ``(law, info)`` with info ``{"cached": bool (True: nothing was computed or fitted),
        "time_s": s (this call), "key": fingerprint, "dir": str, "n_computed": RVEs run by this call,
        "law_file": str, "compute_time_s": s of the call that made the law (sweep + fit; from
        ``law-<form>.cost.json`` when cached), "rve_seconds": the RVEs' own compress + thermal seconds summed
        over the store (serial-equivalent, whatever the workers and resumptions)}``.

    Raises:
        ValueError: an unknown form, an invalid spec, or RVEs of the sweep that failed (their first error).
    """
    from .laws import FIT_FORMS, fit_law, load_law
    from .store import SweepStore, atomic_write_json, now_utc
    from .sweep import run_sweep

    t0 = time.perf_counter()
    if form not in FIT_FORMS:
        raise ValueError(f"unknown law form {form!r}; fit forms: {', '.join(FIT_FORMS)}")
    if not isinstance(spec, SweepSpec):
        spec = SweepSpec.from_mapping(spec)
    key = spec.cache_key()
    root = sweep_cache_dir(spec, cache_dir)
    root.parent.mkdir(parents=True, exist_ok=True)
    # fit options change the law, not the sweep: they name the law file (none: law-<form>.json)
    law_file = root / (f"law-{form}.json" if not fit_options else f"law-{form}-{stable_hash(fit_options)[:12]}.json")
    executor = "serial" if workers == 1 else "local"
    report = run_sweep(spec, root, workers=workers, executor=executor, progress=bool(progress), build_table=False)
    n_computed = report.n_done - report.n_skipped
    if report.n_failed:
        f = report.failures[0]
        raise ValueError(f"sweep {spec.name!r} ({key}): {report.n_failed} RVE(s) failed, first {f['ladder']} "
                         f"rung {f['rung']}: {f['error']}; fix the [sweep] table (the finished RVEs stay cached)")
    table = root / "table.h5"
    fresh = bool(n_computed) or not table.is_file()
    if fresh:
        from .table import build_table, save_table

        save_table(build_table(SweepStore(root)), table)
    fitted = fresh or not law_file.is_file()
    cost_file = law_file.with_suffix(".cost.json")
    if fitted:
        law = fit_law(table, form, **fit_options)
        law.save(law_file)
        cost = time.perf_counter() - t0
        atomic_write_json(cost_file, {"compute_time_s": cost, "n_computed": int(n_computed), "created": now_utc()})
    else:
        law = load_law(law_file)
        cost = float(json.loads(cost_file.read_text())["compute_time_s"]) if cost_file.is_file() else math.nan
    rve_s = sum(float((r.get("timings") or {}).get("compress", 0.0)) + float((r.get("timings") or {}).get("thermal", 0.0))
                for r in SweepStore(root).records())
    return law, {"cached": not fitted, "time_s": time.perf_counter() - t0, "key": key,
                 "dir": str(root), "n_computed": int(n_computed), "law_file": str(law_file),
                 "compute_time_s": cost, "rve_seconds": rve_s}
