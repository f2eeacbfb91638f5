"""Run a sweep: dispatch jobs (a packing's stress ladder and its (p, T) states) to a ``concurrent.futures``
executor, store every RVE at once.

Executors (``executor=``):

- ``"local"`` (default): ``ProcessPoolExecutor(workers)`` with the ``spawn`` start
  method (safe with Numba's thread pools); each worker gets
  ``threads_per_worker`` Numba threads.
- ``"mpi"``: ``mpi4py.futures.MPIPoolExecutor``. Launch with
  ``mpiexec -n N python -m mpi4py.futures -m granetc sweep ... --executor mpi``
  (rank 0 runs granetc, the other N-1 ranks are the workers).
- ``"serial"``: in this process, no pool (debugging, profiling, tiny sweeps).

The unit of work is :func:`run_task`, a module-level function of a plain dict
(:meth:`upscale.spec.SweepSpec.task` of a :class:`upscale.spec.Job`; picklable for both pools). Workers write their records into the output
directory themselves (atomically), so a finished RVE is on disk the moment it is
done, whatever happens to the parent afterwards.
"""
from __future__ import annotations

import concurrent.futures as cf
import logging
import multiprocessing
import os
import platform
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

from .progress import ProgressBar
from .spec import LATTICE_KINDS, Job, SweepSpec
from .store import STORE_VERSION, SweepStore, now_utc

__all__ = ["run_sweep", "run_task", "SweepReport", "POINT_FUNCTIONS", "EXECUTORS", "versions"]

logger = logging.getLogger(__name__)

EXECUTORS = ("local", "mpi", "serial")


def _dem_point(task, on_record, skip):
    from .point import dem_ladder

    return dem_ladder(task, on_record, skip)


def _synthetic_point(task, on_record, skip):
    from .synthetic import synthetic_ladder

    return synthetic_ladder(task, on_record, skip)


#: point-function registry: name -> fn(task, on_record, skip). ``task`` is a job (:meth:`SweepSpec.task`),
#: ``skip`` maps each of its ladder keys (``task["states"]``) to the rungs already recorded, and every record
#: passed to ``on_record`` names its ladder (``"ladder"``) and ``"rung"``. Module-level so workers resolve it
#: by name.
POINT_FUNCTIONS: dict[str, Callable[..., None]] = {"dem": _dem_point, "synthetic": _synthetic_point}


