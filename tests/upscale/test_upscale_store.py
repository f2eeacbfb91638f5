"""The one atomic writer of upscale (upscale.store): mode of the finished files, no debris, strict JSON."""
from __future__ import annotations

import json
import math
import os
import stat
from pathlib import Path

import numpy as np
import pytest

from upscale.laws import ConstantLaw, PowerLaw
from upscale.store import atomic_write, atomic_write_json, atomic_write_text
from upscale.plot import plot_table
from upscale.sweep import run_sweep
from upscale.table import load_table


@pytest.fixture
def umask():
    """Set a umask for the test and restore the old one."""
    old = os.umask(0o022)
    yield os.umask
    os.umask(old)


def _mode(p: Path) -> int:
    return stat.S_IMODE(p.stat().st_mode)


@pytest.mark.parametrize("mask,mode", [(0o022, 0o644), (0o027, 0o640), (0o002, 0o664)])
def test_atomic_files_get_the_umask_mode_not_mkstemps_0600(tmp_path, umask, mask, mode):
    umask(mask)
    atomic_write_text(tmp_path / "a.txt", "x\n")
    atomic_write_json(tmp_path / "sub" / "b.json", {"a": 1})  # the directory is created
    atomic_write(tmp_path / "c.bin", lambda tmp: Path(tmp).write_bytes(b"\0"))
    for name in ("a.txt", "sub/b.json", "c.bin"):
        assert _mode(tmp_path / name) == mode, name


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "t.json"
    atomic_write_json(path, {"v": 1})

    def broken(tmp: str) -> None:
        assert Path(tmp).parent == tmp_path and Path(tmp).suffix == ".json"  # same dir, suffix kept
        Path(tmp).write_text("{half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(path, broken)
    assert json.loads(path.read_text()) == {"v": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.json"]


def test_json_is_plain_and_nan_as_null_is_strict(tmp_path):
    data = {"a": np.float64(1.5), "b": np.arange(3), "c": (1, np.int64(2)), "d": float("nan"),
            "e": [np.float64("inf")]}
    atomic_write_json(tmp_path / "loose.json", data)
    loose = json.loads((tmp_path / "loose.json").read_text())
    assert loose["a"] == 1.5 and loose["b"] == [0, 1, 2] and loose["c"] == [1, 2]
    assert math.isnan(loose["d"]) and loose["e"] == [math.inf]
    atomic_write_json(tmp_path / "strict.json", data, nan_as_null=True)
    text = (tmp_path / "strict.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text)["d"] is None and json.loads(text)["e"] == [None]


def test_sweep_table_and_law_files_are_0644(tmp_path, umask, synthetic_spec):
    umask(0o022)
    rep = run_sweep(synthetic_spec(), tmp_path / "s", executor="serial", progress=False)
    files = [tmp_path / "s" / "sweep.json", Path(rep.table), *sorted((tmp_path / "s" / "rves").glob("*.json"))]
    table = load_table(rep.table)
    PowerLaw.fit(table).save(tmp_path / "power.json")
    ConstantLaw(1.0).save(tmp_path / "c.json")
    plot_table(table, tmp_path / "t.png")
    files += [tmp_path / "power.json", tmp_path / "c.json", tmp_path / "t.png"]
    assert len(files) == 2 + 24 + 3
    assert {p.name: _mode(p) for p in files} == {p.name: 0o644 for p in files}
