"""Derived models as plain data: expression trees ↔ JSON-able node tables, and back.

What a shared cache (Redis, app/web/cache.py) keeps of a :class:`DerivedModel`: its arm (as
the arm file's JSON), its mode and its functions D_ij (Eq. 2), D_ijk (Eq. 3) and D_i (Eq. 4)
as expression trees — never pickled symengine or sympy objects, which another version (or a
hostile writer) could turn into code on load. Decoding builds every expression with
symengine's constructors (``Symbol``, ``Integer``, ``Add``, ...): no text is parsed, nothing
is evaluated (no eval, sympify or parse_expr).

The node types are those the derivation produces (canonical polynomials in S_i, C_i, d_i and
the parameter symbols, docs/notation.md): Add, Mul, Pow, Symbol, Integer, Rational, Float
(RealDouble), and sin/cos; anything else is refused (TypeError naming it). Shared
subexpressions are written once: a model is a table of nodes, each naming its arguments by
their index in the table, which must be smaller than its own (so a table is a DAG and decodes
in one pass; a cycle cannot be written). The table form of ``x·y + 2·x·y·z``::

    [["s", "x"], ["s", "y"], ["*", 0, 1], ["i", 2], ["s", "z"], ["*", 3, 0, 1, 4], ["+", 2, 5]]
"""

from __future__ import annotations

import json
import math
import zlib
from collections.abc import Iterable, Mapping
from typing import Any

import symengine as se

from app.dynamics.arm import arm_from_data
from app.dynamics.model import DerivedModel
from app.dynamics.parameters import arm_parameters

FORMAT = "termscope-model"
VERSION = 1
MAX_NODES = 5_000_000
"""Nodes in one model's table at most (iiwa7 symbolic has 17 293): a bound on decoding work."""
MAX_NAME = 64
"""Characters of a symbol's name at most (ours are like ``Ixx3`` or ``qdd7``)."""

Node = list[Any]


class ExpressionEncoder:
    """Writes expressions into one node table, each distinct subexpression once."""

    def __init__(self) -> None:
        self.nodes: list[Node] = []
        self._index: dict[se.Basic, int] = {}

    def add(self, expr: se.Basic) -> int:
        """The index of ``expr``'s node (written with its arguments first, if new)."""
        found = self._index.get(expr)
        if found is not None:
            return found
        # iterative post-order: deep products must not hit Python's recursion limit
        stack: list[tuple[se.Basic, bool]] = [(expr, False)]
        while stack:
            node, expanded = stack.pop()
            if node in self._index:
                continue
            args = node.args
            if args and not expanded:
                stack.append((node, True))
                stack.extend((arg, False) for arg in args if arg not in self._index)
                continue
            self._index[node] = len(self.nodes)
            self.nodes.append(_node(node, [self._index[arg] for arg in args]))
        return self._index[expr]


def _node(expr: se.Basic, args: list[int]) -> Node:
    """One table row of ``expr`` whose arguments are at ``args``."""
    if isinstance(expr, se.Dummy):
        raise TypeError("expression node Dummy: not produced by the derivation")
    if isinstance(expr, se.Symbol):
        return ["s", expr.name]
    if isinstance(expr, se.Integer):  # before Rational: symengine's Integer is a Rational
        return ["i", int(expr)]
    if isinstance(expr, se.Rational):
        return ["r", int(expr.p), int(expr.q)]
    if isinstance(expr, se.RealDouble):
        return ["f", float(expr)]
    if isinstance(expr, se.Add):
        return ["+", *args]
    if isinstance(expr, se.Mul):
        return ["*", *args]
    if isinstance(expr, se.Pow):
        return ["^", *args]
    if isinstance(expr, se.sin):
        return ["sin", *args]
    if isinstance(expr, se.cos):
        return ["cos", *args]
    raise TypeError(f"expression node {type(expr).__name__}: not produced by the derivation "
                    "(Add, Mul, Pow, Symbol, Integer, Rational, Float, sin, cos)")


