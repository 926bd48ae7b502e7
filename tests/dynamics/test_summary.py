"""The counts ``derive`` prints: composed from the functions, equal to counting F itself."""

from __future__ import annotations

import numpy as np
import pytest
import symengine as se
from random_arms import random_arm

from app.arm_files import load_arm
from app.dynamics.model import derive, rate_symbols
from app.dynamics.opcount import MonomialStats, OpCount, count_ops, monomial_stats
from app.dynamics.summary import (
    all_function_counts,
    describe_model,
    eq1_ops,
    expanded_force_ops,
    force_expressions,
    trig_symbols,
)


def _arms():
    arms = [load_arm(name) for name in ("stanford", "puma560", "scara", "cylindrical",
                                        "planar_3r")]
    rng = np.random.default_rng(11)
    arms += [random_arm(rng, int(rng.integers(2, 5)), nice_angles=k % 2 == 0)
             for k in range(4)]
    return arms


@pytest.mark.parametrize("mode", ["numeric", "symbolic"])
@pytest.mark.slow
def test_expanded_force_counts_composed_from_the_functions_equal_counting_f(mode):
    for arm in _arms():
        model = derive(arm, mode)
        counts = all_function_counts(model)
        options = {"trig_symbols": trig_symbols(model), "constants": list(model.params.values)}
        for i, force in enumerate(force_expressions(model), start=1):
            assert expanded_force_ops(model, i, counts) == count_ops([force], **options), \
                (arm.name, i)


@pytest.mark.parametrize("constants", [(), ("m",)])
def test_monomial_stats_predict_the_product_with_each_rate_monomial(constants):
    """Every edge of the composition: unit monomials, ±½ coefficients (×2 makes them free),
    monomials without a constant, folded parameter constants, powers."""
    s2, c3, m, x = se.symbols("S2 C3 m x")
    qd1, qd2, qdd1 = se.symbols("qd1 qd2 qdd1")
    constant_symbols = [se.Symbol(c) for c in constants]
    poly = se.expand(s2 * c3 + 1 - se.Rational(1, 2) * s2 + 3 * c3**2 + m * x + 0.5
                     - x * s2 * c3)
    stats = monomial_stats(poly, constant_symbols)
    for rate, operands, double in ((qdd1, 1, False), (qd1**2, 2, False),
                                   (2 * qd1 * qd2, 2, True)):
        direct = count_ops([se.expand(poly * rate)], trig_symbols=[],
                           constants=constant_symbols)
        assert stats.times_rates(operands, double) == direct, rate
    wrong = MonomialStats(stats.ops, stats.monomials, stats.without_constant, 0, 0)
    assert wrong.times_rates(2, True) != count_ops([se.expand(poly * 2 * qd1 * qd2)],
                                                   trig_symbols=[], constants=constant_symbols)


def test_eq1_count_is_the_assembly_of_the_counted_functions():
    """Rebuild Eq. 1 with each distinct function a symbol and count it as written."""
    model = derive(load_arm("stanford"), "numeric")
    counts = all_function_counts(model)
    qd, qdd = rate_symbols(model.n)
    names: dict[se.Basic, se.Symbol] = {}
    products: dict[tuple[int, int], se.Symbol] = {}
    assembly: list[se.Basic] = []
    definitions: list[se.Basic] = []
    for i in range(1, model.n + 1):
        total = se.Integer(0)
        for j in range(1, model.n + 1):
            if model.inertia(i, j) != 0:
                total += names.setdefault(model.inertia(i, j), se.Symbol(f"f{len(names)}")) \
                    * qdd[j - 1]
            for k in range(j, model.n + 1):
                if model.coriolis(i, j, k) == 0:
                    continue
                if (j, k) not in products:
                    products[(j, k)] = se.Symbol(f"p{j}{k}")
                    definitions.append(qd[j - 1] ** 2 if j == k else 2 * qd[j - 1] * qd[k - 1])
                total += names.setdefault(model.coriolis(i, j, k),
                                          se.Symbol(f"f{len(names)}")) * products[(j, k)]
        if model.D_i[i] != 0:
            total += names.setdefault(model.D_i[i], se.Symbol(f"f{len(names)}"))
        assembly.append(total)
    assembled = count_ops(assembly + definitions, trig_symbols=[])
    functions = sum((counts[f].cse for f in names), OpCount())
    expected = (functions.mul + assembled.mul, functions.add + assembled.add)
    got = eq1_ops(model, list(range(1, model.n + 1)), counts)
    assert (got.mul, got.add) == expected


def test_derive_summary_counts_each_function_once_and_keeps_its_keys():
    model = derive(load_arm("puma560"), "symbolic")
    summary = describe_model(model)
    assert summary["functions"]["D12"]["ops"] == summary["functions"]["D21"]["ops"]
    assert set(summary["F_ops"]["all"]) == {"expanded", "cse"}
    assert set(summary["F_ops"]["each"]) == {f"F{i}" for i in range(1, 7)}
    all_cse = summary["F_ops"]["all"]["cse"]
    assert all_cse["mul"] < summary["F_ops"]["all"]["expanded"]["mul"]
    assert all_cse["trig"] == 10  # S_i, C_i of joints 2..6: joint 1 does not enter
