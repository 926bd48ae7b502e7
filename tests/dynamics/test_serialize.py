"""Models as plain data (app/dynamics/serialize.py): every library arm's model and random
arms' models round-trip — decoded == original, expression for expression, and they evaluate
to the same numbers — and damaged or hostile tables are refused, never evaluated."""

from __future__ import annotations

import json
import zlib

import numpy as np
import pytest
import symengine as se
from random_arms import FORMS, random_arm, random_samples

from app.arm_files import load_arm
from app.dynamics.evaluate import evaluate
from app.dynamics.model import DerivedModel, derive, numeric_model
from app.dynamics.serialize import (
    decode_expressions,
    decode_nodes,
    dumps,
    encode_expressions,
    loads,
    model_from_data,
    model_to_data,
)

LIBRARY = ["stanford", "puma560", "planar_2r", "planar_3r", "scara", "cylindrical", "iiwa7"]


def _values(model: DerivedModel, rng: np.random.Generator) -> dict[se.Symbol, se.RealDouble]:
    """A random value for every symbol the model's functions contain."""
    symbols: set[se.Basic] = set()
    for _, expr in model.functions():
        symbols |= expr.free_symbols
    return {s: se.RealDouble(float(rng.uniform(-2, 2))) for s in sorted(symbols, key=str)}


def assert_same_model(decoded: DerivedModel, original: DerivedModel, rng: np.random.Generator
                      ) -> None:
    assert decoded.arm == original.arm and decoded.mode == original.mode
    assert decoded.exact == original.exact and decoded.timings == original.timings
    for table in ("D_ij", "D_ijk", "D_i"):
        mine, theirs = getattr(decoded, table), getattr(original, table)
        assert list(mine) == list(theirs), table  # the same functions, in the same order
        for key, expr in theirs.items():
            assert mine[key] == expr, (table, key)  # structurally identical expressions
    assert decoded.params.values == original.params.values  # the table rebuilt from the arm
    values = _values(original, rng)
    for (indices, expr), (same, mine) in zip(original.functions(), decoded.functions()):
        assert indices == same
        # equal expressions, but symengine's Add keeps its terms in a hash map: their
        # floating-point sum may come in another order, so it agrees to rounding
        assert float(mine.xreplace(values)) == pytest.approx(
            float(expr.xreplace(values)), rel=1e-12, abs=1e-12), indices


@pytest.mark.parametrize("name", LIBRARY)
@pytest.mark.parametrize("mode", ["symbolic", "numeric"])
@pytest.mark.slow
def test_every_library_arm_round_trips(name: str, mode: str) -> None:
    original = derive(load_arm(name), mode)
    blob = dumps(original)
    decoded = loads(blob)
    assert_same_model(decoded, original, np.random.default_rng(len(name)))
    assert decoded.owner is decoded  # owns its expressions: it compiles its own code
    # and through JSON as text, not only through the bytes
    through_text = model_from_data(json.loads(json.dumps(model_to_data(original))))
    assert (through_text.D_ij, through_text.D_ijk, through_text.D_i) == \
        (original.D_ij, original.D_ijk, original.D_i)


@pytest.mark.parametrize("name", ["stanford", "puma560", "scara"])
@pytest.mark.slow
def test_a_decoded_model_evaluates_as_the_original(name: str) -> None:
    """The compiled evaluator (app.dynamics.evaluate) of the decoded model gives the same
    D_ij, D_ijk, D_i and F (Eqs. 1–4) as the original's (to rounding: the order of a sum's
    terms is symengine's)."""
    arm = load_arm(name)
    original = derive(arm, "symbolic")
    decoded = loads(dumps(original))
    q, qd, qdd = random_samples(np.random.default_rng(7), arm.n, 20)
    ours, theirs = evaluate(decoded, q, qd, qdd), evaluate(original, q, qd, qdd)
    for field in ("D_ij", "D_ijk", "D_i", "F"):
        np.testing.assert_allclose(getattr(ours, field), getattr(theirs, field), rtol=1e-12,
                                   atol=1e-12)
    numeric = loads(dumps(numeric_model(original)))
    np.testing.assert_allclose(evaluate(numeric, q, qd, qdd).F, theirs.F, rtol=1e-12,
                               atol=1e-12)