_ARITY = {"+": (2, None), "*": (2, None), "^": (2, 2), "sin": (1, 1), "cos": (1, 1)}
_BUILD = {"+": lambda a: se.Add(*a), "*": lambda a: se.Mul(*a), "^": lambda a: se.Pow(*a),
          "sin": lambda a: se.sin(a[0]), "cos": lambda a: se.cos(a[0])}


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def decode_nodes(nodes: Any) -> list[se.Basic]:
    """The expressions of a node table, built with constructors; ValueError naming the first
    bad node (an unknown tag, a forward or out-of-range index, a value of the wrong type)."""
    if not isinstance(nodes, list):
        raise ValueError("nodes: expected a list")
    if len(nodes) > MAX_NODES:
        raise ValueError(f"nodes: {len(nodes)} nodes, at most {MAX_NODES}")
    built: list[se.Basic] = []
    for position, node in enumerate(nodes):
        if not (isinstance(node, list) and node and isinstance(node[0], str)):
            raise ValueError(f"nodes[{position}]: expected [tag, ...]")
        tag, rest = node[0], node[1:]
        if tag == "s":
            if not (len(rest) == 1 and isinstance(rest[0], str) and 0 < len(rest[0]) <= MAX_NAME):
                raise ValueError(f"nodes[{position}]: a symbol needs a name of 1–{MAX_NAME} "
                                 "characters")
            built.append(se.Symbol(rest[0]))
        elif tag == "i":
            if not (len(rest) == 1 and _is_int(rest[0])):
                raise ValueError(f"nodes[{position}]: an integer needs one int")
            built.append(se.Integer(rest[0]))
        elif tag == "r":
            if not (len(rest) == 2 and _is_int(rest[0]) and _is_int(rest[1]) and rest[1] > 1
                    and math.gcd(rest[0], rest[1]) == 1):
                raise ValueError(f"nodes[{position}]: a rational needs p, q > 1 in lowest terms")
            built.append(se.Rational(rest[0], rest[1]))
        elif tag == "f":
            if not (len(rest) == 1 and isinstance(rest[0], float) and math.isfinite(rest[0])):
                raise ValueError(f"nodes[{position}]: a float needs one finite float")
            built.append(se.RealDouble(rest[0]))
        elif tag in _ARITY:
            least, most = _ARITY[tag]
            if len(rest) < least or (most is not None and len(rest) > most):
                raise ValueError(f"nodes[{position}]: {tag!r} takes "
                                 f"{least if most == least else f'{least} or more'} arguments")
            if not all(_is_int(i) and 0 <= i < position for i in rest):
                raise ValueError(f"nodes[{position}]: arguments must be indices of earlier "
                                 "nodes")
            built.append(_BUILD[tag]([built[i] for i in rest]))
        else:
            raise ValueError(f"nodes[{position}]: unknown node {tag!r}")
    return built


def encode_expressions(exprs: Iterable[se.Basic]) -> tuple[list[Node], list[int]]:
    """The node table of ``exprs`` and each one's index in it."""
    encoder = ExpressionEncoder()
    return encoder.nodes, [encoder.add(_basic(expr)) for expr in exprs]


def _basic(expr: Any) -> se.Basic:
    """A symengine expression; a Python int or float as its symengine number."""
    if isinstance(expr, se.Basic):
        return expr
    if _is_int(expr):
        return se.Integer(expr)
    if isinstance(expr, float):
        return se.RealDouble(expr)
    raise TypeError(f"expression of type {type(expr).__name__}: expected a symengine one")


def decode_expressions(nodes: Any, roots: Any) -> list[se.Basic]:
    """The expressions at ``roots`` of the node table ``nodes``."""
    built = decode_nodes(nodes)
    if not (isinstance(roots, list) and all(_is_int(i) and 0 <= i < len(built) for i in roots)):
        raise ValueError("roots: expected indices of nodes")
    return [built[i] for i in roots]


