"""Packing files: .npz round trip, LAMMPS dump import, VTU export, malformed files."""
import errno
import io
import numpy as np
import pytest

from dem import Packing, detect_contacts, get_material, simple_cubic
from dem.io import load_packing, read_lammps_dump, save_packing, write_vtu

MAT = get_material("zhang2011")

DUMP = """ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
1
ITEM: BOX BOUNDS ff ff ff
0 1
0 1
0 1
ITEM: ATOMS id type x y z radius
1 1 0.5 0.5 0.5 0.1
ITEM: TIMESTEP
100
ITEM: NUMBER OF ATOMS
3
ITEM: BOX BOUNDS pp ff pp
0.0 0.01
-0.005 0.005
0.0 0.02
ITEM: ATOMS id type x y z radius vx
3 2 0.006 0.0 0.010 0.001 0.0
1 1 0.002 0.0 0.010 0.001 0.0
2 1 0.004 0.001 0.010 0.0015 0.0
"""


def test_npz_round_trip_with_contacts_and_materials(tmp_path):
    p = simple_cubic((2, 2, 2), 1e-3)
    p = p.with_positions(p.positions * (1 - 1e-5) + 1e-8)
    net = detect_contacts(p, (MAT,), tolerance=1e-6)
    f = tmp_path / "p.npz"
    save_packing(f, p, net, (MAT,))
    q, net2, mats = load_packing(f)
    assert np.array_equal(q.positions, p.positions) and np.array_equal(q.radii, p.radii)
    assert np.array_equal(q.box_lo, p.box_lo) and list(q.periodic) == list(p.periodic)
    assert mats == (MAT,)
    for a in ("i", "j", "branch", "normal_force", "overlap", "wall_particle", "wall_id", "wall_branch",
              "wall_normal_force", "wall_overlap"):
        assert np.array_equal(getattr(net2, a), getattr(net, a))
    save_packing(tmp_path / "bare.npz", p)
    q, none, nomat = load_packing(tmp_path / "bare.npz")
    assert none is None and nomat is None


def test_lammps_dump_last_frame_sorted_by_id_with_periodic_flags(tmp_path):
    f = tmp_path / "d.dump"
    f.write_text(DUMP)
    p = read_lammps_dump(f)
    assert p.n == 3
    np.testing.assert_allclose(p.positions[:, 0], [0.002, 0.004, 0.006])
    np.testing.assert_allclose(p.radii, [0.001, 0.0015, 0.001])
    assert list(p.periodic) == [True, False, True]
    np.testing.assert_allclose(p.box_lo, [0, -0.005, 0]) and np.testing.assert_allclose(p.box_hi, [0.01, 0.005, 0.02])
    assert list(p.material_ids) == [0, 0, 1]


@pytest.mark.parametrize("text, word", [("hello\n", "not a LAMMPS dump"),
                                        (DUMP.replace("radius vx", "vx vy"), "radius"),
                                        (DUMP[:-30], "atom line|announces"),
                                        (DUMP.replace("0.0015", "-0.0015"), "radii"),
                                        (DUMP.replace("-0.005 0.005", "-0.0001 0.0001"), "smaller than")])
def test_malformed_dump_is_a_clear_error(tmp_path, text, word):
    f = tmp_path / "bad.dump"
    f.write_text(text)
    with pytest.raises(ValueError, match=word):
        read_lammps_dump(f)


