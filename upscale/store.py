"""The sweep output directory: a manifest plus one JSON file per finished RVE.

Layout of ``OUT/``::

    sweep.json                 manifest: spec, fingerprint, ladders with seeds, jobs, versions
    rves/<ladder>-s<k>.json    one record per finished RVE (rung k of a stress ladder)
    rves/<ladder>.failed.json  the error and traceback of a failed ladder (rungs before it are kept)
    table.h5                   the ETC table built from the records (upscale.table)

Version 2 (the manifest's ``version``) adds ``jobs``: the ladders that share one packing (they
differ only in gas pressure and temperature) are computed by one job, which compresses the
packing once per rung and evaluates every (p, T) state there. Records and failures are per
ladder as in version 1, so a version-1 directory resumes as it is (its manifest is kept).

Every file is written atomically (temporary file in the same directory, then
``os.replace``), so a crash or Ctrl-C leaves either the old or the new file,
never a partial one. Re-running a sweep into the same directory skips the RVEs
that have a record and retries failed ladders.
"""
from __future__ import annotations

import datetime as _dt
import json
import logging
import os
import re
import secrets
from pathlib import Path
from typing import Any, Callable, Iterable

from ._mapping import plain

__all__ = ["atomic_write", "atomic_write_text", "atomic_write_json", "SweepStore", "STORE_FORMAT"]

logger = logging.getLogger(__name__)

STORE_FORMAT = "granetc-sweep-store"
STORE_VERSION = 2
_RECORD_RE = re.compile(r"^[^.].*-s\d+\.json$")