def model_to_data(model: DerivedModel) -> dict[str, Any]:
    """A JSON-able dict of ``model``: its arm, mode, timings and functions (a node table)."""
    keys_ij, keys_ijk, keys_i = list(model.D_ij), list(model.D_ijk), list(model.D_i)
    nodes, roots = encode_expressions([*(model.D_ij[k] for k in keys_ij),
                                       *(model.D_ijk[k] for k in keys_ijk),
                                       *(model.D_i[k] for k in keys_i)])
    a, b = len(keys_ij), len(keys_ij) + len(keys_ijk)
    return {"format": FORMAT, "version": VERSION, "arm": model.arm.model_dump(mode="json"),
            "mode": model.mode, "seconds": model.seconds, "timings": dict(model.timings),
            "exact": model.exact, "nodes": nodes,
            "D_ij": [[*k, r] for k, r in zip(keys_ij, roots[:a])],
            "D_ijk": [[*k, r] for k, r in zip(keys_ijk, roots[a:b])],
            "D_i": [[k, r] for k, r in zip(keys_i, roots[b:])]}


def _functions(data: Mapping[str, Any], name: str, arity: int, built: list[se.Basic]
               ) -> dict[Any, se.Basic]:
    rows = data.get(name)
    if not isinstance(rows, list):
        raise ValueError(f"{name}: expected a list")
    found: dict[Any, se.Basic] = {}
    for row in rows:
        if not (isinstance(row, list) and len(row) == arity + 1 and all(map(_is_int, row))
                and 0 <= row[-1] < len(built)):
            raise ValueError(f"{name}: expected rows of {arity} indices and a node")
        found[row[0] if arity == 1 else tuple(row[:arity])] = built[row[-1]]
    return found


def model_from_data(data: Any) -> DerivedModel:
    """The :class:`DerivedModel` of :func:`model_to_data`'s dict: the arm validated by its
    schema, the parameter table rebuilt from it, the functions built from the node table.
    ValueError (or the arm's FieldError) naming what is wrong."""
    if not (isinstance(data, Mapping) and data.get("format") == FORMAT):
        raise ValueError(f"not a {FORMAT} document")
    if data.get("version") != VERSION:
        raise ValueError(f"{FORMAT} version {data.get('version')!r}: this code reads {VERSION}")
    mode = data.get("mode")
    if mode not in ("symbolic", "numeric"):
        raise ValueError("mode: expected symbolic or numeric")
    arm = arm_from_data(data.get("arm"))
    built = decode_nodes(data.get("nodes"))
    D_ij = _functions(data, "D_ij", 2, built)
    D_ijk = _functions(data, "D_ijk", 3, built)
    D_i = _functions(data, "D_i", 1, built)
    n = arm.n
    if (set(D_ij) != {(i, j) for i in range(1, n + 1) for j in range(i, n + 1)}
            or set(D_ijk) != {(i, j, k) for i in range(1, n + 1) for j in range(1, n + 1)
                              for k in range(j, n + 1)}
            or set(D_i) != set(range(1, n + 1))):
        raise ValueError(f"functions: not those of a {n}-joint arm")
    timings = data.get("timings", {})
    seconds = data.get("seconds", 0.0)
    if not (isinstance(timings, dict) and all(isinstance(v, int | float) for v in
                                               timings.values())
            and isinstance(seconds, int | float)):
        raise ValueError("seconds, timings: expected numbers")
    return DerivedModel(arm, mode, arm_parameters(arm, mode), D_ij, D_ijk, D_i,
                        float(seconds), {str(k): float(v) for k, v in timings.items()},
                        exact=bool(data.get("exact", True)))


def dumps(model: DerivedModel) -> bytes:
    """``model`` as compressed JSON bytes (what the shared cache stores)."""
    text = json.dumps(model_to_data(model), allow_nan=False, separators=(",", ":"))
    return zlib.compress(text.encode(), 6)


MAX_INFLATED = 512_000_000
"""Bytes a stored model may inflate to at most (a zip bomb stops there)."""


def loads(blob: bytes) -> DerivedModel:
    """The model of :func:`dumps`' bytes; ValueError if they are not such bytes."""
    inflater = zlib.decompressobj()
    try:
        text = inflater.decompress(blob, MAX_INFLATED)
    except zlib.error as error:
        raise ValueError(f"not a compressed model: {error}") from None
    if inflater.unconsumed_tail:
        raise ValueError(f"a stored model inflates past {MAX_INFLATED} bytes")
    try:
        data = json.loads(text)
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"not a model document: {error}") from None
    return model_from_data(data)
