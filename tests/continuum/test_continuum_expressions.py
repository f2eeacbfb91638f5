"""Scene expressions are parsed against a whitelist and evaluated without Python eval: no code runs, nothing hangs."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from continuum.expressions import FUNCTIONS, parse_expression
from continuum.fields import evaluate_expression

X = np.array([[1.0, 0.5], [2.0, 0.0], [3.0, -1.0]])


def test_arithmetic_functions_and_where_agree_with_numpy():
    v = evaluate_expression("x + 2*y + z**2 + r - 3 % 2 + 7 // 2", X)
    r = np.hypot(X[0], X[1])
    np.testing.assert_allclose(v, X[0] + 2 * X[1] + X[2] ** 2 + r - 1 + 3, rtol=1e-15)
    v = evaluate_expression("where(x > 0.75, exp(-x) * sin(pi * y), maximum(z, 0) + e)", X)
    np.testing.assert_allclose(v, [math.exp(-1.0) * math.sin(2 * math.pi), 0.0 + math.e], rtol=1e-12, atol=1e-15)
    assert evaluate_expression("1e4 * (1 + 0.5 * t)", X, t=2.0).tolist() == [2e4, 2e4]
    assert evaluate_expression("where(0 < x < 0.75, 1, 0)", X).tolist() == [0.0, 1.0]


SANDBOX_ESCAPES = [
    "(lambda: ().__class__.__base__.__subclasses__())()",
    "().__class__.__base__.__subclasses__()",
    "__import__('os').getcwd()",
    "[c for c in ().__class__.__base__.__subclasses__()]",
    "exp.__globals__",
    "getattr(x, 'shape')",
    "x.__class__",
    "x[0]",
    "open('/etc/passwd')",
    "sin(x=1)",
    "sin(*[x])",
    "'a' * 3",
    "True + x",
    "(x := 3)",
    "x if y else z",
    "not x",
    "x and y",
    "{1: 2}",
    "eval('1')",
    "exec('1')",
    "globals()",
    "sin",
    "sin(x, y)",
]


@pytest.mark.parametrize("text", SANDBOX_ESCAPES)
def test_anything_outside_the_whitelist_is_a_one_line_error(text):
    with pytest.raises(ValueError) as exc:
        evaluate_expression(text, X)
    assert "\n" not in str(exc.value)


def test_huge_powers_do_not_hang_and_sizes_are_bounded():
    t0 = time.perf_counter()
    v = evaluate_expression("9**9**9", X)
    assert time.perf_counter() - t0 < 1.0 and np.all(np.isinf(v))
    for text in ("1+" * 1000 + "1", "sin(" * 100 + "x" + ")" * 100, "x" * 5000):
        with pytest.raises(ValueError):
            parse_expression(text)


NAMES = st.sampled_from(["x", "y", "z", "r", "t", "pi", "e", "1", "2.5", "0"])


@st.composite
def formulas(draw, depth=3):
    if depth == 0 or draw(st.booleans()):
        return draw(NAMES)
    kind = draw(st.sampled_from(["bin", "un", "call"]))
    if kind == "bin":
        op = draw(st.sampled_from(["+", "-", "*", "/", "**", "%", "//", "<", ">="]))
        return f"({draw(formulas(depth - 1))} {op} {draw(formulas(depth - 1))})"
    if kind == "un":
        return f"-({draw(formulas(depth - 1))})"
    name = draw(st.sampled_from(sorted(FUNCTIONS)))
    n = FUNCTIONS[name][1]
    return f"{name}(" + ", ".join(draw(formulas(depth - 1)) for _ in range(n)) + ")"


@settings(max_examples=200, deadline=None)
@given(formulas())
def test_whitelisted_formulas_evaluate_to_float_arrays(text):
    v = evaluate_expression(text, X, t=1.5)
    assert v.shape == (2,) and v.dtype == np.float64


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=60))
def test_arbitrary_text_gives_a_value_or_a_clean_error(text):
    try:
        v = evaluate_expression(text, X)
    except ValueError as exc:
        assert "\n" not in str(exc)
    else:
        assert v.shape == (2,)