def _new_temp_file(path: Path) -> Path:
    """An empty new file beside ``path`` (same directory, so ``os.replace`` is atomic).

    Created with mode 0666 minus the umask, as ``open(path, "w")`` would (0644 with the usual
    umask 022); ``tempfile.mkstemp`` would leave the finished file 0600. The name keeps the
    suffix of ``path``, so writers that pick a format from it (matplotlib) still work.
    """
    for _ in range(100):
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp{path.suffix}")
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"cannot create a temporary file beside {str(path)!r}")


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call ``write(tmp)`` on a temporary file in ``path``'s directory, then ``os.replace`` it onto ``path``.

    A crash, Ctrl-C or SIGTERM leaves the old file or the new one, never a half-written one.
    The directory is created if needed; the file ends with the umask's mode (0644 with umask 022).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _new_temp_file(path)
    try:
        write(str(tmp))
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` atomically, fsynced before the rename."""
    def write(tmp: str) -> None:
        with open(tmp, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())

    return atomic_write(path, write)


def atomic_write_json(path: str | os.PathLike, data: Any, *, nan_as_null: bool = False,
                      sort_keys: bool = True) -> Path:
    """Write ``data`` (made plain by :func:`upscale._mapping.plain`) as indented JSON, atomically.

    ``nan_as_null``: NaN/inf become null and the file is strict JSON (law files); otherwise
    they are written as ``NaN``/``Infinity`` (sweep records, which Python reads back).
    """
    text = json.dumps(plain(data, nan_as_null=nan_as_null), indent=1, sort_keys=sort_keys,
                      allow_nan=not nan_as_null)
    return atomic_write_text(path, text + "\n")


def now_utc() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()


class SweepStore:
    """Access to a sweep output directory (see the module docstring for the layout)."""

    def __init__(self, root: str | os.PathLike) -> None:
        self.root = Path(root)
        self.rves = self.root / "rves"
        self.manifest_path = self.root / "sweep.json"

    # ---------------------------------------------------------------- lock
    @property
    def lock_path(self) -> Path:
        return self.root / "sweep.lock"

    def acquire(self) -> None:
        """Take the directory's lock: a second sweep into it is refused with the holder's pid and start time;
        the lock of a process that no longer runs (on this host) is taken over."""
        import socket

        self.root.mkdir(parents=True, exist_ok=True)
        me = {"pid": os.getpid(), "host": socket.gethostname(), "started": now_utc()}
        for _ in range(2):
            try:
                fd = os.open(self.lock_path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = self._holder()
                if holder is not None and _alive(holder):
                    raise ValueError(f"output directory {str(self.root)!r} is in use by another sweep (pid "
                                     f"{holder.get('pid')} on {holder.get('host')}, started {holder.get('started')}); "
                                     "wait for it or use another --out") from None
                self.lock_path.unlink(missing_ok=True)  # stale: its process is gone
                continue
            with os.fdopen(fd, "w") as fh:
                json.dump(me, fh)
            return
        raise ValueError(f"cannot take the lock {str(self.lock_path)!r}; remove it if no sweep is running")

    def release(self) -> None:
        holder = self._holder()
        if holder is not None and holder.get("pid") == os.getpid():
            self.lock_path.unlink(missing_ok=True)

    def _holder(self) -> dict[str, Any] | None:
        try:
            return json.loads(self.lock_path.read_text())
        except (OSError, ValueError):
            return None

    # ---------------------------------------------------------------- manifest
    def open(self, manifest: dict[str, Any]) -> None:
        """Create the directory or check that it holds the same sweep (same fingerprint)."""
        if self.root.exists() and not self.root.is_dir():
            raise ValueError(f"output {str(self.root)!r} exists and is not a directory")
        self.rves.mkdir(parents=True, exist_ok=True)
        if self.manifest_path.exists():
            old = self.read_manifest()
            if old.get("fingerprint") != manifest["fingerprint"]:
                raise ValueError(
                    f"output directory {str(self.root)!r} holds a different sweep (fingerprint "
                    f"{old.get('fingerprint')} != {manifest['fingerprint']}); use another --out or delete it")
            # same tables as written, but the defaults behind them may have changed since (stores written before
            # the resolved settings were recorded carry none and resume as they are)
            was, now = old.get("resolved"), manifest.get("resolved")
            if now and not was:
                # nothing says which defaults its records were made with: say which ones the missing get
                c, t = now.get("compression", {}), now.get("thermal", {})
                logger.warning(
                    "sweep directory %s predates the recorded settings: its missing records are computed with "
                    "today's defaults (compression max_time_step_factor = %s, thermal cg_tol = %s), its records "
                    "written before may have used others (before 2026-12-16: a fixed time step, cg_tol 1e-12); "
                    "to be sure, re-run it in a new directory", self.root, c.get("max_time_step_factor"),
                    t.get("cg_tol"))
            if was and now and was != now:
                diff = _differences(was, now)
                raise ValueError(
                    f"output directory {str(self.root)!r} was written with other settings ({'; '.join(diff[:4])}"
                    f"{'; ...' if len(diff) > 4 else ''}): the defaults changed since. To resume it, give those values "
                    "in [sweep.compression] / [sweep.thermal]; or use another --out")
        else:
            atomic_write_json(self.manifest_path, manifest)
        for stale in self.rves.glob(".*.tmp*"):  # left by a kill between creating and renaming a temp file
            try:
                stale.unlink()
            except OSError:
                pass

    def read_manifest(self) -> dict[str, Any]:
        if not self.manifest_path.is_file():
            raise ValueError(f"{str(self.root)!r} is not a sweep output directory (no sweep.json)")
        try:
            m = json.loads(self.manifest_path.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"{str(self.manifest_path)!r} is not valid JSON: {exc}") from None
        if m.get("format") != STORE_FORMAT:
            raise ValueError(f"{str(self.manifest_path)!r} is not a granetc sweep manifest")
        return m

    # ---------------------------------------------------------------- records
    def record_path(self, ladder_key: str, rung: int) -> Path:
        return self.rves / f"{ladder_key}-s{rung}.json"

    def failure_path(self, ladder_key: str) -> Path:
        return self.rves / f"{ladder_key}.failed.json"

    def done_rungs(self, ladder_key: str, n_rungs: int) -> list[int]:
        return [k for k in range(n_rungs) if self.record_path(ladder_key, k).is_file()]

    def write_record(self, record: dict[str, Any]) -> None:
        atomic_write_json(self.record_path(record["ladder"], record["rung"]), record)

    def write_failure(self, failure: dict[str, Any]) -> None:
        atomic_write_json(self.failure_path(failure["ladder"]), failure)

    def clear_failure(self, ladder_key: str) -> None:
        try:
            self.failure_path(ladder_key).unlink()
        except FileNotFoundError:
            pass

    def records(self) -> list[dict[str, Any]]:
        """All finished RVE records, sorted by (ladder, rung)."""
        out = []
        for p in sorted(self.rves.glob("*.json")):
            if _RECORD_RE.match(p.name):
                out.append(json.loads(p.read_text()))
        out.sort(key=lambda r: (r["ladder"], r["rung"]))
        return out

    def failures(self) -> list[dict[str, Any]]:
        return [json.loads(p.read_text()) for p in sorted(self.rves.glob("*.failed.json"))]

    def count_records(self) -> int:
        try:
            return sum(1 for e in os.scandir(self.rves) if _RECORD_RE.match(e.name))
        except FileNotFoundError:
            return 0


def iter_json(paths: Iterable[Path]) -> Iterable[dict[str, Any]]:
    for p in paths:
        yield json.loads(Path(p).read_text())


def _alive(holder: dict[str, Any]) -> bool:
    """Whether the lock holder still runs (a lock from another host is assumed alive)."""
    import socket

    if holder.get("host") != socket.gethostname():
        return True
    try:
        os.kill(int(holder["pid"]), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, KeyError, ValueError, TypeError):
        return True
    return True


def _differences(was: Any, now: Any, path: str = "") -> list[str]:
    """``section.key = old (now new)`` for every leaf that differs between two nested dicts."""
    if isinstance(was, dict) and isinstance(now, dict):
        out: list[str] = []
        for k in sorted(set(was) | set(now)):
            out += _differences(was.get(k), now.get(k), f"{path}.{k}" if path else str(k))
        return out
    return [] if was == now else [f"{path} = {was!r} (now {now!r})"]
