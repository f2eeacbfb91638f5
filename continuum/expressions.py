"""User expressions of a bed scene (source, stress, porosity fields), parsed and evaluated without Python ``eval``.

An expression is parsed with :mod:`ast` and checked against a whitelist: numbers, the variables
``x, y, z`` (m), ``r`` (m, distance from the tube axis) and ``t`` (s), the constants ``pi`` and ``e``,
``+ - * / // % **``, unary ``+ -``, comparisons (1.0 or 0.0, for ``where``) and calls of the functions in
:data:`FUNCTIONS`. The checked tree is then evaluated node by node on NumPy float64 arrays: nothing
is compiled or executed as Python, attribute access, subscripts, lambdas, comprehensions and keyword
arguments do not parse, and every number is a float64, so ``9**9**9`` is ``inf`` at once instead of a
Python big-integer computation that never ends. Sizes are bounded (text length, node count, depth).
"""
from __future__ import annotations

import ast
import math
import operator
from typing import Any, Callable, Mapping

import numpy as np

__all__ = ["FUNCTIONS", "CONSTANTS", "VARIABLES", "Expression", "parse_expression"]

#: function name -> (numpy function, number of arguments)
FUNCTIONS: dict[str, tuple[Callable[..., Any], int]] = {
    "sin": (np.sin, 1), "cos": (np.cos, 1), "tan": (np.tan, 1), "exp": (np.exp, 1), "log": (np.log, 1),
    "sqrt": (np.sqrt, 1), "tanh": (np.tanh, 1), "arctan": (np.arctan, 1), "arctan2": (np.arctan2, 2),
    "abs": (np.abs, 1), "minimum": (np.minimum, 2), "maximum": (np.maximum, 2), "where": (np.where, 3),
    "heaviside": (np.heaviside, 2), "sinh": (np.sinh, 1), "cosh": (np.cosh, 1),
}
CONSTANTS: dict[str, float] = {"pi": math.pi, "e": math.e}
VARIABLES = ("x", "y", "z", "r", "t")

MAX_LENGTH = 2000
MAX_NODES = 400
MAX_DEPTH = 40

_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod, ast.Pow: operator.pow}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_COMPARE = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
            ast.Eq: operator.eq, ast.NotEq: operator.ne}


def _allowed_names() -> str:
    return ", ".join([*VARIABLES, *CONSTANTS, *FUNCTIONS])


class Expression:
    """A checked expression; call it with the variables (arrays or numbers) to get float64 values."""

    def __init__(self, text: str, tree: ast.Expression) -> None:
        self.text = text
        self._tree = tree

    def __call__(self, env: Mapping[str, Any]) -> np.ndarray:
        with np.errstate(all="ignore"):
            return np.asarray(self._eval(self._tree.body, env), dtype=np.float64)

    def _eval(self, node: ast.AST, env: Mapping[str, Any]) -> Any:
        if isinstance(node, ast.Constant):
            return np.float64(node.value)
        if isinstance(node, ast.Name):
            if node.id in CONSTANTS:
                return np.float64(CONSTANTS[node.id])
            return np.asarray(env[node.id], dtype=np.float64)
        if isinstance(node, ast.BinOp):
            return _BINARY[type(node.op)](self._eval(node.left, env), self._eval(node.right, env))
        if isinstance(node, ast.UnaryOp):
            return _UNARY[type(node.op)](self._eval(node.operand, env))
        if isinstance(node, ast.Compare):
            left = self._eval(node.left, env)
            out = None
            for op, comp in zip(node.ops, node.comparators):
                right = self._eval(comp, env)
                term = _COMPARE[type(op)](left, right)
                out = term if out is None else np.logical_and(out, term)
                left = right
            return np.asarray(out, dtype=np.float64)  # 1.0 / 0.0, so arithmetic on it stays numeric
        if isinstance(node, ast.Call):
            fn, _ = FUNCTIONS[node.func.id]  # type: ignore[attr-defined]
            return fn(*(self._eval(a, env) for a in node.args))
        raise AssertionError(f"unchecked node {type(node).__name__}")  # parse_expression admits none


def _check(node: ast.AST, text: str, depth: int, count: list[int]) -> None:
    count[0] += 1
    if count[0] > MAX_NODES or depth > MAX_DEPTH:
        raise ValueError(f"expression {text!r} is too large (more than {MAX_NODES} terms or {MAX_DEPTH} levels)")
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise ValueError(f"expression {text!r}: only numbers are allowed as constants, got {node.value!r}")
        v = node.value
        if (isinstance(v, int) and abs(v) > 1e300) or (isinstance(v, float) and not math.isfinite(v)):
            raise ValueError(f"expression {text!r}: number {node.value!r} is not finite")
        return
    if isinstance(node, ast.Name):
        if node.id not in VARIABLES and node.id not in CONSTANTS:
            raise ValueError(f"expression {text!r} uses unknown name {node.id!r}; allowed: {_allowed_names()}")
        return
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        _check(node.left, text, depth + 1, count)
        _check(node.right, text, depth + 1, count)
        return
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        _check(node.operand, text, depth + 1, count)
        return
    if isinstance(node, ast.Compare) and all(type(op) in _COMPARE for op in node.ops):
        for child in (node.left, *node.comparators):
            _check(child, text, depth + 1, count)
        return
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
            raise ValueError(f"expression {text!r} calls {name!r}, which is not an allowed function; "
                             f"allowed: {', '.join(FUNCTIONS)}")
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise ValueError(f"expression {text!r}: functions take plain positional arguments")
        n = FUNCTIONS[node.func.id][1]
        if len(node.args) != n:
            raise ValueError(f"expression {text!r}: {node.func.id} takes {n} argument(s), got {len(node.args)}")
        for a in node.args:
            _check(a, text, depth + 1, count)
        return
    raise ValueError(f"expression {text!r}: {type(node).__name__} is not allowed (numbers, {_allowed_names()}, "
                     "arithmetic and comparisons only)")


def parse_expression(text: Any) -> Expression:
    """Parse and check ``text``; raises ValueError (one line) for anything outside the whitelist."""
    if not isinstance(text, str):
        raise ValueError(f"an expression must be a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ValueError(f"expression is too long ({len(text)} characters, at most {MAX_LENGTH})")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError) as exc:
        raise ValueError(f"expression {text!r} is not a valid formula: {exc.msg if isinstance(exc, SyntaxError) else exc}") \
            from None
    except RecursionError:
        raise ValueError(f"expression {text[:40]!r}... is nested too deeply") from None
    _check(tree.body, text, 0, [0])
    return Expression(text, tree)
