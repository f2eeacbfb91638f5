"""Readers refuse what they cannot honour with a clean ValueError: laws with missing entries or NaN
coefficients, packing files whose contacts contradict their positions, and fuzzed dump/npz/law bytes."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dem
import dem.io
from dem.thermal.testing import lattice_network
from upscale.laws import ConstantLaw, law_from_dict, load_law


@pytest.mark.parametrize("d, word", [({"form": "power"}, "'params' is missing"), ({"form": "interp"}, "missing"),
                                     ({"form": "series"}, "missing"),
                                     ({"form": "constant", "k": float("nan")}, "NaN or infinite"),
                                     ({"form": "power", "params": [{"C": float("inf"), "m": 0.3}]}, "NaN or infinite")])
def test_laws_with_missing_or_non_finite_entries_are_refused(d, word):
    with pytest.raises(ValueError, match=word):
        law_from_dict(d)


def test_a_saved_law_still_loads(tmp_path):
    ConstantLaw(0.5).save(tmp_path / "c.json")
    assert float(load_law(tmp_path / "c.json").k(1e5, 0.4)) == pytest.approx(0.5)


def test_stored_contacts_must_match_the_positions(tmp_path):
    p = dem.simple_cubic((2, 2, 2), 1e-3)
    net = lattice_network(p, 1.0)
    dem.io.save_packing(tmp_path / "ok.npz", p, net)
    assert dem.io.load_packing(tmp_path / "ok.npz")[1].n_contacts == 12
    pos = p.positions.copy()
    pos[1] = pos[0]  # two spheres at one centre, contacts of the lattice
    moved = dem.Packing(pos, p.radii, p.box_lo, p.box_hi, p.periodic)
    dem.io.save_packing(tmp_path / "bad.npz", moved, net)
    with pytest.raises(ValueError, match="contradict the positions"):
        dem.io.load_packing(tmp_path / "bad.npz")


FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
DUMP = ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 0.01\n0 0.01\n0 0.01\n"
        "ITEM: ATOMS id type x y z radius\n1 1 0.002 0.002 0.002 0.001\n2 1 0.006 0.006 0.006 0.001\n")


@FUZZ
@given(st.integers(0, len(DUMP) - 1), st.text(max_size=8))
def test_fuzzed_dumps_read_or_fail_cleanly(tmp_path, cut, junk):
    path = tmp_path / "f.dump"
    path.write_text(DUMP[:cut] + junk + DUMP[cut:])
    try:
        p = dem.io.read_lammps_dump(path)
    except ValueError as exc:
        assert "\n" not in str(exc)
    else:
        assert np.all(np.isfinite(p.positions)) and np.all(p.radii > 0)


@FUZZ
@given(st.binary(max_size=200))
def test_fuzzed_npz_bytes_fail_cleanly(tmp_path, blob):
    path = tmp_path / "f.npz"
    path.write_bytes(b"PK\x03\x04" + blob)
    with pytest.raises(ValueError):
        dem.io.load_packing(path)


JSONISH = st.recursive(st.none() | st.booleans() | st.floats(allow_nan=True) | st.integers() | st.text(max_size=5),
                       lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=6), c, max_size=3),
                       max_leaves=10)


@FUZZ
@given(st.sampled_from(["constant", "power", "interp", "series", "cubic"]), JSONISH)
def test_fuzzed_law_files_fail_cleanly(tmp_path, form, body):
    d = {"form": form, **(body if isinstance(body, dict) else {"params": body})}
    try:
        law = law_from_dict(d)
    except ValueError as exc:
        assert "\n" not in str(exc)
    else:
        k = law.k(1e5, 0.4) if form == "constant" else None
        assert k is None or math.isfinite(float(k))
