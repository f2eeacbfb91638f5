"""The bad-input table: every mistake a user can make at an entry point is one line on stderr, exit code 2,
no traceback, and no new file. (Scene-file mistakes have their own table in test_scene_schema.py.)

Each row: (id, files to create {name: text or bytes}, argv with {d} for the case directory, a fragment the
message must contain).
"""
from __future__ import annotations

import json

import pytest

from granetc.cli import main

DUMP_HEAD = ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 0.01\n0 0.01\n0 0.01\n")
COMPARE = 'kind = "compare"\neffects = ["friction", "contact-conduction", "wall-conduction"]\n'
GOOD_BED = """kind = "bed"
[geometry]
kind = "interval"
lower = [0.0, 0.0, 0.0]
upper = [1.0, 0.0, 0.0]
cells = [8, 1, 1]
[material]
law = { form = "constant", k = 1.0 }
[[bc]]
tag = "xmin"
kind = "dirichlet"
temperature = 1.0
[[bc]]
tag = "xmax"
kind = "dirichlet"
temperature = 0.0
"""
SC = ["--lattice", "sc", "--cells", "2", "2", "2"]

CASES = [
    # ---- granetc pack options
    ("pack-random-0", {}, ["pack", "--random", "0"], "n must be >= 1"),
    ("pack-negative-diameter", {}, ["pack", *SC, "--diameter=-1e-3"], "diameter"),
    ("pack-nan-diameter", {}, ["pack", *SC, "--diameter", "nan"], "diameter"),
    ("pack-negative-stress", {}, ["pack", *SC, "--stress=-5"], "stress must be > 0"),
    ("pack-zero-stress-component", {}, ["pack", *SC, "--stress-xyz", "1e5", "0", "-1"], "stress must be > 0"),
    ("pack-unknown-material", {}, ["pack", *SC, "--material", "unobtainium"], "unknown material"),
    ("pack-material-file-typo", {"m.toml": "densty = 1000\n"}, ["pack", *SC, "--material", "{d}/m.toml"],
     "did you mean 'density'"),
    ("pack-unknown-contact-model", {}, ["pack", *SC, "--contact-model", "hooke"], "contact_model"),
    ("pack-bad-periodic-letters", {}, ["pack", *SC, "--periodic", "xq"], "--periodic"),
    ("pack-out-suffix", {}, ["pack", *SC, "--out", "{d}/p.txt"], "--out must end in .npz, .vtu"),
    ("pack-seed-for-a-lattice", {}, ["pack", *SC, "--seed", "3"], "not used by lattice = 'sc'"),
    ("pack-diameter-std-for-a-lattice", {}, ["pack", *SC, "--diameter-std", "0.1"], "not used by lattice"),
    ("pack-time-step-factor", {}, ["pack", *SC, "--time-step-factor", "2"], "time_step_factor"),
    ("pack-max-steps-0", {}, ["pack", *SC, "--max-steps", "0"], "max_steps"),
    ("pack-two-sources", {}, ["pack", "--random", "10", "--lattice", "sc"], "give only one of"),
    ("pack-huge-random", {}, ["pack", "--random", "1000000000000"], "GiB"),
    ("pack-solid-fraction", {}, ["pack", "--random", "10", "--solid-fraction", "0.9"], "solid_fraction"),
    ("pack-cells-zero", {}, ["pack", "--lattice", "fcc", "--cells", "0", "1", "1"], "cells must be >= 1"),
    ("pack-set-unknown-key", {}, ["pack", *SC, "--set", "compression.dampnig=0.1"], "did you mean"),
    ("pack-set-not-key-value", {}, ["pack", *SC, "--set", "compression"], "--set needs KEY=VALUE"),
    # ---- granetc rve options
    ("rve-direction", {}, ["rve", *SC, "--direction", "w"], "directions"),
    ("rve-bc-typo", {}, ["rve", *SC, "--bc", "wall"], "bc"),
    ("rve-border-thickness-with-walls", {}, ["rve", *SC, "--border-thickness", "1e-3"],
     "used only with bc = 'border'"),
    ("rve-zeta-steady", {}, ["rve", *SC, "--zeta", "1e-3"], "used only with solver = 'explicit'"),
    ("rve-solver", {}, ["rve", *SC, "--solver", "implicit"], "solver"),
    ("rve-modulus-form", {}, ["rve", *SC, "--modulus-form", "printed"], "modulus_form"),
    ("rve-negative-delta-t", {}, ["rve", *SC, "--delta-t=-1"], "delta_t"),
    ("rve-linear-solver", {}, ["rve", *SC, "--linear-solver", "lu"], "linear_solver"),
    ("rve-explicit-initial", {}, ["rve", *SC, "--solver", "explicit", "--explicit-initial", "hot"],
     "explicit_initial"),
    ("rve-border-thickness-words", {}, ["rve", *SC, "--bc", "border", "--border-thickness", "abc"],
     "border_thickness"),
    ("rve-missing-file", {}, ["rve", "{d}/missing.npz"], "does not exist"),
    ("rve-unwritable-vtu", {"f": "x"}, ["rve", *SC, "--vtu", "{d}/f/t.vtu"], "cannot write"),
    # ---- packing and dump files
    ("npz-garbage", {"g.npz": b"PK\x03\x04 not a zip"}, ["pack", "{d}/g.npz"], "not a readable .npz"),
    ("dump-garbage", {"g.dump": "\x00\x01 not a dump"}, ["pack", "{d}/g.dump"], "not a LAMMPS dump"),
    ("dump-no-radius", {"n.dump": DUMP_HEAD + "ITEM: ATOMS id type x y z\n1 1 0.002 0.002 0.002\n"
                                             "2 1 0.006 0.006 0.006\n"}, ["pack", "{d}/n.dump"], "radius"),
    ("dump-negative-radius", {"n.dump": DUMP_HEAD + "ITEM: ATOMS id type x y z radius\n1 1 0.002 0.002 0.002 -1e-3\n"
                                                    "2 1 0.006 0.006 0.006 1e-3\n"}, ["pack", "{d}/n.dump"], "radii"),
    ("dump-missing", {}, ["pack", "{d}/none.dump"], "does not exist"),
    ("dump-coincident-centres", {"c.dump": DUMP_HEAD + "ITEM: ATOMS id type x y z radius\n1 1 0.005 0.005 0.005 0.001\n"
                                                      "2 1 0.005 0.005 0.005 0.001\n"},
     ["rve", "{d}/c.dump", "--stress", "1e5"], "share a centre"),
    # ---- scenes through run/check
    ("run-missing-scene", {}, ["run", "{d}/none.toml"], "does not exist"),
    ("run-not-toml", {"s.toml": "kind = \n"}, ["run", "{d}/s.toml"], "not valid TOML"),
    ("run-binary-scene", {"s.toml": b"\xff\xfe\x00"}, ["run", "{d}/s.toml"], "not a UTF-8 text file"),
    ("check-unknown-kind", {"s.toml": 'kind = "pak"\n'}, ["scene", "check", "{d}/s.toml"], "did you mean 'pack'"),
    ("new-unknown-kind", {}, ["scene", "new", "bedd"], "did you mean 'bed'"),
    # ---- sweeps
    ("sweep-no-table", {"s.toml": 'kind = "sweep"\n'}, ["sweep", "{d}/s.toml", "--out", "{d}/o"], "[sweep]"),
    ("sweep-other-kind", {"s.toml": 'kind = "pack"\n'}, ["sweep", "{d}/s.toml", "--out", "{d}/o"], "not a sweep"),
    ("sweep-workers-0", {"s.toml": '[sweep]\npoint = "synthetic"\n'},
     ["sweep", "{d}/s.toml", "--out", "{d}/o", "--workers", "0"], "workers must be >= 1"),
    ("sweep-bad-stress", {"s.toml": '[sweep]\npoint = "synthetic"\nstress = [-1.0]\n'},
     ["sweep", "{d}/s.toml", "--out", "{d}/o"], "stress"),
    ("sweep-effects-twice", {"s.toml": '[sweep]\nmechanics_effects = ["friction"]\n'},
     ["sweep", "{d}/s.toml", "--out", "{d}/o"], "list the effects once"),
    # ---- tables
    ("table-missing", {}, ["table", "show", "{d}/none.h5"], "does not exist"),
    ("table-not-hdf5", {"t.h5": "not hdf5"}, ["table", "show", "{d}/t.h5"], "not an HDF5 file"),
    ("table-dir-without-table", {"dir/x": "x"}, ["table", "show", "{d}/dir"], "does not exist"),
    # ---- laws
    ("law-missing", {}, ["law", "show", "{d}/none.json"], "does not exist"),
    ("law-not-json", {"l.json": "{"}, ["law", "show", "{d}/l.json"], "not valid JSON"),
    ("law-no-form", {"l.json": "{}"}, ["law", "show", "{d}/l.json"], "no 'form' key"),
    ("law-unknown-form", {"l.json": '{"form": "cubic"}'}, ["law", "show", "{d}/l.json"], "unknown law form"),
    ("law-eval-negative-stress", {"l.json": json.dumps({"form": "constant", "k": 1.0})},
     ["law", "eval", "{d}/l.json", "--stress=-1", "--porosity", "0.4"], "--stress values must be"),
    ("law-eval-porosity-1.5", {"l.json": json.dumps({"form": "constant", "k": 1.0})},
     ["law", "eval", "{d}/l.json", "--stress", "1e5", "--porosity", "1.5"], "--porosity values must be in (0, 1)"),
    ("law-eval-words", {"l.json": json.dumps({"form": "constant", "k": 1.0})},
     ["law", "eval", "{d}/l.json", "--stress", "lots", "--porosity", "0.4"], "must be numbers"),
    ("law-fit-missing-table", {}, ["law", "fit", "{d}/none.h5", "--form", "power", "--out", "{d}/l.json"],
     "does not exist"),
    # ---- beds and meshes
    ("bed-missing", {}, ["bed", "{d}/none.toml"], "does not exist"),
    ("bed-unknown-table", {"b.toml": GOOD_BED + "[geometri]\n"}, ["bed", "{d}/b.toml"], "did you mean 'geometry'"),
    ("bed-negative-mesh-size", {"b.toml": GOOD_BED}, ["bed", "{d}/b.toml", "--mesh-size=-1"], "--mesh-size"),
    ("bed-transient-without-time", {"b.toml": GOOD_BED}, ["bed", "{d}/b.toml", "--transient"], "[time]"),
    ("bed-mesh-file-missing", {"b.toml": GOOD_BED.replace('kind = "interval"', 'kind = "file"\npath = "none.msh"')},
     ["bed", "{d}/b.toml"], "none.msh"),
    ("bed-law-file-missing", {"b.toml": GOOD_BED.replace('{ form = "constant", k = 1.0 }', '"none.json"')},
     ["bed", "{d}/b.toml"], "does not exist"),
    ("bed-unsafe-expression", {"b.toml": GOOD_BED + "[source]\nexpression = \"(lambda: 1)()\"\n"},
     ["bed", "{d}/b.toml"], "not an allowed function"),
    # ---- comparisons (kind = "compare": the reference bed vs the multiscale chain)
    ("compare-vertical-without-lid", {"c.toml": COMPARE + '[compare]\nheating = "vertical"\n'},
     ["compare", "{d}/c.toml", "--cache-dir", "{d}/cache"], "needs a lid"),
    ("compare-old-spec", {"c.toml": COMPARE + "[packing]\nn = 800\n"},
     ["compare", "{d}/c.toml", "--cache-dir", "{d}/cache"], "[packing]"),
    ("compare-bad-sweep-key", {"c.toml": COMPARE + "[compare.sweep]\nreplicate = 2\n"},
     ["compare", "{d}/c.toml", "--cache-dir", "{d}/cache"], "did you mean 'replicates'"),
]


def _write(d, files):
    for name, text in files.items():
        p = d / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text)


def test_the_table_is_large_enough():
    assert len(CASES) >= 60


@pytest.mark.parametrize("files, argv, fragment", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_leaves_no_file(tmp_path, monkeypatch, capsys, files, argv, fragment):
    _write(tmp_path, files)
    monkeypatch.chdir(tmp_path)
    before = {p for p in tmp_path.rglob("*")}
    code = main([a.replace("{d}", str(tmp_path)) for a in argv])
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert code == 2, (code, out.err)
    assert lines and lines[-1].startswith("granetc") and "error" in lines[-1], out.err
    assert "Traceback" not in out.err
    assert len([ln for ln in lines if "error" in ln]) == 1 and not lines[-1].endswith(":"), out.err
    assert fragment in lines[-1], lines[-1]
    assert {p for p in tmp_path.rglob("*")} == before, "a refused input left files behind"