def versions() -> dict[str, str]:
    """Versions of Python and the packages that shape the results."""
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in ("granetc", "numpy", "scipy", "numba", "h5py", "mpi4py"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            try:  # Debian packages without dist metadata
                out[name] = str(getattr(__import__(name), "__version__", "?"))
            except ImportError:
                out[name] = "not installed"
    return out


def _state_task(task: Mapping[str, Any], state: Mapping[str, Any]) -> dict[str, Any]:
    """The job ``task`` seen as the one ladder ``state`` (its key, index, gas pressure and temperature)."""
    out = {k: v for k, v in task.items() if k != "states"}
    out.update(state)
    return out


def run_task(task: dict[str, Any]) -> dict[str, Any]:
    """Run one job (a packing's stress ladder and its (p, T) ladders) in a worker; write its records.

    Each RVE record (or, on an error, one failure per unfinished ladder) goes into
    ``task["out_dir"]`` (see :class:`upscale.store.SweepStore`). Rungs already recorded are
    not recomputed (a rung some state still needs is compressed, and only those states solved).
    Returns a small summary dict: ``{"key", "ok", "written", "error", "elapsed"}``
    (``written``: ``[ladder key, rung]`` pairs). An exception inside the point function is
    caught and recorded with its traceback; ``KeyboardInterrupt``/``SystemExit`` are not
    (an interrupted RVE is simply not done).
    """
    t0 = time.perf_counter()
    store = SweepStore(task["out_dir"])
    n = len(task["stress"])
    states = {st["key"]: st for st in task["states"]}
    skip = {key: set(store.done_rungs(key, n)) for key in states}
    written: list[tuple[str, int]] = []

    def on_record(rec: dict[str, Any]) -> None:
        st = states[rec["ladder"]]
        full = {"ladder": st["key"], "index": list(st["index"]), "replicate": task["replicate"],
                "seed": task["seed"]}
        full.update(rec)
        full["date"] = now_utc()
        store.write_record(full)
        written.append((st["key"], int(rec["rung"])))

    try:
        POINT_FUNCTIONS[task["point"]](task, on_record, skip)
    except Exception as exc:
        err = f"{type(exc).__name__}: {exc}"
        tb = traceback.format_exc()
        done = {(k, r) for k, rs in skip.items() for r in rs} | set(written)
        for key, st in states.items():
            rung = next((k for k in range(n) if (key, k) not in done), None)
            if rung is None:
                store.clear_failure(key)
                continue
            failure = {"ladder": key, "index": list(st["index"]), "replicate": task["replicate"],
                       "seed": task["seed"], "rung": rung, "target_stress": task["stress"][rung], "error": err,
                       "traceback": tb, "date": now_utc(), "host": platform.node(),
                       "task": {k: v for k, v in _state_task(task, st).items() if k != "out_dir"}}
            store.write_failure(failure)
        return {"key": task["key"], "ok": False, "written": written, "error": err,
                "elapsed": time.perf_counter() - t0}
    for key in states:
        store.clear_failure(key)
    return {"key": task["key"], "ok": True, "written": written, "error": None, "elapsed": time.perf_counter() - t0}


def _init_worker(threads: int) -> None:
    """Limit Numba threads per worker so workers x threads matches the cores."""
    os.environ["NUMBA_NUM_THREADS"] = str(threads)
    if "numba" in sys.modules:  # pragma: no cover - spawn children have not imported numba yet
        try:
            sys.modules["numba"].set_num_threads(threads)
        except Exception:
            pass


class _SerialExecutor(cf.Executor):
    """Runs each task at submit time in this process (no pool)."""

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        f: cf.Future = cf.Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: B902 - surfaced through the future, like a pool
            if isinstance(exc, KeyboardInterrupt):
                raise
            f.set_exception(exc)
        return f


def _under_mpi4py_futures_launcher() -> bool:
    """True when run by ``python -m mpi4py.futures`` (which installs a shared worker pool).

    mpi4py has no public test for it; the pool lives in ``mpi4py.futures._lib`` (3.x, Debian 12)
    or ``mpi4py.futures._core`` (4.x, Debian 13).
    """
    import importlib

    for name in ("mpi4py.futures._lib", "mpi4py.futures._core"):
        try:
            mod = importlib.import_module(name)
        except ImportError:
            continue
        if getattr(mod, "SharedPool", None) is not None:
            return True
    return False


def make_executor(executor: str, workers: int | None, threads_per_worker: int | None) -> cf.Executor:
    """The ``concurrent.futures`` executor named ``executor`` (see the module docstring)."""
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    if executor == "serial":
        return _SerialExecutor()
    if executor == "mpi":
        try:
            from mpi4py.futures import MPIPoolExecutor
        except ImportError as exc:  # pragma: no cover - mpi4py is a Debian package here
            raise ValueError(f"--executor mpi needs mpi4py ({exc}); install python3-mpi4py") from None
        from mpi4py import MPI

        if not _under_mpi4py_futures_launcher():
            # Not under the mpi4py.futures launcher. Dynamic process spawning
            # (MPI_Comm_spawn) hangs instead of failing with Open MPI when it is
            # not available, so we do not attempt it.
            how = ("every rank would run the whole sweep" if MPI.COMM_WORLD.Get_size() > 1
                   else "dynamic process spawning is not used")
            raise ValueError(f"--executor mpi must be started with the mpi4py.futures launcher ({how}): "
                             "mpiexec -n N python -m mpi4py.futures -m granetc sweep ... --executor mpi")
        return MPIPoolExecutor(max_workers=workers)
    n = workers or os.cpu_count() or 1
    threads = threads_per_worker or max(1, (os.cpu_count() or 1) // n)
    return cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_init_worker, initargs=(threads,))


@dataclass
class SweepReport:
    """What a (possibly resumed) sweep did.

    Attributes:
        out_dir: the output directory.
        n_rves: RVEs in the sweep.
        n_done: RVEs with a record at the end (including ones from earlier runs).
        n_skipped: RVEs already done before this run.
        n_failed: RVEs without a record because their ladder failed (see ``failures``).
        failures: ``[{"ladder", "rung", "error"}]``.
        table: path of the table file written, or None.
        elapsed: wall time of this run (s).
    """

    out_dir: Path
    n_rves: int
    n_done: int
    n_skipped: int
    n_failed: int
    failures: list[dict[str, Any]] = field(default_factory=list)
    table: Path | None = None
    elapsed: float = 0.0

    def summary(self) -> dict[str, Any]:
        return {"out_dir": str(self.out_dir), "n_rves": self.n_rves, "n_done": self.n_done,
                "n_skipped": self.n_skipped, "n_failed": self.n_failed,
                "failures": [{k: f[k] for k in ("ladder", "rung", "error")} for f in self.failures],
                "table": None if self.table is None else str(self.table), "elapsed_s": self.elapsed}


def _check_dem_settings(spec: SweepSpec) -> None:
    """Validate the DEM/thermal tables before any worker starts (point = "dem" only)."""
    import dem
    import dem.thermal as thermal

    dem.CompressionSettings.from_mapping(spec.compression)
    from .point import thermal_mapping

    thermal.ThermalSettings.from_mapping(thermal_mapping(spec.thermal))
    dem.validate_effects(spec.mechanics_effects)
    dem.validate_effects(spec.thermal_effects)
    from .point import path_settings, path_settings_mappings, resolve_material

    for m in spec.material:
        resolve_material(m)
    for p in spec.gas_pressure:  # the gas/radiation settings of every (pressure, temperature) column
        for t in spec.temperature:
            task = {"thermal_effects": spec.thermal_effects, "gas_pressure": p, "temperature": t,
                    "gas": spec.gas, "radiation": spec.radiation}
            if path_settings_mappings(task):
                path_settings(task)


def run_sweep(spec: SweepSpec | Mapping[str, Any], out_dir: str | os.PathLike, *, workers: int | None = None,
              executor: str = "local", threads_per_worker: int | None = None, progress: bool = True,
              retry_failed: bool = True, build_table: bool = True, max_ladders: int | None = None,
              share_packings: bool = True) -> SweepReport:
    """Run (or resume) ``spec`` into ``out_dir`` and build ``out_dir/table.h5``.

    Args:
        spec: the sweep (a :class:`SweepSpec` or its mapping).
        out_dir: output directory; created, or resumed if it holds the same sweep.
        workers: worker processes (local) or MPI workers; default: all cores.
        executor: ``"local"``, ``"mpi"`` or ``"serial"``.
        threads_per_worker: Numba threads per local worker (default cores // workers).
        progress: draw the progress bar on stderr.
        retry_failed: re-run ladders that failed in an earlier run (default); False skips them.
        build_table: write ``table.h5`` at the end.
        max_ladders: stop submitting after this many jobs (to test resumption; without gas axes a job
            is one ladder).
        share_packings: the (gas pressure, temperature) ladders of a packing are one job (default): the
            packing is compressed once per rung, and each state only builds and solves its heat network.
            False runs every ladder as its own job (each recompresses the same packing: the layout before
            version 2 of the store; same numbers, for comparisons).

    Returns:
        a :class:`SweepReport`.

    Raises:
        ValueError: an invalid spec, or ``out_dir`` holding a different sweep.
        KeyboardInterrupt: after cancelling pending work; the store stays consistent.
    """
    t_start = time.perf_counter()
    if not isinstance(spec, SweepSpec):
        spec = SweepSpec.from_mapping(spec)
    if spec.point == "dem":
        _check_dem_settings(spec)
    lattices = [p.label for p in spec.packing if p.kind in LATTICE_KINDS]
    if lattices and spec.replicates > 1:
        logger.warning("packing %s: lattices are deterministic, so their %d replicates are identical RVEs",
                       ", ".join(lattices), spec.replicates)
    out = Path(out_dir).resolve()
    # the executor first: a refused one (workers 0, mpi outside its launcher) must leave no files behind
    ex = make_executor(executor, workers, threads_per_worker)
    store = SweepStore(out)
    try:
        store.acquire()
    except BaseException:
        ex.shutdown(wait=False)
        raise
    try:
        return _run_locked(spec, store, out, ex, executor, progress, retry_failed, build_table, max_ladders,
                           t_start, share_packings)
    finally:
        store.release()


def _run_locked(spec, store, out, ex, executor, progress, retry_failed, build_table, max_ladders,
                t_start, share_packings=True) -> "SweepReport":
    ladders = spec.ladders()
    jobs = spec.jobs(share_packings=share_packings)
    manifest = {"format": "granetc-sweep-store", "version": STORE_VERSION, "fingerprint": spec.fingerprint(),
                "spec": spec.to_dict(), "created": now_utc(), "versions": versions(),
                "ladders": [{"key": L.key, "index": list(L.index), "replicate": L.replicate, "seed": L.seed}
                            for L in ladders],
                "jobs": [{"key": J.key, "ladders": [L.key for L in J.ladders]} for J in jobs],
                "resolved": spec.resolved_settings()}
    store.open(manifest)  # a directory of an older version resumes: its records are per ladder, as now
    n_rungs = len(spec.stress)
    failed_before = {f["ladder"] for f in store.failures()}
    pending = []
    n_skipped = 0
    for J in jobs:
        todo = []
        for L in J.ladders:
            done = len(store.done_rungs(L.key, n_rungs))
            n_skipped += done
            if done < n_rungs and (retry_failed or L.key not in failed_before):
                todo.append(L)
        if todo:
            pending.append(Job(J.key, tuple(todo)))
    if max_ladders is not None:
        pending = pending[:max_ladders]
    total = spec.n_rves
    bar = ProgressBar(total, initial=n_skipped, label=spec.name, enabled=progress)
    failures: dict[str, dict[str, Any]] = {}
    if pending:
        logger.info("sweep %s: %d of %d jobs to run (%d RVEs done before)", spec.name, len(pending),
                    len(jobs), n_skipped)
        futures: dict[cf.Future, Job] = {}
        try:
            for J in pending:
                futures[ex.submit(run_task, spec.task(J, str(out)))] = J
                if executor == "serial":
                    bar.update(store.count_records(), len(failures))
            remaining = set(futures)
            while remaining:
                finished, remaining = cf.wait(remaining, timeout=0.5, return_when=cf.FIRST_COMPLETED)
                for f in finished:
                    J = futures[f]
                    try:
                        res = f.result()
                    except Exception as exc:  # the worker itself died (e.g. killed, out of memory)
                        err = f"{type(exc).__name__}: {exc}"
                        for L in J.ladders:
                            rung = next((k for k in range(n_rungs) if not store.record_path(L.key, k).is_file()),
                                        None)
                            if rung is None:
                                continue
                            store.write_failure({"ladder": L.key, "rung": rung, "error": err,
                                                 "traceback": traceback.format_exc(), "date": now_utc()})
                        res = {"key": J.key, "ok": False, "error": err}
                    if not res["ok"]:
                        for L in J.ladders:
                            failures[L.key] = {"ladder": L.key, "error": res["error"]}
                        logger.warning("job %s failed: %s", J.key, res["error"])
                n_failed_rves = sum(n_rungs - len(store.done_rungs(k, n_rungs)) for k in failures)
                bar.update(store.count_records(), n_failed_rves)
        except KeyboardInterrupt:
            bar.close()
            for f in futures:
                f.cancel()
            ex.shutdown(wait=False, cancel_futures=True)
            raise
    ex.shutdown(wait=True)
    bar.update(store.count_records(), force=True)
    bar.close()
    all_fail = store.failures()
    n_done = store.count_records()
    n_failed = sum(n_rungs - len(store.done_rungs(f["ladder"], n_rungs)) for f in all_fail)
    report = SweepReport(out, total, n_done, n_skipped, n_failed,
                         [{"ladder": f["ladder"], "rung": f["rung"], "error": f["error"]} for f in all_fail])
    if build_table:
        from .table import build_table as _build, save_table

        table = _build(store)
        report.table = out / "table.h5"
        save_table(table, report.table)
    report.elapsed = time.perf_counter() - t_start
    return report
