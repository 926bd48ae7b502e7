"""Clean numbers: no round-off residue in generated code, equal constants shared."""

from __future__ import annotations

import pytest
import symengine as se
import sympy

from app.analysis.basis import bases
from app.analysis.codegen import force_polynomials, force_program
from app.analysis.constants import canonical_constants, chop_residues
from app.analysis.lock import lock_joints
from app.arm_files import library_arms, load_arm
from app.dynamics.canonical import largest_coefficient
from app.dynamics.model import derive


def _literals(exprs) -> list[float]:
    return [abs(float(a)) for e in exprs for a in e.atoms(se.RealDouble) if float(a) != 0.0]


def _smallest_scale(model) -> float:
    return min(largest_coefficient(p) for p in force_polynomials(model) if p != 0)


@pytest.mark.parametrize("name", library_arms())
@pytest.mark.slow
def test_exact_code_holds_no_literal_below_1e12_of_the_smallest_function_scale(name):
    model = derive(load_arm(name), "numeric")
    program = force_program(model)
    exprs = [v for _, v in program.assignments] + program.outputs
    literals = [abs(float(a)) for e in exprs for a in e.atoms(sympy.Float) if float(a) != 0.0]
    scale = _smallest_scale(model)
    assert all(value >= 1e-12 * scale for value in literals), min(literals) / scale


def test_the_basis_rewriting_leaves_residues_that_the_chop_removes():
    """Negative control: without the chop the PUMA's angle-sum rewriting holds coefficients
    of ~1e-14 of its function's scale."""
    model = derive(load_arm("puma560"), "numeric")
    angle_sums = bases(model)[1]
    residues = chopped = 0
    for poly in force_polynomials(model):
        converted = angle_sums.convert(poly)
        scale = largest_coefficient(poly)
        residues += sum(v < 1e-12 * scale for v in _literals([converted]))
        chopped += sum(v < 1e-12 * scale for v in _literals([chop_residues(converted, poly)]))
    assert residues > 0
    assert chopped == 0


def test_near_equal_constants_become_one_literal_and_distinct_ones_stay():
    d = se.Symbol("d")
    a, b = 1 - se.RealDouble(2.4647027518958593) * d, 1 - se.RealDouble(2.4647027518958589) * d
    assert a != b
    first, second = canonical_constants([a, b])
    assert first == second
    far = 1 - se.RealDouble(2.4647027518958593 * (1 + 1e-9)) * d
    x, y = canonical_constants([a, far])
    assert x != y


def test_canonical_constants_keep_signs_and_values():
    d = se.Symbol("d")
    exprs = [se.RealDouble(-3.0000000000000004) * d, se.RealDouble(3.0) * d + 1]
    neg, pos = canonical_constants(exprs)
    assert float(neg.subs({d: 1})) == pytest.approx(-3.0, rel=1e-15)
    assert float(pos.subs({d: 1})) == pytest.approx(4.0, rel=1e-15)
    assert neg == -(pos - 1)


def test_stanford_wrist_fixed_code_shares_its_constants():
    """At most 42 mult / 21 add / 2 trig (48/26/2 in the paper)."""
    arm = lock_joints(load_arm("stanford"), {"4": 0, "5": 0, "6": 0})
    ops = force_program(derive(arm, "numeric")).ops
    assert (ops.mul, ops.add, ops.trig) <= (42, 21, 2)
    assert ops.mul <= 42 and ops.add <= 21 and ops.trig <= 2
