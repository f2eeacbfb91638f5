"""Kind ``sweep``: many RVEs over a grid (stress x packing x diameter x ...); tabulate and fit a law."""
from __future__ import annotations

import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dem.effects import MECHANICS_EFFECTS, THERMAL_EFFECTS, effects_of_layers

from ..scene.files import plain
from ..scene.options import add_common_arguments, overrides
from ..scene.schema import LawSpec, OutputSpec, build_dataclass, build_material
from ..scene.templates import MATERIAL, OUTPUT, commented_fields

NAME = "sweep"
SUMMARY = "many RVEs over a grid of stresses/...; tabulate and fit a law K(stress, porosity)"
#: [gas] and [radiation] are the base tables of the gas-conduction and radiation effects; the sweep's
#: gas_pressure and temperature axes override their pressure and temperature
SECTIONS = ("material", "compression", "thermal", "gas", "radiation", "sweep", "law", "execution", "output")
#: the layers this kind runs (dem.effects.LAYERS)
LAYERS = ("mechanics", "thermal")
EFFECTS = effects_of_layers(*LAYERS)
#: the ``granetc sweep`` command writes the scene's output directory (else only what its options ask for)
CLI_OUT_DIR = True
#: a sweep of DEM RVEs (point = "dem") cannot run without these
NEEDS = ("contact-conduction",)


@dataclass(frozen=True, slots=True)
class ExecutionSpec:
    """How a sweep runs (not what it computes: the table does not depend on these).

    Attributes:
        executor: ``local`` (process pool), ``mpi`` (mpi4py.futures; start under its launcher) or ``serial``.
        workers: worker processes; default all cores.
        threads_per_worker: Numba threads per local worker; default cores // workers.
        retry_failed: re-run ladders that failed in an earlier run.
        progress: draw a progress bar on stderr.
    """

    executor: str = "local"
    workers: int | None = None
    threads_per_worker: int | None = None
    retry_failed: bool = True
    progress: bool = True

    def __post_init__(self) -> None:
        from upscale.sweep import EXECUTORS

        if self.executor not in EXECUTORS:
            raise ValueError(f"executor must be one of {', '.join(EXECUTORS)}, got {self.executor!r}")
        for k in ("workers", "threads_per_worker"):
            v = getattr(self, k)
            if v is not None and v < 1:
                raise ValueError(f"{k} must be >= 1, got {v}")


def _spec(data, effects):
    from upscale import SweepSpec

    table = dict(data.get("sweep") or {})
    for key in ("mechanics_effects", "thermal_effects"):
        if key in table:
            raise ValueError(f"[sweep].{key}: list the effects once, in the top-level effects = [...]")
    for key in ("material", "compression", "thermal", "gas", "radiation"):
        if key in data:
            if key in table:
                raise ValueError(f"[sweep].{key} and [{key}] both given; keep one")
            table[key] = [data[key]] if key == "material" else data[key]
    table["mechanics_effects"] = sorted(effects & MECHANICS_EFFECTS)
    table["thermal_effects"] = sorted(effects & THERMAL_EFFECTS)
    try:
        return SweepSpec.from_mapping(table)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"[sweep] {str(exc).splitlines()[0]}") from None


def build(data, effects, *, name, base_dir) -> dict:
    from ..scene.core import check_effect_parameters, check_settings

    if "sweep" not in data:
        raise ValueError("kind = 'sweep' needs a [sweep] section (the grid of stresses, replicates, ...)")
    if isinstance(data.get("material"), str):  # a preset or file; a table is checked by the sweep spec
        build_material(data["material"], base_dir)
    spec = _spec(data, effects)
    check_effect_parameters(NAME, data, effects, NEEDS if spec.point == "dem" else ())
    if spec.point == "dem":
        from dem.thermal import ThermalSettings

        check_settings(data, "thermal", ThermalSettings.from_mapping(dict(spec.thermal)), effects)
    return {"sweep": spec, "law": build_dataclass(LawSpec, data["law"], "[law]") if "law" in data else None,
            "execution": build_dataclass(ExecutionSpec, data.get("execution", {}), "[execution]"),
            "output": build_dataclass(OutputSpec, data.get("output", {}), "[output]")}


def default_out_dir(scene):
    return scene.output.dir


