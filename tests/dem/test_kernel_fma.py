"""Issue 12, round 9: the contact arithmetic of the step kernels uses explicit fused multiply-adds.

``dem.kernels._fma`` is an ``llvm.fma`` intrinsic (one rounding of a b + c), written out in ``_contact`` and
the pair distance; the kernels are compiled without ``fastmath``, so nothing else is fused and the serial and
parallel variants round alike (tests/dem/test_kernels.py checks their bit identity).
"""
import json
import os
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
from numba import njit

from dem.kernels import _fma, fma_is_native

ROOT = Path(__file__).resolve().parents[2]


@njit(cache=False)
def _fma_array(a, b, c):  # pragma: no cover - jitted
    out = np.empty_like(a)
    for i in range(a.size):
        out[i] = _fma(a[i], b[i], c[i])
    return out


def test_fma_rounds_once():
    """(1 + 2^-30)(1 - 2^-30) - 1 = -2^-60 exactly: one rounding keeps it, a product rounded first gives 0. On
    random operands the result is the exact a b + c correctly rounded (Fraction arithmetic), on an FMA CPU and on
    libm's fallback alike."""
    e = 2.0 ** -30
    assert _fma_array(np.array([1 + e]), np.array([1 - e]), np.array([-1.0]))[0] == -(2.0 ** -60)
    assert (1 + e) * (1 - e) - 1.0 == 0.0  # the unfused expression loses it
    rng = np.random.default_rng(3)
    a, b, c = (rng.normal(0.0, 1.0, 2000) * 10.0 ** rng.integers(-8, 8, 2000) for _ in range(3))
    got = _fma_array(a, b, c)
    exact = np.array([float(Fraction(x) * Fraction(y) + Fraction(z)) for x, y, z in zip(a, b, c)])
    assert np.array_equal(got, exact)
    assert not np.array_equal(got, a * b + c)  # some of them differ from the twice-rounded value


_COMPILE = r"""
import json, re, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
from dem import get_material
from dem_test_helpers import engine
from dem.kernels import fma_is_native

rng = np.random.default_rng(5)
pos, rad = rng.random((60, 3)) * 5e-3 - 2.5e-3, rng.uniform(0.8e-3, 1.2e-3, 60)
eng = engine(pos, rad, (get_material("zhang2011"),), effects=("friction", "gravity"), box=3.2e-3)
eng.run_steps(2)
adv = eng.advance
assert adv.targetoptions.get("parallel", False) is False
assert sum(adv.stats.cache_misses.values()) == 1  # a fresh compile: inspectable (cached code is not)
sig = adv.signatures[0]
ir, asm = adv.inspect_llvm(sig), adv.inspect_asm(sig)
print(json.dumps({"law": eng.advance.__qualname__,
                  # fused lanes: scalar calls, and the SLP vectoriser's pairs (x and y of a vector) as two
                  "ir_fma": sum(int(w or 1) for w in re.findall(r"call [^\n]*@llvm\.fma\.(?:v(\d+))?f64", ir)),
                  "asm_vfmadd": len(re.findall(r"\bv?fn?m(?:add|sub)\d*[sp]d\b", asm)),
                  "asm_libm_fma": len(re.findall(r"\bfma\b", asm)), "native": fma_is_native()}))
"""


def test_the_compiled_kernel_contains_fused_multiply_adds(tmp_path):
    """A fresh compile (cached code cannot be inspected) of the serial Hertz kernel with friction: its LLVM IR
    calls ``llvm.fma`` at every written-out ``_fma`` of ``_contact`` (inlined twice: the pair loop and the
    wall loop; 34 in the friction path) and of the pair distance (2): 70 fused lanes (measured, Numba 0.56 /
    LLVM 11: 34 scalar calls and 18 ``v2f64`` ones, which the SLP vectoriser made of x/y pairs), and its machine
    code has FMA instructions where the CPU has them (52 here), else calls of libm's ``fma``
    (``fma_is_native()`` False)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
               NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    r = subprocess.run([sys.executable, "-c", _COMPILE, str(Path(__file__).parent)], env=env, capture_output=True,
                       text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["ir_fma"] >= 2 * 34 + 2, got
    assert got["native"] == fma_is_native()
    if got["native"]:
        assert got["asm_vfmadd"] >= 34 and got["asm_libm_fma"] == 0, got
    else:  # the libm function's address is loaded once per block of calls (7 loads here with NUMBA_CPU_NAME=generic)
        assert got["asm_libm_fma"] >= 1 and got["asm_vfmadd"] == 0, got


def test_fma_is_native_follows_the_numba_target():
    """A portable target without FMA (NUMBA_CPU_NAME=generic) gets the libm call; the answer is a bool. (The
    trajectories are the same bit for bit: a 300-step run of 60 spheres with friction, damping and walls gave
    equal positions, velocities, spins, springs and pair forces natively and with NUMBA_CPU_NAME=generic,
    benchmarks/results/r9_fma9/native_vs_generic.log; too slow to compile twice in the default suite.)"""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
               NUMBA_CPU_NAME="generic")
    r = subprocess.run([sys.executable, "-c", "from dem.kernels import fma_is_native; print(fma_is_native())"],
                       env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.strip().splitlines()[-1] == "False"
    assert isinstance(fma_is_native(), bool)
