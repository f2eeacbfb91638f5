"""One sweep per directory: a second one is refused with the holder's pid; a stale lock is taken over;
a refused start leaves no files behind."""
import json
import os
import socket
import subprocess
import sys

import pytest

from upscale.store import SweepStore
from upscale.sweep import run_sweep


def test_a_running_sweep_holds_its_directory(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (tmp_path / "sweep.lock").write_text(json.dumps({"pid": holder.pid, "host": socket.gethostname(),
                                                          "started": "2026-12-16T00:00:00+00:00"}))
        with pytest.raises(ValueError, match=f"in use by another sweep \\(pid {holder.pid}"):
            SweepStore(tmp_path).acquire()
    finally:
        holder.kill()
        holder.wait()
    store = SweepStore(tmp_path)  # the holder is gone: its lock is stale and taken over
    store.acquire()
    assert json.loads((tmp_path / "sweep.lock").read_text())["pid"] == os.getpid()
    store.release()
    assert not (tmp_path / "sweep.lock").exists()


def test_a_sweep_releases_its_lock_and_a_refused_start_leaves_nothing(tmp_path, synthetic_spec):
    spec = synthetic_spec()
    run_sweep(spec, tmp_path / "ok", executor="serial", progress=False)
    assert (tmp_path / "ok" / "table.h5").is_file() and not (tmp_path / "ok" / "sweep.lock").exists()
    with pytest.raises(ValueError, match="workers"):
        run_sweep(spec, tmp_path / "refused", executor="local", workers=0, progress=False)
    assert not (tmp_path / "refused").exists()