def _sigterm_as_interrupt():
    """Batch schedulers stop jobs with SIGTERM: treat it like Ctrl-C (cancel pending work, exit 130)."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def _raise(signum, frame):
        raise KeyboardInterrupt
    return signal.signal(signal.SIGTERM, _raise)


def run(scene, out: Path | None, progress: bool) -> dict[str, Any]:
    from upscale import fit_law, run_sweep

    if out is None:
        raise ValueError("a sweep needs an output directory (its RVE records and table live there)")
    ex: ExecutionSpec = scene.execution
    previous = _sigterm_as_interrupt()
    try:
        rep = run_sweep(scene.sweep, out, workers=ex.workers, executor=ex.executor,
                        threads_per_worker=ex.threads_per_worker, progress=progress and ex.progress,
                        retry_failed=ex.retry_failed)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    s = rep.summary()
    report = [f"sweep {scene.sweep.name!r}: {rep.n_done}/{rep.n_rves} RVEs done ({rep.n_skipped} from earlier runs), "
              f"{rep.n_failed} failed, {rep.elapsed:.1f} s; table {rep.table}"]
    report += [f"  failed: {f['ladder']} at stress rung {f['rung']}: {f['error']}" for f in rep.failures]
    res: dict[str, Any] = {"sweep": s, "timings": {"sweep": rep.elapsed}, "files": ["table.h5", "rves/"],
                           "report": report, "status": "ok" if not rep.n_failed else f"{rep.n_failed} RVEs failed"}
    if scene.law is not None:
        if rep.table is None:
            raise ValueError("the sweep wrote no table (every RVE failed?); no law to fit")
        t1 = time.perf_counter()
        law = fit_law(rep.table, scene.law.form)
        law.save(out / scene.law.file)
        res["timings"]["law_fit"] = time.perf_counter() - t1
        res["law"] = {"form": scene.law.form, "file": scene.law.file, "quality": plain(law.quality),
                      "validity": plain(dict(law.validity))}
        res["files"].append(scene.law.file)
        res["report"] += law.describe().splitlines()
    return res


def plan(scene) -> dict[str, Any]:
    out: dict[str, Any] = {"sweep": {"point": scene.sweep.point, "n_rves": scene.sweep.n_rves}}
    if scene.sweep.point == "synthetic":  # no DEM runs: no particles, no mechanics or heat network
        out.update(mechanics="synthetic", thermal="synthetic", arrays=[])
    return out


def template() -> str:
    return f"""kind = "sweep"
effects = ["friction", "contact-conduction"]

{MATERIAL}
[sweep]
stress = {{ min = 1.0e4, max = 1.0e6, num = 3 }}   # Pa, log-spaced
n_particles = 300
replicates = 2
{commented_fields("sweep", skip=("stress", "n_particles", "replicates", "mechanics_effects", "thermal_effects",
                                 "material", "compression", "thermal"))}
# (mechanics_effects, thermal_effects, material, compression, thermal come from the scene's effects and tables)

[thermal]
bc = "border"           # border regions; bc = "walls" needs effect "wall-conduction"
directions = "xyz"

[law]
form = "power"          # interp | power | series
file = "law.json"

[execution]             # how it runs; the table does not depend on it
# executor = "local"    # local | mpi | serial
# workers = 2

{OUTPUT}"""


# ------------------------------------------------------------------------------------------- CLI
DESCRIPTION = ("Run every RVE of a sweep (stress x packing x diameter x material x roughness x hardness x replicates) "
               "through a concurrent.futures executor. Each finished RVE is written at once into OUT/rves/; "
               "re-running skips finished RVEs and retries failed ones. The table is OUT/table.h5; with a [law] "
               "table the law is fitted into OUT. MPI: mpiexec -n N python -m mpi4py.futures -m granetc sweep S.toml "
               "--out D --executor mpi (N-1 workers). The options set [execution] and [sweep] keys of the same scene "
               "granetc run takes.")
EPILOG = "example: granetc sweep examples/sweep.toml --out runs/s --workers 2"


def add_arguments(p) -> None:
    from upscale.sweep import EXECUTORS

    p.add_argument("scene", help="sweep scene (kind = \"sweep\") or a TOML file with a [sweep] table")
    p.add_argument("--out", required=True, help="output directory (created or resumed)")
    p.add_argument("--workers", type=int, default=None, help="worker processes [default: all cores]")
    p.add_argument("--executor", choices=EXECUTORS, default=None,
                   help="local process pool [default], mpi4py.futures, or serial in this process")
    p.add_argument("--threads-per-worker", type=int, default=None,
                   help="Numba threads per local worker [default: cores // workers]")
    p.add_argument("--replicates", type=int, default=None, help="override the sweep's replicates")
    p.add_argument("--no-retry-failed", action="store_true", help="do not retry ladders that failed before")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_common_arguments(p)


def scene_from_args(args):
    from ..scene.core import read_toml

    path = Path(args.scene)
    data = read_toml(path)
    if "kind" not in data:
        data = {"kind": NAME, **data}
    if data["kind"] != NAME:
        raise ValueError(f"{str(path)!r} is a {data['kind']!r} scene, not a sweep")
    if "sweep" not in data or not isinstance(data["sweep"], dict):
        raise ValueError(f"{str(path)!r} has no [sweep] table")
    ex = dict(data.get("execution") or {})
    for key, value in (("executor", args.executor), ("workers", args.workers),
                       ("threads_per_worker", args.threads_per_worker)):
        if value is not None:
            ex[key] = value
    if args.no_retry_failed:
        ex["retry_failed"] = False
    if args.no_progress:
        ex["progress"] = False
    if ex:
        data["execution"] = ex
    if args.replicates is not None:
        data["sweep"] = {**data["sweep"], "replicates": args.replicates}
    data["output"] = {**(data.get("output") or {}), "dir": args.out}
    return overrides(data, args), path.stem, path.resolve().parent


def finish_cli(scene, result: dict[str, Any], state: dict[str, Any], args) -> int:
    return 0 if result["status"] == "ok" else 1