def test_bad_npz_files(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_packing(tmp_path / "nope.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a readable"):
        load_packing(tmp_path / "junk.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not a granetc packing"):
        load_packing(tmp_path / "other.npz")


def test_vtu_export(tmp_path):
    import meshio

    p = simple_cubic((2, 1, 1), 1e-3)
    f = tmp_path / "p.vtu"
    write_vtu(f, p, {"temperature": [1.0, 2.0]})
    m = meshio.read(f)
    np.testing.assert_allclose(m.points, p.positions)
    np.testing.assert_allclose(m.point_data["radius"], p.radii)
    np.testing.assert_allclose(m.point_data["temperature"], [1.0, 2.0])


class _FullDisk(io.BytesIO):
    """A seekable binary file that fails like a full disk once it would hold more than ``room`` bytes."""

    def __init__(self, room: int) -> None:
        super().__init__()
        self.room = room

    def write(self, b) -> int:
        if self.tell() + len(b) > self.room:
            raise OSError(errno.ENOSPC, "No space left on device")
        return super().write(b)


def test_write_npz_on_a_full_disk_is_one_clean_oserror(monkeypatch):
    import gc
    import sys

    from dem.io import write_npz

    unraisable = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: unraisable.append(u))
    arrays = {"a": np.random.default_rng(0).random(20000), "b": np.arange(10)}
    with pytest.raises(OSError) as exc:
        with _FullDisk(4096) as f:  # closed before the archive object is collected, as a real file is
            write_npz(f, arrays)
    assert exc.value.errno == errno.ENOSPC
    gc.collect()
    assert not unraisable  # numpy's savez left "Exception ignored in ZipFile.__del__" here


def test_write_npz_reads_back_as_npz(tmp_path):
    from dem.io import write_npz

    arrays = {"x": np.linspace(0, 1, 7), "s": np.array("text"), "i": np.arange(3, dtype=np.int64)}
    write_npz(tmp_path / "a.npz", arrays)
    with np.load(tmp_path / "a.npz", allow_pickle=False) as f:
        assert sorted(f.files) == ["i", "s", "x"]
        for k, v in arrays.items():
            assert np.array_equal(f[k], v) and f[k].dtype == v.dtype


def test_a_compressed_periodic_packing_survives_save_and_load(tmp_path):
    """dem.compress stores the overlaps of its last force evaluation and the positions after the last step;
    they differ by ~1e-8 m, which the contacts-vs-positions check at load must accept (seeds 0 and 3 of this
    set-up were refused at a 1e-6 d tolerance), while a mixed-up file is still refused."""
    import dem

    mat = get_material("zhang2011")
    pk = dem.generate.random_loose(250, 4e-3, seed=0, periodic=(True, True, True))
    res = dem.compress(pk, mat, 1e5)
    save_packing(tmp_path / "p.npz", res.packing, res.contacts, (mat,))
    back, contacts, _ = load_packing(tmp_path / "p.npz")
    assert np.array_equal(back.positions, res.packing.positions) and contacts.n_contacts == res.contacts.n_contacts
    shifted = Packing(res.packing.positions + np.array([1e-3, 0.0, 0.0]) * (np.arange(pk.n) % 2)[:, None],
                      res.packing.radii, res.packing.box_lo, res.packing.box_hi, res.packing.periodic)
    save_packing(tmp_path / "q.npz", shifted, res.contacts, (mat,))
    with pytest.raises(ValueError, match="contradict the positions"):
        load_packing(tmp_path / "q.npz")


@pytest.mark.parametrize("reader, what", [("packing", "packing file"), ("state", "state file"),
                                          ("column", "column bed file")])
def test_every_npz_reader_refuses_a_corrupt_file_in_one_line(tmp_path, reader, what):
    """One reader (dem.io.read_npz) for packings, simulation states and column beds: a truncated or
    non-zip file is a ValueError naming the file (SimulationState.load raised BadZipFile before)."""
    from dem.column import ColumnBed
    from dem.simulate import SimulationState

    load = {"packing": load_packing, "state": SimulationState.load, "column": ColumnBed.load}[reader]
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"PK\x03\x04 not really a zip archive")
    with pytest.raises(ValueError, match=f"{what} .* is not a readable .npz file"):
        load(bad)
    with pytest.raises(ValueError, match=f"{what} .* does not exist"):
        load(tmp_path / "none.npz")
