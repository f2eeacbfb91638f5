"""The one atomic writer of continuum (continuum.output): finished files get the umask's mode, no debris."""
from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest

from continuum.output import atomic_write, atomic_write_text, plot_profiles


@pytest.fixture
def umask():
    """Set a umask for the test and restore the old one."""
    old = os.umask(0o022)
    yield os.umask
    os.umask(old)


def _mode(p) -> int:
    return stat.S_IMODE(os.stat(p).st_mode)


@pytest.mark.parametrize("mask,mode", [(0o022, 0o644), (0o027, 0o640)])
def test_text_and_png_are_written_with_the_umask_mode_not_0600(tmp_path, umask, mask, mode):
    umask(mask)
    atomic_write_text(str(tmp_path / "new" / "s.json"), "{}\n")  # the directory is created
    prof = {"axial": np.array([[0.0, 1.0], [300.0, 310.0], [299.0, 309.0], [301.0, 311.0]])}
    plot_profiles(prof, str(tmp_path / "p.png"))
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert _mode(tmp_path / "new" / "s.json") == mode and _mode(tmp_path / "p.png") == mode
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new", "p.png"]


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = str(tmp_path / "s.json")
    atomic_write_text(path, '{"v": 1}')

    def broken(tmp: str) -> None:
        assert os.path.dirname(tmp) == str(tmp_path) and tmp.endswith(".json")
        Path(tmp).write_text("{half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        atomic_write(path, broken)
    assert json.loads(Path(path).read_text()) == {"v": 1}
    assert os.listdir(tmp_path) == ["s.json"]


def test_a_solve_writes_its_summary_and_plot_0644(tmp_path, umask):
    pytest.importorskip("dolfinx")
    from continuum import BedConfig, BoundaryCondition, Geometry, Output, solve_steady

    umask(0o022)
    cfg = BedConfig(geometry=Geometry(kind="interval", lower=(0.0,), upper=(1.0,), cells=(4,)),
                    bcs=(BoundaryCondition(tag="xmin", temperature=300.0),
                         BoundaryCondition(tag="xmax", temperature=310.0)),
                    output=Output(directory=str(tmp_path / "out"), xdmf=False, plots=True, summary=True))
    res = solve_steady(cfg)
    for key in ("summary", "profiles_png"):
        assert _mode(res.files[key]) == 0o644, key
    assert sorted(os.listdir(tmp_path / "out")) == ["bed_profiles.png", "bed_summary.json"]