@pytest.mark.parametrize("case", range(12))
@pytest.mark.slow
def test_random_arms_round_trip(case: int) -> None:
    """Symbolic models of arms with right-angle twists (as real arms have: a generic twist
    makes the symbolic derivation take minutes), numeric models of arms with any angles."""
    rng = np.random.default_rng(1200 + case)
    n = 1 + case % 5
    form = FORMS[case % len(FORMS)]
    options = {"form": form, "base": case % 2 == 0, "tool": case % 3 == 0,
               "rotors": case % 4 == 1}
    for mode, nice in (("symbolic", True), ("numeric", False)):
        original = derive(random_arm(rng, n, nice_angles=nice, **options), mode)
        assert_same_model(loads(dumps(original)), original, rng)


def test_every_node_type_round_trips() -> None:
    """Add, Mul, Pow, Symbol, Integer, Rational, Float, sin and cos, shared subexpressions
    written once."""
    x, y, z = se.symbols("x y z")
    exprs = [x * y + 2 * x * y * z, se.Rational(-3, 7) * x**2 + se.Integer(10)**30,
             se.sin(x) * se.cos(y - 1) + se.RealDouble(0.1) * z**-1, se.Integer(0),
             se.RealDouble(-2.5e-300), x**se.Rational(1, 2), (x + y)**3]
    nodes, roots = encode_expressions(exprs)
    decoded = decode_expressions(json.loads(json.dumps(nodes)), roots)
    assert decoded == exprs
    assert sum(node == ["s", "x"] for node in nodes) == 1
    values = {x: se.RealDouble(0.3), y: se.RealDouble(-1.7), z: se.RealDouble(2.2)}
    assert [complex(e.xreplace(values)) for e in decoded] == \
        [complex(e.xreplace(values)) for e in exprs]


def test_nodes_the_derivation_does_not_make_are_refused() -> None:
    x = se.Symbol("x")
    for expr in (se.exp(x), se.Dummy("d"), se.tan(x), se.I * x):
        with pytest.raises(TypeError, match="not produced by the derivation"):
            encode_expressions([expr])


@pytest.mark.parametrize(("nodes", "message"), [
    ([["s", "x"], ["+", 0, 2]], r"nodes\[1\]: arguments must be indices of earlier"),
    ([["+", 0, 0]], r"nodes\[0\]: arguments must be indices of earlier"),  # a cycle
    ([["s", "x"], ["+", 0, -1]], "earlier nodes"),
    ([["s", "x"], ["*", 0, True]], "earlier nodes"),  # a bool is no index
    ([["s", "x"], ["^", 0]], "takes 2 arguments"),
    ([["s", "x"], ["sin", 0, 0]], "takes 1 arguments"),
    ([["__import__('os').system('true')", 0]], "unknown node"),
    ([["eval", "1+1"]], "unknown node"),
    ([["s", "x" * 65]], "a symbol needs a name"),
    ([["s", 3]], "a symbol needs a name"),
    ([["i", "12"]], "an integer needs one int"),
    ([["i", 1.0]], "an integer needs one int"),
    ([["r", 2, 4]], "lowest terms"),
    ([["r", 1, 0]], "a rational needs"),
    ([["f", 1]], "a float needs one finite float"),
    ([["f", float("inf")]], "a float needs one finite float"),
    ([["s", "x"], []], r"nodes\[1\]: expected \[tag"),
    ("x + y", "expected a list"),
])
def test_bad_tables_are_refused(nodes, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        decode_nodes(nodes)


def test_bad_model_documents_are_refused() -> None:
    model = derive(load_arm("planar_2r"), "symbolic")
    good = model_to_data(model)
    assert model_from_data(good).D_ij == model.D_ij
    cases = [({**good, "format": "pickle"}, "not a termscope-model"),
             ({**good, "version": 2}, "version 2"),
             ({**good, "mode": "exec"}, "mode"),
             ({**good, "D_ij": good["D_ij"][:-1]}, "not those of a 2-joint arm"),
             ({**good, "D_i": [[1, 10**9]]}, "D_i: expected rows"),
             ({**good, "timings": {"a": "1"}}, "timings")]
    for data, message in cases:
        with pytest.raises(ValueError, match=message):
            model_from_data(data)
    with pytest.raises(ValueError, match="not a compressed model"):
        loads(b"\x80\x04pickle")
    with pytest.raises(ValueError, match="not a model document"):
        loads(zlib.compress(b"{not json"))
    with pytest.raises(ValueError, match="inflates past"):
        import app.dynamics.serialize as serialize

        limit, serialize.MAX_INFLATED = serialize.MAX_INFLATED, 1000
        try:
            loads(zlib.compress(b" " * 5000))
        finally:
            serialize.MAX_INFLATED = limit
