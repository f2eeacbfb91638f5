"""Issue 12: every make_advance variant has its own Numba on-disk cache entry.

Numba 0.56 keys a cached function by qualname + source line (the index file) and, inside the index, by
signature, bytecode and the pickled closure cells -- not by the ``parallel`` target option. Before the fix
the serial and the parallel kernel shared one entry, so after a small (serial) run a later threaded run
silently loaded the serial code.
"""
import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from numba import types

from dem.contact import CONTACT_MODELS
from dem.kernels import make_advance

ROOT = Path(__file__).resolve().parents[2]
VARIANTS = [(law, *flags) for law in CONTACT_MODELS for flags in itertools.product((False, True), repeat=4)]

_KEYS = r"""
import hashlib, itertools, json
from numba import types
from dem.contact import CONTACT_MODELS
from dem.kernels import make_advance
out = {}
for law in CONTACT_MODELS:
    for flags in itertools.product((False, True), repeat=4):
        d = make_advance(law, *flags)
        key = d._cache._index_key((types.int64,), d.targetctx.codegen())
        out[repr((law, flags))] = [d._cache._cache_file._index_name, hashlib.sha256(repr(key).encode()).hexdigest()]
print(json.dumps(out))
"""


def _cache_identity(d):
    """(index file name, index key) under which Numba stores the dispatcher's code (private Numba API)."""
    return d._cache._cache_file._index_name, repr(d._cache._index_key((types.int64,), d.targetctx.codegen()))


def _run(script, *args, cache_dir=None):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = str(cache_dir)
    r = subprocess.run([sys.executable, "-c", script, *args], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_every_variant_has_its_own_index_file_and_key():
    ids = [_cache_identity(make_advance(*v)) for v in VARIANTS]
    assert len({name for name, _ in ids}) == len(VARIANTS)
    assert len({key for _, key in ids}) == len(VARIANTS)  # distinct even if two qualnames ever coincided


def test_cache_keys_are_the_same_in_every_process():
    """No per-process content (a pickled dispatcher's uuid) in the key: otherwise nothing is ever a cache hit."""
    a = _run(_KEYS)
    assert a == _run(_KEYS)
    assert len({tuple(v) for v in a.values()}) == len(VARIANTS)


def test_every_variant_is_compiled_with_the_kernel_options():
    """error_model="numpy" (no zero check per division) and no fastmath flag that changes the rounding: with
    "contract" and "arcp" the serial (scatter) and parallel (gather) kernels were rounded differently (FMA and
    reciprocals are chosen per code shape) and their trajectories differed in the last bits."""
    from dem.kernels import KERNEL_OPTIONS

    assert KERNEL_OPTIONS["error_model"] == "numpy"
    assert not {"reassoc", "nnan", "ninf", "fast", "contract", "arcp"} & set(KERNEL_OPTIONS["fastmath"])
    for v in VARIANTS:
        opts = make_advance(*v).targetoptions
        assert opts["error_model"] == "numpy" and set(opts["fastmath"]) == set(KERNEL_OPTIONS["fastmath"]), v


def test_make_advance_rejects_an_unknown_law_listing_the_valid_ones():
    with pytest.raises(ValueError, match="hertzian.*valid: hertz, linear"):
        make_advance("hertzian", True, False, False)


_COMPILE = r"""
import json, sys
import numpy as np
from dem.kernels import make_advance

def sample_args():
    f = lambda *s: np.zeros(s)
    i = lambda *v: np.array(v, np.int64)
    pos = np.array([[0.0, 0.0, -0.0095], [0.0, 0.0, -0.0075]])
    rad = np.full(2, 1e-3)
    mass = np.full(2, 1e-5)
    ptab = np.array([[[1e9, 4e8, 0.1, 0.5, 0.0]]])
    return (2, 1e-7, pos, f(2, 3), f(2, 3), f(2, 3), f(2, 3), rad, mass, 1.0 / (0.4 * mass * rad ** 2), i(0, 0),
            ptab, ptab[0].copy(), i(0, 1, 1), i(1), f(1, 3), f(1, 3), f(1, 3), f(1, 3), f(1), f(1), i(0, 1, 2), i(0, -1),
            i(0, 1, 1), i(4), f(1, 3), f(1, 3), f(1), f(1),
            np.array([-0.01, 0.01, -0.01, 0.01, -0.01, 0.01]), f(6), np.ones(6), np.full(6, 2, np.int64), f(3), f(6),
            np.full(3, -0.01), np.full(3, 0.02), np.zeros(3, np.bool_), f(3), 1.0, 0.0, 0.0, 1.0, pos.copy(),
            np.array([-0.01, 0.01, -0.01, 0.01, -0.01, 0.01]), 1e-6,
            np.zeros(3, np.int64), f(3), np.ones(3), f(3), 1.0, np.full(3, 0.02), 1.0)

out = {}
for p in sys.argv[1].split(","):
    adv = make_advance("linear", False, False, False, parallel=p == "parallel")
    args = sample_args()
    adv(*args)
    assert args[27][0] > 0.0  # the wall contact is loaded
    lib = adv.overloads[adv.signatures[0]].library
    fresh = sum(adv.stats.cache_misses.values()) > 0
    out[p] = {"hits": sum(adv.stats.cache_hits.values()), "misses": sum(adv.stats.cache_misses.values()),
              "gufunc": (b"__gufunc__" in lib._get_compiled_object()) if fresh else None,
              "index": adv._cache._cache_file._index_name}
print(json.dumps(out))
"""


def test_parallel_kernel_is_not_loaded_from_the_serial_cache_entry(tmp_path):
    """Fresh cache: compile the serial kernel; a new process asking for the parallel one must compile it (not hit
    the serial entry) and get threaded code; a third process then loads each from its own entry."""
    cache = tmp_path / "numba-cache"
    first = _run(_COMPILE, "serial", cache_dir=cache)["serial"]
    assert first["misses"] == 1 and first["hits"] == 0 and first["gufunc"] is False
    second = _run(_COMPILE, "parallel", cache_dir=cache)["parallel"]
    assert second["hits"] == 0 and second["misses"] == 1, "the parallel kernel came from the serial cache entry"
    assert second["gufunc"] is True
    third = _run(_COMPILE, "serial,parallel", cache_dir=cache)
    assert third["serial"]["hits"] == 1 and third["parallel"]["hits"] == 1
    assert third["serial"]["index"] != third["parallel"]["index"]
    data = {p: [f.read_bytes() for f in cache.rglob(third[p]["index"][:-4] + ".*.nbc")] for p in third}
    assert len(data["serial"]) == 1 and len(data["parallel"]) == 1
    assert b"__gufunc__" not in data["serial"][0] and b"__gufunc__" in data["parallel"][0]
